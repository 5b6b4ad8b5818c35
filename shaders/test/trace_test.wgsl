// Test harness: rays against the scene's BVH as the renderer traces them. Mode 0: closest hit;
// 1: any hit before t_max (occlusion); 2: how many triangles the ray hits, testing every one
// (to check that shared edges count exactly once). Output: (t, b1, b2, triangle or count bits).
#import "lib/bvh.wgsl"
#import "lib/surface.wgsl"
#import "lib/bsdf.wgsl"

struct TraceQuery {
    origin: vec3f,
    t_max: f32,
    direction: vec3f,
    mode: u32,
}

@group(1) @binding(0) var<storage, read> queries: array<TraceQuery>;
@group(1) @binding(1) var<storage, read_write> results: array<vec4f>;

@compute @workgroup_size(WORKGROUP_SIZE)
fn trace_test(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u, @builtin(local_invocation_index) lane: u32) {
    let i = id.x + id.y * workgroups.x * WORKGROUP_SIZE;
    if i >= arrayLength(&queries) {
        return;
    }
    let q = queries[i];
    if q.mode == 2u {
        let ray = prepare_watertight_ray(q.origin, q.direction);
        var count = 0u;
        for (var t = 0u; t < scene.triangle_count; t++) {
            let p = triangle_positions(t, 0.0);
            if intersect_triangle(ray, p.v0, p.v1, p.v2, q.t_max).hit {
                count++;
            }
        }
        results[i] = vec4f(0.0, 0.0, 0.0, bitcast<f32>(count));
        return;
    }
    let hit = traverse_bvh(lane, q.origin, q.direction, q.t_max, q.mode == 1u, 0.0);
    results[i] = vec4f(hit.t, hit.b1, hit.b2, bitcast<f32>(hit.triangle));
}

// Spawned rays: trace the query's ray; at its hit, rebuild the surface point as shading does,
// offset the origin and trace a secondary ray, cosine-distributed about the geometric normal
// (even queries, reflection) or about its opposite (odd queries, transmission), from a hash of
// the query index. Output: (primary triangle, secondary triangle, secondary t, 0).
@compute @workgroup_size(WORKGROUP_SIZE)
fn spawn_test(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u, @builtin(local_invocation_index) lane: u32) {
    let i = id.x + id.y * workgroups.x * WORKGROUP_SIZE;
    if i >= arrayLength(&queries) {
        return;
    }
    let q = queries[i];
    let primary = trace_closest(lane, q.origin, q.direction, 0.0);
    if primary.triangle == NO_HIT {
        results[i] = vec4f(bitcast<f32>(NO_HIT), bitcast<f32>(NO_HIT), 0.0, 0.0);
        return;
    }
    let s = surface_at(primary.triangle, primary.b1, primary.b2, q.direction, 0.0, 0.0);
    let h = pcg4d(vec4u(i, 0x5a5au, 0u, 0u));
    let side = select(-1.0, 1.0, i % 2u == 0u);
    let wi = sample_lambert(side * s.geometric_normal, vec2f(u32_to_unit_float(h.x), u32_to_unit_float(h.y)));
    let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, wi);
    let secondary = trace_closest(lane, origin, wi, 0.0);
    results[i] = vec4f(bitcast<f32>(primary.triangle), bitcast<f32>(secondary.triangle), secondary.t, 0.0);
}
