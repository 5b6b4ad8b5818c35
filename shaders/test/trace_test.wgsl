// Test harness: rays against the scene's BVH as the renderer traces them. Mode 0: closest hit;
// 1: any hit before t_max (occlusion); 2: how many triangles the ray hits, testing every one
// (to check that shared edges count exactly once). Output: (t, b1, b2, triangle or count bits).
#import "lib/bvh.wgsl"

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
            if intersect_triangle(ray, triangle_vertex(t, 0u), triangle_vertex(t, 1u), triangle_vertex(t, 2u), q.t_max).hit {
                count++;
            }
        }
        results[i] = vec4f(0.0, 0.0, 0.0, bitcast<f32>(count));
        return;
    }
    let hit = traverse_bvh(lane, q.origin, q.direction, q.t_max, q.mode == 1u);
    results[i] = vec4f(hit.t, hit.b1, hit.b2, bitcast<f32>(hit.triangle));
}
