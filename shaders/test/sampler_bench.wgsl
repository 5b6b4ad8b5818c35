// Benchmark kernel: each invocation draws 16 2D samples (eight 2D dimension pairs of one path
// sample) from the sampler chosen by the SAMPLER override and writes a checksum, so `strata
// bench` can charge every sampler its cost per sample.
#import "lib/sampler.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<u32>;
@group(0) @binding(1) var<storage, read_write> outputs: array<u32>;

@compute @workgroup_size(64)
fn sampler_bench(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&outputs) {
        return;
    }
    let key = SampleKey(id.x % 65536u, id.x / 65536u + inputs[0], 7u);
    var checksum = 0u;
    for (var d = 0u; d < 16u; d++) {
        let u = sample_2d(key, 2u * d);
        checksum ^= bitcast<u32>(u.x) ^ (bitcast<u32>(u.y) << 1u);
    }
    outputs[id.x] = checksum;
}
