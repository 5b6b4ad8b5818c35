// Test harness: the sample stream for given (pixel, index, dimension, seed) tuples, as raw hash
// bits and as floats, for bit-exact comparison with src/cpu/sampler.rs.
#import "lib/sampler.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<vec4u>;
@group(0) @binding(1) var<storage, read_write> outputs: array<vec2u>;

@compute @workgroup_size(64)
fn sampler_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&inputs) {
        return;
    }
    let i = inputs[id.x];
    let key = SampleKey(i.x, i.y, i.w);
    outputs[id.x] = vec2u(pcg4d(i).x, bitcast<u32>(sample_1d(key, i.z)));
}
