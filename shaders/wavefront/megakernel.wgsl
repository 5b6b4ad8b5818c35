// The megakernel integrator (`--integrator megakernel`): a thread follows a path from its camera
// ray to its end, bounce after bounce, its state in registers, then its next path, through the
// same functions the wavefront's stages call (camera_path, trace_closest, escaped_radiance,
// shade_path, trace_occluded), in the same order, so it computes the same radiance. It leaves
// the path's state where the wavefront's stages leave it; `accumulate` then merges the batch
// into the film. After Laine, Karras and Aila, "Megakernels Considered Harmful" (HPG 2013), for
// the trade-off: no queues to write and read between stages, but one large kernel whose lanes
// diverge.
// Rust twin: cpu::wavefront::trace_path.
#import "wavefront/generate_camera_rays.wgsl"
#import "wavefront/handle_escaped_rays.wgsl"
#import "wavefront/shade.wgsl"
#import "wavefront/dispatch.wgsl"
#import "lib/bvh.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn megakernel(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u, @builtin(local_invocation_index) lane: u32) {
    // Each thread traces every stride-th path of the batch, one after another, so that a lane
    // whose path ended starts its next one instead of idling while its neighbours go on (Aila
    // and Laine, "Understanding the Efficiency of Ray Traversal on GPUs", 2009: persistent
    // threads). The paths are dealt out by index, not from an atomic pool: lavapipe 22.3 lost
    // paths taken from one inside this loop.
    let stride = workgroups.x * workgroups.y * WORKGROUP_SIZE;
    var index = thread_index(id, workgroups);
    if index >= pass_params.path_count {
        return;
    }
    var start = camera_path(index);
    var ray = start.ray;
    var path = start.path;
    var depth = 0u;
    // The ray statistics the wavefront's prepare_tracing counts, added once a thread.
    var extension_rays = 0u;
    var shadow_rays = 0u;
    loop {
        var ended = false;
        let closest = trace_closest(lane, ray.origin, ray.direction, path.time);
        if closest.triangle == NO_HIT {
            path.radiance += path.throughput * escaped_radiance(ray.direction, ray.bsdf_pdf);
            ended = true;
        } else {
            let shaded = shade_path(ShadedRay(index, ray.direction, ray.bsdf_pdf), Hit(closest.t, closest.b1, closest.b2, closest.triangle), path, depth);
            path = shaded.path;
            if depth < pass_params.max_depth && shaded.has_shadow_ray {
                shadow_rays++;
                let shadow = shaded.shadow_ray;
                if !trace_occluded(lane, shadow.origin, shadow.direction, shadow.t_max, path.time) {
                    path.radiance += shadow.contribution;
                }
            }
            if depth < pass_params.max_depth && shaded.continues {
                extension_rays++;
                ray = shaded.continuation;
                depth++;
            } else {
                ended = true;
            }
        }
        if ended {
            store_path(index, path);
            index += stride;
            if index >= pass_params.path_count {
                break;
            }
            start = camera_path(index);
            ray = start.ray;
            path = start.path;
            depth = 0u;
        }
    }
    atomicAdd(&queues.hit_count, extension_rays);
    atomicAdd(&queues.shadow_count, shadow_rays);
}

// After the megakernel (one thread): its ray counts into the statistics, as prepare_tracing adds
// the wavefront's.
@compute @workgroup_size(1)
fn megakernel_tally() {
    queues.extension_rays = add_u64(queues.extension_rays, atomicLoad(&queues.hit_count));
    queues.shadow_rays = add_u64(queues.shadow_rays, atomicLoad(&queues.shadow_count));
    atomicStore(&queues.hit_count, 0u);
    atomicStore(&queues.shadow_count, 0u);
}
