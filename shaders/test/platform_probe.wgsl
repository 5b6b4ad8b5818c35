// Platform probes: what the shader compiler and device do with floating point, measured on
// values it cannot fold (they come from the input buffer). Outputs, in order:
// 0 fma(a, b, c) for a = b = 1 + 2^-23, c = -(1 + 2^-22): 2^-46 if fused, 0 if not
// 1 (big + small) - big for big = 2^24, small = 1.5: 2 when evaluated as written, 1.5 if reassociated
// 2 a subnormal (2^-140) times 1: itself, or 0 if subnormals are flushed
// 3 0 / 0 as bits, 4 1 / 0 as bits (arithmetic that makes them is undefined under fast math:
//   the compiler may assume it never happens, so only values loaded from memory are tested next)
// 5 whether the film's bit-pattern test rejects a NaN and an infinity loaded from memory
//   (inputs[7], inputs[8]) and keeps 1
// 6 whether x != x holds for the loaded NaN (a test the renderer never relies on)
// 7 iterations a loop of `inputs[6]` iterations runs
#import "lib/film.wgsl"

@group(0) @binding(0) var<storage, read> inputs: array<f32>;
@group(0) @binding(1) var<storage, read_write> outputs: array<u32>;

@compute @workgroup_size(1)
fn platform_probe() {
    let a = inputs[0];
    let c = inputs[1];
    outputs[0] = bitcast<u32>(fma(a, a, c));
    let big = inputs[2];
    let small = inputs[3];
    outputs[1] = bitcast<u32>((big + small) - big);
    outputs[2] = bitcast<u32>(inputs[4] * inputs[5]);
    let zero = inputs[5] - inputs[5];
    let nan = zero / zero;
    let inf = inputs[5] / zero;
    outputs[3] = bitcast<u32>(nan);
    outputs[4] = bitcast<u32>(inf);
    let loaded_nan = inputs[7];
    let loaded_inf = inputs[8];
    outputs[5] = select(0u, 1u, !is_accumulable(vec3f(loaded_nan)) && !is_accumulable(vec3f(loaded_inf)) && is_accumulable(vec3f(inputs[5])));
    outputs[6] = select(0u, 1u, loaded_nan != loaded_nan);
    var count = 0u;
    let limit = u32(inputs[6]);
    for (var i = 0u; i < limit; i++) {
        count++;
    }
    outputs[7] = count;
}
