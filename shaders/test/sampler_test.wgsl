// Test harness: the sample stream for given (pixel, index, dimension, seed) tuples, as raw hash
// bits and as the sampler's (SAMPLER override) 1D and 2D values, for bit-exact comparison with
// src/cpu/sampler.rs.
#import "lib/sampler.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<vec4u>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec4u>;

@compute @workgroup_size(64)
fn sampler_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&inputs) {
        return;
    }
    let i = inputs[id.x];
    let key = SampleKey(i.x, i.y, i.w);
    let pair = sample_2d(key, i.z);
    outputs[id.x] = vec4u(pcg4d(i).x, bitcast<u32>(sample_1d(key, i.z)), bitcast<u32>(pair.x), bitcast<u32>(pair.y));
}
