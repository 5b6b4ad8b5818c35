// The sample stream: a value is a pure function of (pixel, sample index, dimension, seed), so any
// path can be replayed on the CPU and images do not depend on thread or queue order.
// Rust twin: src/cpu/sampler.rs.
#import "lib/rng.wgsl"

// Dimensions in a fixed order, so switching an effect on does not reshuffle the others.
const DIM_PIXEL: u32 = 0u;          // 2D: position inside the pixel
const DIM_TIME: u32 = 2u;           // 1D: shutter time (reserved)
const DIM_LENS: u32 = 3u;           // 2D: lens position (reserved)
const DIM_FIRST_BOUNCE: u32 = 5u;
const DIMS_PER_BOUNCE: u32 = 8u;
// Offsets inside a bounce's block of dimensions.
const BOUNCE_LIGHT_CHOICE: u32 = 0u;   // 1D
const BOUNCE_LIGHT_POSITION: u32 = 1u; // 2D
const BOUNCE_BSDF: u32 = 3u;           // 2D
const BOUNCE_ROULETTE: u32 = 5u;       // 1D; 6 and 7 reserved

struct SampleKey {
    pixel: u32,
    index: u32,
    seed: u32,
}

fn bounce_dimension(depth: u32, offset: u32) -> u32 {
    return DIM_FIRST_BOUNCE + depth * DIMS_PER_BOUNCE + offset;
}

// Independent sampler: uniform random values, one hash per dimension.
fn sample_1d(key: SampleKey, dimension: u32) -> f32 {
    return u32_to_unit_float(pcg4d(vec4u(key.pixel, key.index, dimension, key.seed)).x);
}

fn sample_2d(key: SampleKey, dimension: u32) -> vec2f {
    return vec2f(sample_1d(key, dimension), sample_1d(key, dimension + 1u));
}
