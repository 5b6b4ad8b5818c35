// Stage 2: closest hit of every ray in the current queue; hits and escapes go to their own queues.
#import "wavefront/state.wgsl"
#import "lib/bvh.wgsl"
#import "wavefront/queue.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
#if SUBGROUPS
fn intersect_closest(@builtin(global_invocation_id) id: vec3u, @builtin(local_invocation_index) lane: u32, @builtin(subgroup_invocation_id) subgroup_lane: u32) {
#else
fn intersect_closest(@builtin(global_invocation_id) id: vec3u, @builtin(local_invocation_index) lane: u32) {
#endif
    let index = id.x;
    if index >= atomicLoad(&queues.ray_count[queues.depth & 1u]) {
        return;
    }
    let slot = current_queue_offset() + index;
    let closest = trace_closest(lane, rays[slot].origin_path.xyz, rays[slot].direction_pdf.xyz, path_time(ray_path(slot)));
    let escaped = closest.triangle == NO_HIT;
#if SUBGROUPS
    // One atomic a subgroup for each queue (wavefront/queue.wgsl).
    let escapes = subgroup_appenders(escaped, subgroup_lane);
    let hits = subgroup_appenders(!escaped, subgroup_lane);
    var escaped_base = 0u;
    var hit_base = 0u;
    if escapes.leader {
        escaped_base = atomicAdd(&queues.escaped_count, countOneBits(escapes.ballot));
    }
    if hits.leader {
        hit_base = atomicAdd(&queues.hit_count, countOneBits(hits.ballot));
    }
    let escaped_slot = subgroup_slot(escapes, escaped_base, subgroup_lane);
    let hit_slot = subgroup_slot(hits, hit_base, subgroup_lane);
#else
    var escaped_slot = 0u;
    var hit_slot = 0u;
    if escaped {
        escaped_slot = atomicAdd(&queues.escaped_count, 1u);
    } else {
        hit_slot = atomicAdd(&queues.hit_count, 1u);
    }
#endif
    if escaped {
        escaped_queue[escaped_slot] = index;
    } else {
        store_hit(index, Hit(closest.t, closest.b1, closest.b2, closest.triangle));
        hit_queue[hit_slot] = index;
    }
}
