//! Twin of `shaders/lib/film.wgsl`: running means and M2 (of the colour and of its luminance),
//! merged one batch at a time.

use super::color::luminance;
use crate::gpu::layouts::FilmPixel;
use glam::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleBatch {
    pub mean: Vec3,
    pub m2: Vec3,
    pub luminance_m2: f32,
    pub count: u32,
}

/// 2^62: a sample is kept when below this in magnitude and finite.
pub const MAX_SAMPLE_MAGNITUDE: f32 = 4.611_686e18;

pub fn is_accumulable(x: Vec3) -> bool {
    x.to_array().iter().all(|c| c.to_bits() & 0x7f80_0000 != 0x7f80_0000 && c.abs() < MAX_SAMPLE_MAGNITUDE)
}

pub fn batch_add(batch: SampleBatch, x: Vec3) -> SampleBatch {
    let count = batch.count + 1;
    let delta = x - batch.mean;
    let mean = batch.mean + delta / count as f32;
    let y = luminance(x);
    let luminance_m2 = batch.luminance_m2 + (y - luminance(batch.mean)) * (y - luminance(mean));
    SampleBatch { mean, m2: batch.m2 + delta * (x - mean), luminance_m2, count }
}

pub fn film_merge(pixel: FilmPixel, batch: SampleBatch, dropped: u32) -> FilmPixel {
    let mut out = pixel;
    out.dropped += dropped;
    if batch.count == 0 {
        return out;
    }
    let count = pixel.sample_count + batch.count;
    let (mean, m2) = (Vec3::from(pixel.mean), Vec3::from(pixel.m2));
    let delta = batch.mean - mean;
    let weight = batch.count as f32 / count as f32;
    out.mean = (mean + delta * weight).to_array();
    out.m2 = (m2 + batch.m2 + delta * delta * (pixel.sample_count as f32 * weight)).to_array();
    let delta_y = luminance(delta);
    out.luminance_m2 = pixel.luminance_m2 + batch.luminance_m2 + delta_y * delta_y * (pixel.sample_count as f32 * weight);
    out.sample_count = count;
    out
}

/// Sample variance of a pixel's luminance (0 with fewer than two samples).
pub fn pixel_luminance_variance(pixel: &FilmPixel) -> f32 {
    if pixel.sample_count < 2 { 0.0 } else { pixel.luminance_m2 / (pixel.sample_count - 1) as f32 }
}

/// Per-channel sample variance of a pixel (0 with fewer than two samples).
pub fn pixel_variance(pixel: &FilmPixel) -> Vec3 {
    if pixel.sample_count < 2 { Vec3::ZERO } else { Vec3::from(pixel.m2) / (pixel.sample_count - 1) as f32 }
}
