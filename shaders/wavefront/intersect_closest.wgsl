// Stage 2: closest hit of every ray in the current queue; hits and escapes go to their own queues.
#import "wavefront/state.wgsl"
#import "lib/bvh.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn intersect_closest(@builtin(global_invocation_id) id: vec3u, @builtin(local_invocation_index) lane: u32) {
    let index = id.x;
    if index >= atomicLoad(&queues.ray_count[queues.depth & 1u]) {
        return;
    }
    let slot = current_queue_offset() + index;
    let closest = trace_closest(lane, rays[slot].origin_path.xyz, rays[slot].direction_pdf.xyz, path_time(ray_path(slot)));
    if closest.triangle == NO_HIT {
        escaped_queue[atomicAdd(&queues.escaped_count, 1u)] = index;
    } else {
        store_hit(index, Hit(closest.t, closest.b1, closest.b2, closest.triangle));
        hit_queue[atomicAdd(&queues.hit_count, 1u)] = index;
    }
}
