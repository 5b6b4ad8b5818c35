//! Twin of `shaders/lib/sampler.wgsl`: the sample stream as a pure function of
//! (pixel, sample index, dimension, seed).

use super::rng::{pcg4d, u32_to_unit_float};

pub const DIM_PIXEL: u32 = 0;
pub const DIM_TIME: u32 = 2;
pub const DIM_LENS: u32 = 3;
pub const DIM_FIRST_BOUNCE: u32 = 5;
pub const DIMS_PER_BOUNCE: u32 = 8;
pub const BOUNCE_LIGHT_CHOICE: u32 = 0;
pub const BOUNCE_LIGHT_POSITION: u32 = 1;
pub const BOUNCE_BSDF: u32 = 3;
pub const BOUNCE_ROULETTE: u32 = 5;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleKey {
    pub pixel: u32,
    pub index: u32,
    pub seed: u32,
}

pub fn bounce_dimension(depth: u32, offset: u32) -> u32 {
    DIM_FIRST_BOUNCE + depth * DIMS_PER_BOUNCE + offset
}

pub fn sample_1d(key: SampleKey, dimension: u32) -> f32 {
    u32_to_unit_float(pcg4d([key.pixel, key.index, dimension, key.seed])[0])
}

pub fn sample_2d(key: SampleKey, dimension: u32) -> [f32; 2] {
    [sample_1d(key, dimension), sample_1d(key, dimension + 1)]
}
