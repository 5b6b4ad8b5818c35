//! Twin of `shaders/lib/sampler.wgsl`: the sample stream as a pure function of
//! (pixel, sample index, dimension, seed), for every sampler, bit for bit.

use super::rng::{ONE_MINUS_EPSILON, pcg4d, u32_to_unit_float};
use crate::device_data::sampler_data::{SamplerData, SamplerKind};

pub const DIM_PIXEL: u32 = 0;
pub const DIM_TIME: u32 = 2;
pub const DIM_LENS: u32 = 3;
pub const DIM_FIRST_BOUNCE: u32 = 5;
pub const DIMS_PER_BOUNCE: u32 = 8;
pub const BOUNCE_LIGHT_CHOICE: u32 = 0;
pub const BOUNCE_LIGHT_POSITION: u32 = 1;
pub const BOUNCE_BSDF: u32 = 3;
pub const BOUNCE_ROULETTE: u32 = 5;
pub const BOUNCE_LOBE: u32 = 6;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleKey {
    pub pixel: u32,
    pub index: u32,
    pub seed: u32,
}

pub fn bounce_dimension(depth: u32, offset: u32) -> u32 {
    DIM_FIRST_BOUNCE + depth * DIMS_PER_BOUNCE + offset
}

pub fn dimension_seed(key: SampleKey, dimension: u32, salt: u32) -> u32 {
    pcg4d([key.pixel, dimension, key.seed, salt])[1]
}

pub fn independent_1d(key: SampleKey, dimension: u32) -> f32 {
    u32_to_unit_float(pcg4d([key.pixel, key.index, dimension, key.seed])[0])
}

/// Kensler's permutation (Correlated Multi-Jittered Sampling, 2013).
pub fn permute_element(index: u32, n: u32, seed: u32) -> u32 {
    let mut w = n.wrapping_sub(1);
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    let mut i = index;
    loop {
        i ^= seed;
        i = i.wrapping_mul(0xe170893d);
        i ^= seed >> 16;
        i ^= (i & w) >> 4;
        i ^= seed >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= seed >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (seed >> 27));
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < n {
            break;
        }
    }
    // A rotation by seed mod n (Kensler adds the full seed, which wraps past 2^32 and can collide).
    (i + seed % n) % n
}

pub fn integer_sqrt(n: u32) -> u32 {
    let mut r = (n as f32).sqrt() as u32;
    if r * r > n {
        r -= 1;
    } else if (r + 1) * (r + 1) <= n {
        r += 1;
    }
    r
}

pub fn stratified_1d(sampler: &SamplerData, key: SampleKey, dimension: u32) -> f32 {
    let strata = sampler.strata;
    if key.index >= strata {
        return independent_1d(key, dimension);
    }
    let stratum = permute_element(key.index, strata, dimension_seed(key, dimension, 1));
    ((stratum as f32 + independent_1d(key, dimension)) / strata as f32).min(ONE_MINUS_EPSILON)
}

pub fn stratified_2d(sampler: &SamplerData, key: SampleKey, dimension: u32) -> [f32; 2] {
    let n = integer_sqrt(sampler.strata);
    if key.index >= n * n {
        return [independent_1d(key, dimension), independent_1d(key, dimension + 1)];
    }
    let stratum = permute_element(key.index, n * n, dimension_seed(key, dimension, 1));
    let jitter = [independent_1d(key, dimension), independent_1d(key, dimension + 1)];
    let cell = [(stratum % n) as f32, (stratum / n) as f32];
    [0, 1].map(|c| ((cell[c] + jitter[c]) / n as f32).min(ONE_MINUS_EPSILON))
}

/// Index i of a round through the pattern, shuffled; in two levels, the first level's points
/// first (shuffled among themselves), then the others.
pub fn poisson_index(i: u32, points: u32, first_level: u32, seed: u32) -> u32 {
    if first_level == 0 {
        permute_element(i, points, seed)
    } else if i < first_level {
        permute_element(i, first_level, seed)
    } else {
        first_level + permute_element(i - first_level, points - first_level, seed)
    }
}

pub fn poisson_2d(sampler: &SamplerData, key: SampleKey, dimension: u32) -> [f32; 2] {
    let points = sampler.pattern.len() as u32;
    let round = key.index / points;
    let seed = dimension_seed(key, dimension, 2u32.wrapping_add(round));
    let point = sampler.pattern[poisson_index(key.index % points, points, sampler.first_level, seed) as usize];
    let shift = [u32_to_unit_float(pcg4d([seed, 1, 2, 3])[0]), u32_to_unit_float(pcg4d([seed, 4, 5, 6])[0])];
    [0, 1].map(|c| {
        let p = point[c] + shift[c];
        if p >= 1.0 { p - 1.0 } else { p }
    })
}

/// Burley, "Practical Hash-based Owen Scrambling" (JCGT 2020).
pub fn laine_karras_permutation(x: u32, seed: u32) -> u32 {
    let mut v = x.wrapping_add(seed);
    v ^= v.wrapping_mul(0x6c50b47c);
    v ^= v.wrapping_mul(0xb82f1e52);
    v ^= v.wrapping_mul(0xc7afe638);
    v ^= v.wrapping_mul(0x8d22f6e6);
    v
}

pub fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
}

pub fn sobol_dimension_1(index: u32) -> u32 {
    let (mut result, mut v, mut i) = (0u32, 0x8000_0000u32, index);
    while i != 0 {
        if i & 1 != 0 {
            result ^= v;
        }
        i >>= 1;
        v ^= v >> 1;
    }
    result
}

pub fn sobol_2d(key: SampleKey, dimension: u32) -> [f32; 2] {
    let seed = dimension_seed(key, dimension, 0x50b01);
    let index = nested_uniform_scramble(key.index, seed);
    let x = nested_uniform_scramble(index.reverse_bits(), pcg4d([seed, 1, 0, 0])[0]);
    let y = nested_uniform_scramble(sobol_dimension_1(index), pcg4d([seed, 2, 0, 0])[0]);
    [u32_to_unit_float(x), u32_to_unit_float(y)]
}

pub fn sobol_1d(key: SampleKey, dimension: u32) -> f32 {
    sobol_2d(key, dimension)[0]
}

pub fn sample_1d(sampler: &SamplerData, key: SampleKey, dimension: u32) -> f32 {
    match sampler.kind {
        SamplerKind::Stratified => stratified_1d(sampler, key, dimension),
        SamplerKind::Poisson => poisson_2d(sampler, key, dimension)[0],
        SamplerKind::Sobol => sobol_1d(key, dimension),
        SamplerKind::Independent => independent_1d(key, dimension),
    }
}

pub fn sample_2d(sampler: &SamplerData, key: SampleKey, dimension: u32) -> [f32; 2] {
    match sampler.kind {
        SamplerKind::Stratified => stratified_2d(sampler, key, dimension),
        SamplerKind::Poisson => poisson_2d(sampler, key, dimension),
        SamplerKind::Sobol => sobol_2d(key, dimension),
        SamplerKind::Independent => [independent_1d(key, dimension), independent_1d(key, dimension + 1)],
    }
}
