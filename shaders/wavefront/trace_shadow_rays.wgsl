// Stage 5: a shadow ray that reaches its light adds its contribution to the path.
#import "wavefront/state.wgsl"
#import "lib/bvh.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn trace_shadow_rays(@builtin(global_invocation_id) id: vec3u, @builtin(local_invocation_index) lane: u32) {
    if id.x >= atomicLoad(&queues.shadow_count) {
        return;
    }
    let shadow = load_shadow_ray(id.x);
    if !trace_occluded(lane, shadow.origin, shadow.direction, shadow.t_max, path_time(shadow.path)) {
        add_path_radiance(shadow.path, shadow.contribution);
    }
}
