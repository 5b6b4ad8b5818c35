//! Whitted's recursion and Kajiya's split nodes on analytic integrands, driven as the renderer
//! drives them (rounds of listed samples), without tracing a ray.

use glam::{Vec2, Vec3};
use std::collections::HashSet;
use strata::cpu::sampler::{DIM_PIXEL, SampleKey, sample_2d};
use strata::device_data::layouts::{FilmPixel, ListedSample};
use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings, MITCHELL_CONTRAST};
use strata::render::kajiya::Kajiya;
use strata::render::region::Region;
use strata::device_data::sampler_data::{SamplerData, SamplerKind};
use strata::render::whitted::Whitted;
use strata::render::RenderSettings;

/// Runs Whitted's rounds on `image` (film position to radiance), each listed sample a point.
/// Returns the squares, the film, and every (pixel, index) requested.
fn run_whitted(width: u32, height: u32, depth: u32, image: impl Fn(Vec2) -> Vec3) -> (Vec<Region>, Vec<FilmPixel>, Vec<ListedSample>, usize) {
    let (whitted, all) = run_whitted_in(width, height, depth, &image, |_| None);
    (whitted.regions(), whitted.film(), all, whitted.evaluated_points())
}

/// The same, with `memory_left(round)` bytes of host memory before each round (from 0).
fn run_whitted_in(width: u32, height: u32, depth: u32, image: impl Fn(Vec2) -> Vec3, memory_left: impl Fn(u32) -> Option<u64>) -> (Whitted, Vec<ListedSample>) {
    let mut whitted = Whitted::new(width, height, depth, 2, MITCHELL_CONTRAST);
    let mut all = Vec::new();
    for round in 0.. {
        let samples = whitted.next_samples(memory_left(round));
        if samples.is_empty() {
            break;
        }
        let values: Vec<Vec3> = samples.iter().map(|s| image(Vec2::new((s.pixel % width) as f32, (s.pixel / width) as f32) + s.region().0)).collect();
        whitted.absorb(&values);
        all.extend(samples);
    }
    (whitted, all)
}

/// A round the host's memory cannot hold is not taken: the recursion stops with the squares it
/// has, which are the squares of the recursion to that depth, and says so with the numbers.
#[test]
fn whitted_stops_splitting_where_the_next_round_would_not_fit_in_memory() {
    let (width, height) = (24, 16);
    let image = |p: Vec2| if p.x + 0.31 * p.y - 9.17 < 0.0 { Vec3::ONE } else { Vec3::ZERO };
    for rounds in [1, 2] {
        // Rounds 0 .. rounds fit; the next needs a byte more than is left.
        let (stopped, _) = run_whitted_in(width, height, 3, image, |round| if round < rounds { None } else { Some(0) });
        let (shallow, _) = run_whitted_in(width, height, rounds - 1, image, |_| None);
        let message = stopped.stopped_short.clone().expect("the recursion says why it stopped");
        assert!(message.contains(&format!("stopped splitting at depth {} of 3", rounds - 1)) && message.contains("corners need about") && message.contains("GiB is left"), "{message}");
        assert!(shallow.stopped_short.is_none());
        let sorted = |mut r: Vec<Region>| {
            r.sort_by_key(|r| (r.pixel, r.lo, r.hi));
            r
        };
        assert_eq!(sorted(stopped.regions()), sorted(shallow.regions()), "{rounds} rounds: the squares of the recursion to depth {}", rounds - 1);
        assert_eq!(stopped.evaluated_points(), shallow.evaluated_points());
        for (a, b) in stopped.film().iter().zip(shallow.film()) {
            assert_eq!(a.sample_count, b.sample_count);
            assert!((0..3).all(|c| (a.mean[c] - b.mean[c]).abs() <= 1e-6), "{a:?} against {b:?}");
        }
    }
    // With room, every round is taken.
    let (roomy, _) = run_whitted_in(width, height, 3, image, |_| Some(u64::MAX));
    assert!(roomy.stopped_short.is_none());
}

#[test]
fn whitted_splits_where_an_edge_crosses_a_pixel_and_nowhere_else() {
    // White left of a slanted line, black right of it. A line through a square's interior has
    // corners on both sides, so exactly the crossed pixels split, down to the maximum depth.
    let (width, height, depth) = (24, 16, 3);
    let side = |p: Vec2| p.x + 0.31 * p.y - 9.17;
    let image = |p: Vec2| if side(p) < 0.0 { Vec3::ONE } else { Vec3::ZERO };
    let (regions, film, samples, points) = run_whitted(width, height, depth, image);
    for pixel in 0..width * height {
        let (x, y) = ((pixel % width) as f32, (pixel / width) as f32);
        let corners = [side(Vec2::new(x, y)), side(Vec2::new(x + 1.0, y)), side(Vec2::new(x, y + 1.0)), side(Vec2::new(x + 1.0, y + 1.0))];
        let crossed = corners.iter().any(|&s| s < 0.0) && corners.iter().any(|&s| s >= 0.0);
        let squares: Vec<&Region> = regions.iter().filter(|r| r.pixel == pixel).collect();
        if !crossed {
            assert_eq!(squares.len(), 1, "pixel ({x}, {y}) is not crossed by the edge but was split");
            continue;
        }
        assert!(squares.len() > 1, "pixel ({x}, {y}) is crossed by the edge but was not split");
        let finest = strata::device_data::layouts::REGION_UNITS >> depth;
        assert!(squares.iter().all(|r| r.hi[0] - r.lo[0] >= finest), "pixel ({x}, {y}): a square below the maximum depth");
        assert!(squares.iter().any(|r| r.hi[0] - r.lo[0] == finest), "pixel ({x}, {y}): the recursion did not reach its maximum depth");
        // The area-weighted corner means lie within a sub-square's area of the coverage.
        let truth = coverage(|p| side(p) < 0.0, x, y);
        assert!((film[pixel as usize].mean[0] as f64 - truth).abs() < 2.0 / 64.0, "pixel ({x}, {y}): {} against coverage {truth}", film[pixel as usize].mean[0]);
    }
    // Shared corners once: no sample asked for twice, and as many points as distinct corners.
    let distinct: HashSet<(u32, u32)> = samples.iter().map(|s| (s.pixel, s.index)).collect();
    assert_eq!(distinct.len(), samples.len(), "a sample was traced twice");
    assert_eq!(samples.len(), 2 * points);
    assert!(points < ((width + 1) * (height + 1)) as usize + regions.len() * 5, "{points} points");
}

/// The share of pixel (x, y) inside `inside`, on a 256 x 256 grid.
fn coverage(inside: impl Fn(Vec2) -> bool, x: f32, y: f32) -> f64 {
    let n = 256;
    let hits = (0..n * n).filter(|i| inside(Vec2::new(x + ((i % n) as f32 + 0.5) / n as f32, y + ((i / n) as f32 + 0.5) / n as f32))).count();
    hits as f64 / (n * n) as f64
}

#[test]
fn whitted_stops_at_depth_zero_and_marks_no_split_in_a_flat_image() {
    for depth in [0, 2] {
        let (regions, film, samples, points) = run_whitted(8, 8, depth, |_| Vec3::splat(0.25));
        assert_eq!(regions.len(), 64);
        assert_eq!(points, 81);
        assert_eq!(samples.len(), 2 * 81);
        assert!(film.iter().all(|p| (p.mean[0] - 0.25).abs() < 1e-6 && p.sample_count == 8));
    }
    let (regions, ..) = run_whitted(8, 8, 0, |p| if p.x < 3.5 { Vec3::ONE } else { Vec3::ZERO });
    assert_eq!(regions.len(), 64, "depth 0 never splits");
}

/// Kajiya's rounds with every pixel integrating `f` over its own square (pixel-local
/// coordinates): independent replicates of one integral.
fn run_kajiya(pixels: u32, max_spp: u32, seed: u32, f: impl Fn(Vec2) -> f32) -> Vec<FilmPixel> {
    let settings = AdaptiveSettings { mode: AdaptiveMode::Kajiya, target_error: 1e-9, error_floor: 0.0, min_spp: 16, ..Default::default() };
    let sampler = SamplerData::new(SamplerKind::Independent, max_spp, seed).0;
    let mut kajiya = Kajiya::new(pixels, 1, settings, max_spp);
    loop {
        let samples = kajiya.next_samples(&sampler, seed);
        if samples.is_empty() {
            break;
        }
        let values: Vec<Vec3> = samples
            .iter()
            .map(|s| {
                let (lo, hi) = s.region();
                let u = Vec2::from(sample_2d(&sampler, SampleKey { pixel: s.pixel, index: s.index, seed }, DIM_PIXEL));
                Vec3::splat(f(lo + u * (hi - lo)))
            })
            .collect();
        kajiya.absorb(&values);
    }
    kajiya.film()
}

fn mean_and_variance(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (mean, values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0))
}

#[test]
fn kajiya_is_unbiased_on_an_edge_and_has_less_variance_than_uniform_sampling() {
    // f = 1 below the line y = 0.3 + 0.5 x, 0.2 above: the integral is 0.55 + 0.45 * 0.2. Every
    // pixel is a replicate; four seeds of 2048 pixels.
    let f = |p: Vec2| if p.y < 0.3 + 0.5 * p.x { 1.0 } else { 0.2 };
    let truth = 0.55 + 0.45 * 0.2;
    let (pixels, spp, seed) = (2048, 64, 5);
    let films: Vec<Vec<FilmPixel>> = (0..4).map(|k| run_kajiya(pixels, spp, seed + k, f)).collect();
    // The target is out of reach: the pixels take the cap (or, should their first samples all
    // fall on one side, stop with no variance), so uniform sampling (at the cap everywhere) has
    // at least as many samples.
    let taken = films.iter().flatten().map(|p| p.sample_count as f64).sum::<f64>() / (4 * pixels) as f64;
    eprintln!("{taken:.2} samples a pixel on average");
    assert!(films.iter().flatten().all(|p| p.sample_count <= spp) && taken > 0.9 * spp as f64);
    let estimates: Vec<f64> = films.iter().flatten().map(|p| p.mean[0] as f64).collect();
    let (mean, variance) = mean_and_variance(&estimates);
    let standard_error = (variance / estimates.len() as f64).sqrt();
    // The decisions never see the samples the estimate averages: no bias, within 4 standard
    // errors of these 8192 replicates (0.15% of the integral).
    eprintln!("kajiya: mean {mean:.5} (truth {truth}, bias {:.1} standard errors of {standard_error:.2e}), variance {variance:.3e}", (mean - truth) / standard_error);
    assert!((mean - truth).abs() < 4.0 * standard_error, "biased: {mean} against {truth} (standard error {standard_error:.2e})");
    let film = &films[0];
    let (_, variance) = mean_and_variance(&film.iter().map(|p| p.mean[0] as f64).collect::<Vec<_>>());
    // Uniform sampling of the same integral with as many samples: the variance ratio's log is
    // normal with standard deviation sqrt(4 / (n - 1)) under equal variances; Kajiya's must be
    // below by more than 4 of those.
    let sampler = SamplerData::new(SamplerKind::Independent, spp, seed).0;
    let uniform: Vec<f64> = (0..pixels)
        .map(|pixel| (0..spp).map(|i| f(Vec2::from(sample_2d(&sampler, SampleKey { pixel, index: i, seed: seed + 1 }, DIM_PIXEL))) as f64).sum::<f64>() / spp as f64)
        .collect();
    let (uniform_mean, uniform_variance) = mean_and_variance(&uniform);
    let ratio = variance / uniform_variance;
    eprintln!("uniform: mean {uniform_mean:.5}, variance {uniform_variance:.3e}; ratio {ratio:.3}");
    assert!(ratio.ln() < -4.0 * (4.0 / (pixels as f64 - 1.0)).sqrt(), "kajiya's variance {variance:.3e} is not below uniform's {uniform_variance:.3e}");
    // The film's variance of each pixel's mean is conservative: on average at least the spread
    // across pixels (the leaves' two-sample variances would be far below it).
    let estimated = film.iter().map(|p| p.m2[0] as f64 / (spp * (spp - 1)) as f64).sum::<f64>() / pixels as f64;
    eprintln!("estimated variance of a pixel's mean {estimated:.3e}");
    assert!(estimated >= variance, "estimated variance {estimated:.3e} below the spread {variance:.3e}");
}

#[test]
fn kajiya_stops_a_constant_pixel_at_its_first_samples() {
    let film = run_kajiya(16, 256, 3, |_| 0.5);
    assert!(film.iter().all(|p| p.sample_count == 16 && (p.mean[0] - 0.5).abs() < 1e-6));
}

#[test]
fn the_refining_modes_refuse_what_does_not_apply() {
    let base = RenderSettings { width: 16, height: 16, spp: 64, ..Default::default() };
    let with = |adaptive: AdaptiveSettings| RenderSettings { adaptive, ..base.clone() }.check().err().map(|e| e.to_string());
    let whitted = AdaptiveSettings { mode: AdaptiveMode::Whitted, ..Default::default() };
    let kajiya = AdaptiveSettings { mode: AdaptiveMode::Kajiya, ..Default::default() };
    assert!(with(AdaptiveSettings { split_depth: 9, ..whitted }).unwrap().contains("--split-depth"));
    assert!(with(AdaptiveSettings { unbiased: true, ..whitted }).unwrap().contains("--unbiased does not apply to the whitted mode"));
    assert_eq!(with(AdaptiveSettings { unbiased: true, ..kajiya }), None);
    assert_eq!(with(AdaptiveSettings { min_spp: 1, ..whitted }), None, "one path a corner is enough for whitted");
    assert!(with(AdaptiveSettings { min_spp: 1, ..kajiya }).is_some());
    // 16.8 M pixels of up to 4096 samples: 4.2 TiB of trees, refused before any is built.
    let huge = RenderSettings { width: 4096, height: 4096, spp: 4096, adaptive: kajiya, ..base.clone() }.check().unwrap_err().to_string();
    assert!(huge.contains("needs about 4") && huge.contains("for the kajiya mode's trees") && huge.contains("lower --spp"), "{huge}");
}

#[test]
fn whitted_misses_a_thin_bright_bar_that_the_stochastic_schemes_see() {
    let cpu = |data: &strata::device_data::scene_data::SceneData, settings: &RenderSettings| strata::render::render(data, settings, strata::render::Device::Cpu, None, |_| {}).unwrap().film;
    crate::common::refine::check_whitted_misses_a_thin_bar_the_stochastic_schemes_see(&cpu);
}

#[test]
fn kajiya_keeps_the_cornell_box_mean() {
    let cpu = |data: &strata::device_data::scene_data::SceneData, settings: &RenderSettings| strata::render::render(data, settings, strata::render::Device::Cpu, None, |_| {}).unwrap().film;
    crate::common::refine::check_kajiya_keeps_the_cornell_box_mean(&cpu);
}
