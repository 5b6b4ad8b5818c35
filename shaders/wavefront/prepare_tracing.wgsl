// Between shading and the next depth (one thread): size the shadow and intersect dispatches,
// count rays, empty the hit queues, advance the depth.
#import "wavefront/dispatch.wgsl"

@compute @workgroup_size(1)
fn prepare_tracing() {
    let next_rays = atomicLoad(&queues.ray_count[(queues.depth + 1u) & 1u]);
    let shadow_count = atomicLoad(&queues.shadow_count);
    set_dispatch(DISPATCH_SHADOW, shadow_count);
    set_dispatch(DISPATCH_INTERSECT, next_rays);
    queues.extension_rays = add_u64(queues.extension_rays, next_rays);
    queues.shadow_rays = add_u64(queues.shadow_rays, shadow_count);
    atomicStore(&queues.hit_count, 0u);
    atomicStore(&queues.escaped_count, 0u);
    queues.depth += 1u;
}
