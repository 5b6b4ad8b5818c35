// The sample stream: a value is a pure function of (pixel, sample index, dimension, seed), so any
// path can be replayed on the CPU and images do not depend on thread or queue order.
// Rust twin: src/cpu/sampler.rs (host-side data: src/device_data/sampler_data.rs).
#import "lib/rng.wgsl"

// Dimensions in a fixed order, so switching an effect on does not reshuffle the others.
const DIM_PIXEL: u32 = 0u;          // 2D: position inside the pixel
const DIM_TIME: u32 = 2u;           // 1D: shutter time (moving scenes)
const DIM_LENS: u32 = 3u;           // 2D: lens position (thin lens)
const DIM_FIRST_BOUNCE: u32 = 5u;
const DIMS_PER_BOUNCE: u32 = 8u;
// Offsets inside a bounce's block of dimensions.
const BOUNCE_LIGHT_CHOICE: u32 = 0u;   // 1D
const BOUNCE_LIGHT_POSITION: u32 = 1u; // 2D
const BOUNCE_BSDF: u32 = 3u;           // 2D
const BOUNCE_ROULETTE: u32 = 5u;       // 1D
const BOUNCE_LOBE: u32 = 6u;           // 1D: which BSDF lobe; 7 reserved

const SAMPLER_INDEPENDENT: u32 = 0u;
const SAMPLER_STRATIFIED: u32 = 1u;
const SAMPLER_POISSON: u32 = 2u;
const SAMPLER_SOBOL: u32 = 3u;

// Specialization: one pipeline per sampler, so a render runs only its sampler's code.
override SAMPLER: u32 = SAMPLER_INDEPENDENT;
// Stratified: strata per 1D dimension (the render's samples per pixel); per 2D pair the largest
// square n x n below it.
override STRATA: u32 = 1u;
// Poisson disk: points in the tileable pattern.
override POISSON_POINTS: u32 = 1u;
// Mitchell's two levels: the pattern's first points are a sparser Poisson-disk set, which a
// pixel's first samples take (0: one level).
override POISSON_FIRST_LEVEL: u32 = 0u;

// The Poisson-disk pattern, two points per element (x0, y0, x1, y1), in [0, 1)^2.
struct SamplePattern {
    points: array<vec4f, 2048>,
}
@group(0) @binding(9) var<uniform> sample_pattern: SamplePattern;

struct SampleKey {
    pixel: u32,
    index: u32,
    seed: u32,
}

fn bounce_dimension(depth: u32, offset: u32) -> u32 {
    return DIM_FIRST_BOUNCE + depth * DIMS_PER_BOUNCE + offset;
}

// A value per (pixel, dimension, seed, salt) that does not depend on the sample index: the
// scramble and permutation seeds of the structured samplers.
fn dimension_seed(key: SampleKey, dimension: u32, salt: u32) -> u32 {
    return pcg4d(vec4u(key.pixel, dimension, key.seed, salt)).y;
}

// Independent: uniform random values, one hash per dimension.
fn independent_1d(key: SampleKey, dimension: u32) -> f32 {
    return u32_to_unit_float(pcg4d(vec4u(key.pixel, key.index, dimension, key.seed)).x);
}

// Element i of a pseudo-random permutation of 0 .. n-1 chosen by `seed`: Kensler, "Correlated
// Multi-Jittered Sampling" (Pixar 2013), a bijective hash on the next power of two, cycle-walked
// into range.
fn permute_element(index: u32, n: u32, seed: u32) -> u32 {
    var w = n - 1u;
    w |= w >> 1u;
    w |= w >> 2u;
    w |= w >> 4u;
    w |= w >> 8u;
    w |= w >> 16u;
    var i = index;
    loop {
        i ^= seed;
        i *= 0xe170893du;
        i ^= seed >> 16u;
        i ^= (i & w) >> 4u;
        i ^= seed >> 8u;
        i *= 0x0929eb3fu;
        i ^= seed >> 23u;
        i ^= (i & w) >> 1u;
        i *= 1u | (seed >> 27u);
        i *= 0x6935fa69u;
        i ^= (i & w) >> 11u;
        i *= 0x74dcb303u;
        i ^= (i & w) >> 2u;
        i *= 0x9e501cc3u;
        i ^= (i & w) >> 2u;
        i *= 0xc860a3dfu;
        i &= w;
        i ^= i >> 5u;
        if i < n {
            break;
        }
    }
    // A rotation by seed mod n (Kensler adds the full seed, which wraps past 2^32 and can collide).
    return (i + seed % n) % n;
}

// floor(sqrt(n)) exactly, for n < 2^24.
fn integer_sqrt(n: u32) -> u32 {
    var r = u32(sqrt(f32(n)));
    if r * r > n {
        r -= 1u;
    } else if (r + 1u) * (r + 1u) <= n {
        r += 1u;
    }
    return r;
}

// Stratified (jittered): sample i of a pixel falls in stratum permute(i) of STRATA, jittered
// inside it; each dimension has its own permutation, so strata are not correlated across
// dimensions (pbrt-v4's padding). Samples past the strata are independent.
fn stratified_1d(key: SampleKey, dimension: u32) -> f32 {
    if key.index >= STRATA {
        return independent_1d(key, dimension);
    }
    let stratum = permute_element(key.index, STRATA, dimension_seed(key, dimension, 1u));
    return min((f32(stratum) + independent_1d(key, dimension)) / f32(STRATA), ONE_MINUS_EPSILON);
}

fn stratified_2d(key: SampleKey, dimension: u32) -> vec2f {
    let n = integer_sqrt(STRATA);
    if key.index >= n * n {
        return vec2f(independent_1d(key, dimension), independent_1d(key, dimension + 1u));
    }
    let stratum = permute_element(key.index, n * n, dimension_seed(key, dimension, 1u));
    let jitter = vec2f(independent_1d(key, dimension), independent_1d(key, dimension + 1u));
    let cell = vec2f(f32(stratum % n), f32(stratum / n));
    return min((cell + jitter) / f32(n), vec2f(ONE_MINUS_EPSILON));
}

// Poisson disk: the host's tileable pattern (src/device_data/sampler_data.rs), its points in a
// per-pixel random order and shifted toroidally per pixel and dimension (a new order and shift
// for every round through the pattern). 1D dimensions take the first coordinate.
fn poisson_point(i: u32) -> vec2f {
    let pair = sample_pattern.points[i / 2u];
    return select(pair.zw, pair.xy, i % 2u == 0u);
}

// Index i of a round through the pattern, shuffled; in two levels, the first level's points
// first (shuffled among themselves), then the others.
fn poisson_index(i: u32, seed: u32) -> u32 {
    if POISSON_FIRST_LEVEL == 0u {
        return permute_element(i, POISSON_POINTS, seed);
    }
    if i < POISSON_FIRST_LEVEL {
        return permute_element(i, POISSON_FIRST_LEVEL, seed);
    }
    return POISSON_FIRST_LEVEL + permute_element(i - POISSON_FIRST_LEVEL, POISSON_POINTS - POISSON_FIRST_LEVEL, seed);
}

fn poisson_2d(key: SampleKey, dimension: u32) -> vec2f {
    let round = key.index / POISSON_POINTS;
    let seed = dimension_seed(key, dimension, 2u + round);
    let point = poisson_point(poisson_index(key.index % POISSON_POINTS, seed));
    let shift = vec2f(u32_to_unit_float(pcg4d(vec4u(seed, 1u, 2u, 3u)).x), u32_to_unit_float(pcg4d(vec4u(seed, 4u, 5u, 6u)).x));
    let p = point + shift;
    return select(p, p - vec2f(1.0), p >= vec2f(1.0));
}

// Owen-scrambled Sobol' by hashing: Burley, "Practical Hash-based Owen Scrambling" (JCGT 2020).
// Every 2D pair of dimensions is a (0,2)-sequence (Sobol' dimensions 0 and 1), its points shuffled
// per pixel and dimension by scrambling the index and then Owen-scrambled per coordinate. The
// shuffle keeps each power-of-two prefix of a pixel's samples a (0,m,2)-net.
fn laine_karras_permutation(x: u32, seed: u32) -> u32 {
    var v = x + seed;
    v ^= v * 0x6c50b47cu;
    v ^= v * 0xb82f1e52u;
    v ^= v * 0xc7afe638u;
    v ^= v * 0x8d22f6e6u;
    return v;
}

fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    return reverseBits(laine_karras_permutation(reverseBits(x), seed));
}

// The second Sobol' dimension: direction numbers v_{k+1} = v_k ^ (v_k >> 1) from v_0 = 2^31.
fn sobol_dimension_1(index: u32) -> u32 {
    var result = 0u;
    var v = 0x80000000u;
    var i = index;
    while i != 0u {
        if (i & 1u) != 0u {
            result ^= v;
        }
        i >>= 1u;
        v ^= v >> 1u;
    }
    return result;
}

fn sobol_2d(key: SampleKey, dimension: u32) -> vec2f {
    let seed = dimension_seed(key, dimension, 0x50b01u);
    let index = nested_uniform_scramble(key.index, seed);
    let x = nested_uniform_scramble(reverseBits(index), pcg4d(vec4u(seed, 1u, 0u, 0u)).x);
    let y = nested_uniform_scramble(sobol_dimension_1(index), pcg4d(vec4u(seed, 2u, 0u, 0u)).x);
    return vec2f(u32_to_unit_float(x), u32_to_unit_float(y));
}

fn sobol_1d(key: SampleKey, dimension: u32) -> f32 {
    let seed = dimension_seed(key, dimension, 0x50b01u);
    let index = nested_uniform_scramble(key.index, seed);
    return u32_to_unit_float(nested_uniform_scramble(reverseBits(index), pcg4d(vec4u(seed, 1u, 0u, 0u)).x));
}

fn sample_1d(key: SampleKey, dimension: u32) -> f32 {
    switch SAMPLER {
        case SAMPLER_STRATIFIED: {
            return stratified_1d(key, dimension);
        }
        case SAMPLER_POISSON: {
            return poisson_2d(key, dimension).x;
        }
        case SAMPLER_SOBOL: {
            return sobol_1d(key, dimension);
        }
        default: {
            return independent_1d(key, dimension);
        }
    }
}

// A 2D sample uses dimensions `dimension` and `dimension + 1` together.
fn sample_2d(key: SampleKey, dimension: u32) -> vec2f {
    switch SAMPLER {
        case SAMPLER_STRATIFIED: {
            return stratified_2d(key, dimension);
        }
        case SAMPLER_POISSON: {
            return poisson_2d(key, dimension);
        }
        case SAMPLER_SOBOL: {
            return sobol_2d(key, dimension);
        }
        default: {
            return vec2f(independent_1d(key, dimension), independent_1d(key, dimension + 1u));
        }
    }
}
