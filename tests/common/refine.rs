//! Whitted's recursion and Kajiya's split nodes through the renderer, for any device.

use super::effects::Renderer;
use strata::device_data::layouts::FilmPixel;
use strata::render::RenderSettings;
use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings};
use strata::device_data::sampler_data::{SamplerData, SamplerKind};
use strata::device_data::scene_data::SceneData;

fn total(film: &[FilmPixel]) -> f64 {
    film.iter().map(|p| p.mean[0] as f64).sum()
}

/// scenes/thin-light.gltf: a bar a tenth of a pixel wide. Whitted's image is the same for every
/// seed and holds a small share of the bar's light: it sees the bar only where a corner of its
/// squares falls on it. Uniform sampling and Kajiya with `unbiased` hold all of it on average (8
/// seeds against a 1024-sample render, within 4 standard errors): Kajiya then stops a pixel whose
/// deciding samples all missed the bar, but its estimating samples, which that decision never
/// saw, may not have. Judged on all its samples, as the confidence mode judges, Kajiya stops the
/// pixels whose first samples all missed: that bias is measured, and must be below 4 standard
/// errors' worth of light more than the unbiased one's (it sees no more than uniform sampling).
pub fn check_whitted_misses_a_thin_bar_the_stochastic_schemes_see(render: Renderer) {
    let scene = super::load_scene("scenes/thin-light.gltf");
    let mut data = SceneData::new(&scene, 48, 48);
    data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, 1024, 1).0);
    let base = RenderSettings { width: 48, height: 48, max_depth: 0, ..Default::default() };
    let reference = total(&render(&data, &RenderSettings { spp: 1024, seed: 100, ..base.clone() }));
    let lit = |film: &[FilmPixel]| film.iter().filter(|p| p.mean[0] > 0.0).count();
    let whitted = AdaptiveSettings { mode: AdaptiveMode::Whitted, min_spp: 1, split_depth: 3, ..Default::default() };
    let w1 = render(&data, &RenderSettings { spp: 64, seed: 1, adaptive: whitted, ..base.clone() });
    let w2 = render(&data, &RenderSettings { spp: 64, seed: 2, adaptive: whitted, ..base.clone() });
    assert!(w1.iter().zip(&w2).all(|(a, b)| a.mean == b.mean), "whitted is deterministic here (points, emission only)");
    eprintln!("whitted: {:.1} of the bar's {reference:.1}, in {} pixels", total(&w1), lit(&w1));
    assert!(total(&w1) < 0.5 * reference, "whitted holds {} of {reference}", total(&w1));
    let mean_over_seeds = |settings: RenderSettings| {
        let films: Vec<Vec<FilmPixel>> = (0..8).map(|seed| render(&data, &RenderSettings { seed: 10 + seed, ..settings.clone() })).collect();
        let totals: Vec<f64> = films.iter().map(|f| total(f)).collect();
        let mean = totals.iter().sum::<f64>() / 8.0;
        let standard_error = (totals.iter().map(|t| (t - mean).powi(2)).sum::<f64>() / 7.0 / 8.0).sqrt();
        (mean, standard_error, films.iter().map(|f| lit(f)).sum::<usize>() / 8)
    };
    let (uniform, standard_error, _) = mean_over_seeds(RenderSettings { spp: 16, ..base.clone() });
    eprintln!("uniform, 16 spp: {uniform:.2} +- {standard_error:.2} of {reference:.2}");
    assert!((uniform - reference).abs() < 4.0 * standard_error, "uniform: {uniform} +- {standard_error} against {reference}");
    let kajiya = AdaptiveSettings { mode: AdaptiveMode::Kajiya, target_error: 0.05, ..Default::default() };
    let (unbiased, standard_error, pixels) = mean_over_seeds(RenderSettings { spp: 256, adaptive: AdaptiveSettings { unbiased: true, ..kajiya }, ..base.clone() });
    eprintln!("kajiya, unbiased: {unbiased:.2} +- {standard_error:.2} of {reference:.2}, in {pixels} pixels");
    assert!((unbiased - reference).abs() < 4.0 * standard_error, "kajiya: {unbiased} +- {standard_error} against {reference}");
    assert!(pixels > 2 * lit(&w1), "kajiya sees the bar in {pixels} pixels, whitted in {}", lit(&w1));
    let (judged_on_all, judged_error, _) = mean_over_seeds(RenderSettings { spp: 256, adaptive: kajiya, ..base.clone() });
    eprintln!("kajiya: {judged_on_all:.2} +- {judged_error:.2} of {reference:.2}");
    assert!(judged_on_all < reference + 4.0 * judged_error && judged_on_all > 2.0 * total(&w1));
}

/// A path tracer's heavy tails: a bright sample that got its own leaf split would lose half its
/// weight (the Cornell box came out 8% dark before Kajiya's decisions and estimate used separate
/// samples). The image's mean over 6 seeds agrees with uniform sampling's within 4 standard
/// errors.
pub fn check_kajiya_keeps_the_cornell_box_mean(render: Renderer) {
    let scene = super::load_scene("scenes/cornell-box.gltf");
    let (width, height) = (24, 24);
    let mut data = SceneData::new(&scene, width, height);
    data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, 512, 1).0);
    let base = RenderSettings { width, height, max_depth: 4, ..Default::default() };
    let uniform = render(&data, &RenderSettings { spp: 512, seed: 40, ..base.clone() });
    let pixels = (width * height) as f64;
    let reference = total(&uniform) / pixels;
    let reference_error = uniform.iter().map(|p| p.m2[0] as f64 / (p.sample_count as f64 - 1.0) / p.sample_count as f64).sum::<f64>().sqrt() / pixels;
    let kajiya = AdaptiveSettings { mode: AdaptiveMode::Kajiya, target_error: 0.1, ..Default::default() };
    let means: Vec<f64> = (0..6).map(|seed| total(&render(&data, &RenderSettings { spp: 128, seed: 50 + seed, adaptive: kajiya, ..base.clone() })) / pixels).collect();
    let mean = means.iter().sum::<f64>() / 6.0;
    let standard_error = (means.iter().map(|m| (m - mean).powi(2)).sum::<f64>() / 5.0 / 6.0).sqrt();
    let z = (mean - reference) / standard_error.hypot(reference_error);
    eprintln!("kajiya: mean red {mean:.5} +- {standard_error:.5}, uniform {reference:.5} +- {reference_error:.5} (z = {z:.2})");
    assert!(z.abs() < 4.0, "kajiya's Cornell box: {mean} +- {standard_error} against {reference} +- {reference_error}");
}
