// Stage 4: at each hit, add emission (MIS-weighted against light sampling), sample a light for
// next-event estimation (a shadow ray), sample the BSDF for the continuation, play Russian roulette.
// The megakernel (megakernel.wgsl) calls shade_path too.
#import "wavefront/state.wgsl"
#import "lib/surface.wgsl"
#import "lib/light.wgsl"
#import "lib/bsdf.wgsl"
#import "lib/intersect.wgsl"
#import "wavefront/queue.wgsl"

// A shadow ray stops this fraction short of its target, which lies offset off the light.
const SHADOW_RAY_END: f32 = 0.9999;

// Russian roulette, unless the scene settings switch it off (paths then run to max depth).
override ROULETTE: bool = true;

struct ShadedRay {
    path: u32,
    direction: vec3f,
    bsdf_pdf: f32,
}

// What shading a hit leaves: the path, and the shadow ray and the continuation where it made them.
struct Shaded {
    path: PathState,
    has_shadow_ray: bool,
    shadow_ray: ShadowRayWorkItem,
    continues: bool,
    continuation: RayWorkItem,
}

@compute @workgroup_size(WORKGROUP_SIZE)
#if SUBGROUPS
fn shade(@builtin(global_invocation_id) id: vec3u, @builtin(subgroup_invocation_id) subgroup_lane: u32) {
#else
fn shade(@builtin(global_invocation_id) id: vec3u) {
#endif
    if id.x >= atomicLoad(&queues.hit_count) {
        return;
    }
    let ray_index = hit_queue[id.x];
    // Shading needs no ray origin (the hit point comes from the triangle).
    let slot = current_queue_offset() + ray_index;
    let direction_pdf = rays[slot].direction_pdf;
    let ray = ShadedRay(ray_path(slot), direction_pdf.xyz, direction_pdf.w);
    let shaded = shade_path(ray, load_hit(ray_index), load_path(ray.path), queues.depth);
#if SUBGROUPS
    // One atomic a subgroup for each queue (wavefront/queue.wgsl).
    let shadows = subgroup_appenders(shaded.has_shadow_ray, subgroup_lane);
    let continuations = subgroup_appenders(shaded.continues, subgroup_lane);
    var shadow_base = 0u;
    var ray_base = 0u;
    if shadows.leader {
        shadow_base = atomicAdd(&queues.shadow_count, countOneBits(shadows.ballot));
    }
    if continuations.leader {
        ray_base = atomicAdd(&queues.ray_count[(queues.depth + 1u) & 1u], countOneBits(continuations.ballot));
    }
    let shadow_slot = subgroup_slot(shadows, shadow_base, subgroup_lane);
    let ray_slot = subgroup_slot(continuations, ray_base, subgroup_lane);
#else
    var shadow_slot = 0u;
    var ray_slot = 0u;
    if shaded.has_shadow_ray {
        shadow_slot = atomicAdd(&queues.shadow_count, 1u);
    }
    if shaded.continues {
        ray_slot = atomicAdd(&queues.ray_count[(queues.depth + 1u) & 1u], 1u);
    }
#endif
    if shaded.has_shadow_ray {
        store_shadow_ray(shadow_slot, shaded.shadow_ray);
    }
    if shaded.continues {
        store_ray(next_queue_offset() + ray_slot, shaded.continuation);
    }
    // One store of the path state, whichever way shading ends: lavapipe runs every store site
    // (masked, lane by lane), taken or not.
    store_path(ray.path, shaded.path);
}

// The path after its hit at `depth`: emission added, and a shadow ray and the continuation where
// the path goes on (the wavefront queues them, the megakernel traces them at once).
fn shade_path(ray: ShadedRay, hit: Hit, path_before: PathState, depth: u32) -> Shaded {
    var shaded = Shaded();
    var path = path_before;
    let s = surface_at(hit.triangle, hit.b1, hit.b2, ray.direction, path.time, pass_params.footprint_spread);
    // Leaving a solid: what it absorbed along the segment inside (Beer-Lambert).
    if any(s.absorption != vec3f(0.0)) {
        path.throughput *= exp(-s.absorption * hit.t);
    }

    // Emission seen by this ray.
    if any(s.emission != vec3f(0.0)) {
        var weight = 1.0;
        if ray.bsdf_pdf > 0.0 && s.light != NO_LIGHT {
            let cos_light = dot(s.geometric_normal, ray.direction);
            weight = power_heuristic(ray.bsdf_pdf, triangle_light_pdf(s.light, hit.t, cos_light, s.area));
        }
        path.radiance += path.throughput * s.emission * weight;
    }
    if depth >= pass_params.max_depth || !reflects(s.bsdf) {
        shaded.path = path;
        return shaded;
    }
    let key = path_sample_key(ray.path);
    let wo = -ray.direction;

    // Next-event estimation: one light sample, MIS-weighted against BSDF sampling.
    if scene.light_count > 0u {
        let ls = sample_light(s.position, sample_1d(key, bounce_dimension(depth, BOUNCE_LIGHT_CHOICE)),
                              sample_2d(key, bounce_dimension(depth, BOUNCE_LIGHT_POSITION)), path.time);
        let cos_surface = dot(ls.wi, s.shading_normal);
        let cos_geometric = dot(ls.wi, s.geometric_normal);
        // In front of both normals, or behind both where the surface transmits.
        let reachable = (cos_surface > 0.0 && cos_geometric > 0.0)
            || (s.bsdf.transmission > 0.0 && cos_surface < 0.0 && cos_geometric < 0.0);
        if ls.pdf > 0.0 && reachable && any(ls.radiance != vec3f(0.0)) {
            let f = bsdf_f(s.bsdf, s.shading_normal, wo, ls.wi);
            var weight = 1.0;
            if !ls.is_delta {
                weight = power_heuristic(ls.pdf, bsdf_pdf(s.bsdf, s.shading_normal, wo, ls.wi));
            }
            let contribution = path.throughput * f * ls.radiance * (abs(cos_surface) * weight / ls.pdf);
            let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, ls.wi);
            var target_point = ls.position;
            if !ls.is_delta {
                target_point = offset_ray_origin(ls.position, ls.position_error, ls.normal, -ls.wi);
            }
            shaded.has_shadow_ray = true;
            shaded.shadow_ray = ShadowRayWorkItem(origin, ray.path, target_point - origin, SHADOW_RAY_END, contribution);
        }
    }

    // Continue the path by sampling the BSDF.
    let wi = sample_bsdf(s.bsdf, s.shading_normal, wo, sample_1d(key, bounce_dimension(depth, BOUNCE_LOBE)),
                         sample_2d(key, bounce_dimension(depth, BOUNCE_BSDF)));
    let pdf = bsdf_pdf(s.bsdf, s.shading_normal, wo, wi);
    // A direction on the other side of the geometric surface than of the shading normal would
    // leak light through it (or block light a thin wall transmits).
    let cos_shading = dot(wi, s.shading_normal);
    let cos_geometric = dot(wi, s.geometric_normal);
    if pdf == 0.0 || !((cos_shading > 0.0 && cos_geometric > 0.0) || (cos_shading < 0.0 && cos_geometric < 0.0)) {
        shaded.path = path;
        return shaded;
    }
    path.throughput *= bsdf_f(s.bsdf, s.shading_normal, wo, wi) * (abs(cos_shading) / pdf);
    // Russian roulette from the second bounce on (pbrt-v4's rule): survive with probability
    // equal to the largest throughput component, and reweight the survivors.
    if ROULETTE && depth >= 1u {
        let m = max(path.throughput.x, max(path.throughput.y, path.throughput.z));
        if m < 1.0 {
            let q = max(0.0, 1.0 - m);
            if sample_1d(key, bounce_dimension(depth, BOUNCE_ROULETTE)) < q {
                shaded.path = path;
                return shaded;
            }
            path.throughput /= 1.0 - q;
        }
    }
    let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, wi);
    shaded.continues = true;
    shaded.continuation = RayWorkItem(origin, ray.path, wi, pdf);
    shaded.path = path;
    return shaded;
}
