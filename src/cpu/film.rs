//! Twin of `shaders/lib/film.wgsl`: running means, merged one batch at a time.

use crate::gpu::layouts::FilmPixel;
use glam::Vec3;

pub fn batch_mean_add(mean: Vec3, count_after: u32, x: Vec3) -> Vec3 {
    mean + (x - mean) / count_after as f32
}

pub fn film_merge(pixel: FilmPixel, batch_mean: Vec3, batch_count: u32) -> FilmPixel {
    let count = pixel.sample_count + batch_count;
    let weight = batch_count as f32 / count as f32;
    let mean = Vec3::from(pixel.mean);
    FilmPixel { mean: (mean + (batch_mean - mean) * weight).to_array(), sample_count: count }
}

/// NaN and infinities by bit pattern, as the shader does.
pub fn is_finite_vec3(v: Vec3) -> bool {
    v.to_array().iter().all(|x| x.to_bits() & 0x7f80_0000 != 0x7f80_0000)
}
