//! The CPU reference kernel: the same estimator as the WGSL wavefront, module for module
//! (`shaders/lib/x.wgsl` <-> `cpu::x`, `shaders/wavefront/*.wgsl` <-> `cpu::wavefront`), on the
//! same sample stream, multithreaded over pixels with rayon.

pub mod alpha;
pub mod bsdf;
pub mod bvh;
pub mod camera;
pub mod color;
pub mod distribution;
pub mod environment;
pub mod film;
pub mod filter;
pub mod intersect;
pub mod light;
pub mod motion;
pub mod rng;
pub mod sampler;
pub mod sampling;
pub mod surface;
pub mod texture;
pub mod wavefront;

use crate::gpu::layouts::{FilmPixel, PassParams};
use crate::render::scene_data::SceneData;
use glam::Vec3;
use rayon::prelude::*;
use wavefront::{RayCounts, accumulate, trace_path};

/// What a pass traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassStatistics {
    pub rays: RayCounts,
}

/// Renders one batch into `film` (one entry per pixel of the whole image, row-major).
pub fn render_pass(scene: &SceneData, pass: &PassParams, film: &mut [FilmPixel]) -> PassStatistics {
    let range = pass.first_pixel as usize..(pass.first_pixel + pass.pixel_count) as usize;
    film[range]
        .par_iter_mut()
        .enumerate()
        .map(|(local, pixel)| {
            let mut stats = PassStatistics::default();
            let samples = (0..pass.samples_per_pixel).map(|s| {
                let (path, counts) = trace_path(scene, pass, local as u32 + s * pass.pixel_count);
                stats.rays += counts;
                Vec3::from(path.radiance) * path.filter_weight
            });
            accumulate(pixel, samples);
            stats
        })
        .reduce(PassStatistics::default, |mut a, b| {
            a.rays += b.rays;
            a
        })
}
