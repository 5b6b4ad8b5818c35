//! Twin of `shaders/lib/film.wgsl`: running means and M2 (of the colour and of its luminance),
//! merged one batch at a time.

use super::color::luminance;
use crate::device_data::layouts::FilmPixel;
use glam::Vec3;

/// Running statistics of some samples (Welford one at a time, Chan to merge).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Running {
    pub mean: Vec3,
    pub m2: Vec3,
    pub luminance_m2: f32,
    pub count: u32,
}

pub fn running_add(r: Running, x: Vec3) -> Running {
    let count = r.count + 1;
    let delta = x - r.mean;
    let mean = r.mean + delta / count as f32;
    let y = luminance(x);
    let luminance_m2 = r.luminance_m2 + (y - luminance(r.mean)) * (y - luminance(mean));
    Running { mean, m2: r.m2 + delta * (x - mean), luminance_m2, count }
}

pub fn running_merge(a: Running, b: Running) -> Running {
    if b.count == 0 {
        return a;
    }
    let count = a.count + b.count;
    let delta = b.mean - a.mean;
    let weight = b.count as f32 / count as f32;
    let delta_y = luminance(delta);
    Running {
        mean: a.mean + delta * weight,
        m2: a.m2 + b.m2 + delta * delta * (a.count as f32 * weight),
        luminance_m2: a.luminance_m2 + b.luminance_m2 + delta_y * delta_y * (a.count as f32 * weight),
        count,
    }
}

/// A pass's samples of one pixel: all of them, and those of even sample index.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SampleBatch {
    pub all: Running,
    pub even: Running,
}

/// 2^62: a sample is kept when below this in magnitude and finite.
pub const MAX_SAMPLE_MAGNITUDE: f32 = 4.611_686e18;

pub fn is_accumulable(x: Vec3) -> bool {
    x.to_array().iter().all(|c| c.to_bits() & 0x7f80_0000 != 0x7f80_0000 && c.abs() < MAX_SAMPLE_MAGNITUDE)
}

pub fn batch_add(batch: SampleBatch, x: Vec3, sample_index: u32) -> SampleBatch {
    let even = if sample_index.is_multiple_of(2) { running_add(batch.even, x) } else { batch.even };
    SampleBatch { all: running_add(batch.all, x), even }
}

pub fn film_merge(pixel: FilmPixel, batch: SampleBatch, dropped: u32) -> FilmPixel {
    let held = pixel_batch(&pixel);
    let (all, even) = (running_merge(held.all, batch.all), running_merge(held.even, batch.even));
    FilmPixel {
        mean: all.mean.to_array(),
        sample_count: all.count,
        m2: all.m2.to_array(),
        dropped: pixel.dropped + dropped,
        even_mean: even.mean.to_array(),
        even_count: even.count,
        even_m2: even.m2.to_array(),
        luminance_m2: all.luminance_m2,
        even_luminance_m2: even.luminance_m2,
        ..Default::default()
    }
}

/// A pixel's statistics as one batch, so two films of the same render's disjoint samples merge
/// (`render::part::merge`; host only).
pub fn pixel_batch(pixel: &FilmPixel) -> SampleBatch {
    SampleBatch {
        all: Running { mean: pixel.mean.into(), m2: pixel.m2.into(), luminance_m2: pixel.luminance_m2, count: pixel.sample_count },
        even: Running { mean: pixel.even_mean.into(), m2: pixel.even_m2.into(), luminance_m2: pixel.even_luminance_m2, count: pixel.even_count },
    }
}

/// Sample variance of a pixel's luminance (0 with fewer than two samples).
pub fn pixel_luminance_variance(pixel: &FilmPixel) -> f32 {
    if pixel.sample_count < 2 { 0.0 } else { pixel.luminance_m2 / (pixel.sample_count - 1) as f32 }
}

/// Per-channel sample variance of a pixel (0 with fewer than two samples).
pub fn pixel_variance(pixel: &FilmPixel) -> Vec3 {
    if pixel.sample_count < 2 { Vec3::ZERO } else { Vec3::from(pixel.m2) / (pixel.sample_count - 1) as f32 }
}
