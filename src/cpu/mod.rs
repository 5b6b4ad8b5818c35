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
pub mod scene;
pub mod surface;
pub mod texture;
pub mod wavefront;

use crate::device_data::layouts::{FilmPixel, ListedSample, PassParams};
use crate::device_data::scene_data::SceneData;
use glam::Vec3;
use rayon::prelude::*;
use wavefront::{RayCounts, accumulate, trace_path};

/// What a pass traced.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassStatistics {
    pub rays: RayCounts,
}

/// Renders one batch into `film`, a tile of the image's film (row-major, from pixel
/// `pass.tile_first_pixel` on, as the GPU's `accumulate` indexes it); a batch of `listed_pixels`
/// samples the entries of `pixel_list` it covers.
pub fn render_pass(scene: &SceneData, pass: &PassParams, pixel_list: &[[u32; 2]], film: &mut [FilmPixel]) -> PassStatistics {
    if pass.listed_pixels != 0 {
        return render_listed_pass(scene, pass, &pixel_list[pass.first_pixel as usize..][..pass.pixel_count as usize], film);
    }
    let first = (pass.first_pixel - pass.tile_first_pixel) as usize;
    let range = first..first + pass.pixel_count as usize;
    film[range]
        .par_iter_mut()
        .enumerate()
        .map(|(local, pixel)| {
            let mut stats = PassStatistics::default();
            let samples = (0..pass.samples_per_pixel).map(|s| {
                let (path, counts) = trace_path(scene, pass, local as u32 + s * pass.pixel_count, None);
                stats.rays += counts;
                Vec3::from(path.radiance) * path.filter_weight
            });
            accumulate(pixel, pass.first_sample, samples);
            stats
        })
        .reduce(PassStatistics::default, |mut a, b| {
            a.rays += b.rays;
            a
        })
}

/// The pixels of a list, each (pixel, first sample) a batch of its own: the same sample keys as
/// the GPU's `batch_pixel` gives them.
fn render_listed_pass(scene: &SceneData, pass: &PassParams, pixels: &[[u32; 2]], film: &mut [FilmPixel]) -> PassStatistics {
    let updated: Vec<(usize, FilmPixel, PassStatistics)> = pixels
        .par_iter()
        .map(|&[pixel, first_sample]| {
            let own = PassParams { first_pixel: pixel, pixel_count: 1, first_sample, path_count: pass.samples_per_pixel, listed_pixels: 0, ..*pass };
            let mut stats = PassStatistics::default();
            let index = (pixel - pass.tile_first_pixel) as usize;
            let mut value = film[index];
            let samples = (0..own.samples_per_pixel).map(|s| {
                let (path, counts) = trace_path(scene, &own, s, None);
                stats.rays += counts;
                Vec3::from(path.radiance) * path.filter_weight
            });
            accumulate(&mut value, first_sample, samples);
            (index, value, stats)
        })
        .collect();
    let mut total = PassStatistics::default();
    for (index, value, stats) in updated {
        film[index] = value;
        total.rays += stats.rays;
    }
    total
}

/// Traces the samples of a list (a `LIST_SAMPLES` batch), each with the sample key of its pixel
/// and index: its radiance, not accumulated.
pub fn trace_samples(scene: &SceneData, pass: &PassParams, samples: &[ListedSample]) -> (Vec<Vec3>, RayCounts) {
    let traced: Vec<(Vec3, RayCounts)> = samples
        .par_iter()
        .map(|sample| {
            let own = PassParams { first_pixel: sample.pixel, pixel_count: 1, first_sample: sample.index, samples_per_pixel: 1, path_count: 1, listed_pixels: 0, ..*pass };
            let (path, counts) = trace_path(scene, &own, 0, Some(sample));
            (Vec3::from(path.radiance) * path.filter_weight, counts)
        })
        .collect();
    let mut rays = RayCounts::default();
    for (_, counts) in &traced {
        rays += *counts;
    }
    (traced.into_iter().map(|(x, _)| x).collect(), rays)
}
