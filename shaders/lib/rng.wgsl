// Stateless random numbers: a hash of the inputs, nothing carried between calls.
// Rust twin: src/cpu/rng.rs (bit-identical).

// pcg4d of Jarzynski and Olano, "Hash Functions for GPU Rendering" (JCGT 2020): four u32 in, four
// well-mixed u32 out. Arithmetic wraps (WGSL u32 semantics).
fn pcg4d(input: vec4u) -> vec4u {
    var v = input * 1664525u + 1013904223u;
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    v ^= v >> vec4u(16u);
    v.x += v.y * v.w;
    v.y += v.z * v.x;
    v.z += v.x * v.y;
    v.w += v.y * v.z;
    return v;
}

// The largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 0.99999994;

// The top 24 bits as a float in [0, 1): every value exact, and never 1.0.
fn u32_to_unit_float(x: u32) -> f32 {
    return f32(x >> 8u) * 5.9604644775390625e-8; // 2^-24
}
