// Indirect dispatch arguments for the queue-driven stages (bind group 2, bound only by the
// prepare_* stages: a buffer cannot be read as dispatch arguments while bound for writing).
// Byte offsets in src/device_data/layouts.rs (DISPATCH_*).
#import "wavefront/state.wgsl"

// Offsets in u32, three per stage (x, y, z).
const DISPATCH_INTERSECT: u32 = 0u;
const DISPATCH_ESCAPED: u32 = 3u;
const DISPATCH_SHADE: u32 = 6u;
const DISPATCH_SHADOW: u32 = 9u;

@group(2) @binding(0) var<storage, read_write> dispatch_args: array<u32, 12>;

fn workgroups_for(count: u32) -> u32 {
    return (count + WORKGROUP_SIZE - 1u) / WORKGROUP_SIZE;
}

fn set_dispatch(offset: u32, count: u32) {
    dispatch_args[offset] = workgroups_for(count);
    dispatch_args[offset + 1u] = 1u;
    dispatch_args[offset + 2u] = 1u;
}

fn add_u64(a: vec2u, b: u32) -> vec2u {
    let low = a.x + b;
    return vec2u(low, a.y + select(0u, 1u, low < b));
}
