// Stage 3: rays that left the scene see the uniform environment. It is not light-sampled, so a
// BSDF-sampled ray carries its full weight (no MIS). Not dispatched when the environment is black.
#import "wavefront/state.wgsl"
#import "lib/scene.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn handle_escaped_rays(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= atomicLoad(&queues.escaped_count) {
        return;
    }
    let path = rays[current_queue_offset() + escaped_queue[id.x]].path;
    paths[path].radiance += paths[path].throughput * scene.environment;
}
