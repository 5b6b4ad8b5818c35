// Between intersection and shading (one thread): size the escaped and shade dispatches, empty
// the queues that shading fills.
#import "wavefront/dispatch.wgsl"

@compute @workgroup_size(1)
fn prepare_shading() {
    set_dispatch(DISPATCH_ESCAPED, atomicLoad(&queues.escaped_count));
    set_dispatch(DISPATCH_SHADE, atomicLoad(&queues.hit_count));
    atomicStore(&queues.ray_count[(queues.depth + 1u) & 1u], 0u);
    atomicStore(&queues.shadow_count, 0u);
}
