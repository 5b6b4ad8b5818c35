// Test harness: every one of the 2^24 sample values u = k 2^-24 drawn through the discrete CDF
// table at offset 0, counting how often each entry is chosen.
#import "lib/distribution.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<u32>;
@group(0) @binding(1) var<storage, read_write> counts: array<atomic<u32>>;

@compute @workgroup_size(64)
fn count_discrete_selections(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let k = id.x + id.y * workgroups.x * 64u;
    if k >= 16777216u {
        return;
    }
    atomicAdd(&counts[sample_discrete(0u, f32(k) * 5.9604644775390625e-8).index], 1u);
}
