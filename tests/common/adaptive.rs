//! Adaptive sampling and per-pixel confidence, for any device: the error estimate means what it
//! says, the stopping rule's bias is measured, and a pixel's extra samples continue its own
//! sample stream.

use super::effects::{Renderer, floor_under, quad, rectangle_irradiance};
use glam::Vec3;
use strata::device_data::layouts::FilmPixel;
use strata::render::RenderSettings;
use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings, pixel_estimate};
use strata::render::confidence::IntervalTable;
use strata::device_data::scene_data::SceneData;
use strata::scene::Material;

/// The floor under a rectangle light (direct light only, light sampling and BSDF sampling under
/// MIS: every sample differs), seen through so narrow a view that every pixel estimates the
/// closed form below the light's centre: 1024 independent estimates of one known value.
fn known_pixels() -> (SceneData, f64) {
    let (a, b, h) = (0.5f32, 1.2f32, 0.8f32);
    let light = quad(Vec3::new(0.0, 0.0, h), Vec3::Y * b, Vec3::X * a, 1);
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, ..Default::default() };
    let scene = floor_under("calibration", light, emitter);
    let truth = rectangle_irradiance(-a as f64, a as f64, -b as f64, b as f64, h as f64) * 0.5 / std::f64::consts::PI;
    (SceneData::new(&scene, 32, 32), truth)
}

/// The calibration scene's light, emitting from both faces, and its floor, seen through `camera`.
fn light_in_view(camera: strata::scene::Camera, width: u32, height: u32) -> SceneData {
    let light = quad(Vec3::new(0.0, 0.0, 0.8), Vec3::Y * 1.2, Vec3::X * 0.5, 1);
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() };
    SceneData::new(&strata::scene::Scene { camera, ..floor_under("light in view", light, emitter) }, width, height)
}

/// The share of pixels whose interval holds the truth, and the mean error over the pixels with
/// its standard error.
fn coverage(film: &[FilmPixel], truth: f64, confidence: f64) -> (f64, f64, f64) {
    let mut table = IntervalTable::new(confidence);
    let estimates: Vec<_> = film.iter().map(|p| pixel_estimate(p, &mut table).unwrap()).collect();
    let covered = estimates.iter().filter(|e| (e.mean - truth).abs() <= e.half_width).count();
    let n = film.len() as f64;
    let bias = estimates.iter().map(|e| e.mean - truth).sum::<f64>() / n;
    let spread = (estimates.iter().map(|e| (e.mean - truth - bias).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    (covered as f64 / n, bias, spread)
}

/// Calibration and bias, on the analytic scene where every pixel's value is known: K = 6 seeds
/// of each mode. At 95% confidence the true value lies within a pixel's estimated interval for
/// 90% to 99% of the pixels, with a fixed sample count and wherever a mode stopped each pixel.
/// Each mode's bias is the mean error over all pixels of all seeds, with the standard error
/// of the K per-seed means (which carries the correlation of an image-wide decision, as the rmse
/// mode's): the modes that stop on the samples they average (Kirk and Arvo 1991) are measured and
/// must stay below a fifth of the target error; deciding on the even samples and showing the odd
/// ones (`unbiased`), the bias is zero within t(5, 0.999) = 5.9 standard errors.
pub fn check_error_is_calibrated(render: Renderer) {
    let (data, truth) = known_pixels();
    let base = RenderSettings { width: 32, height: 32, max_depth: 1, ..Default::default() };
    let mode = |mode: AdaptiveMode, unbiased: bool| AdaptiveSettings { mode, target_error: 0.05, unbiased, ..Default::default() };
    let adaptive = mode(AdaptiveMode::Confidence, false);
    let seeds = 6;
    for (name, settings) in [
        ("64 spp", RenderSettings { spp: 64, ..base.clone() }),
        ("confidence", RenderSettings { spp: 4096, adaptive, ..base.clone() }),
        ("confidence, unbiased", RenderSettings { spp: 4096, adaptive: mode(AdaptiveMode::Confidence, true), ..base.clone() }),
        ("contrast", RenderSettings { spp: 256, adaptive: mode(AdaptiveMode::Contrast, false), ..base.clone() }),
        ("contrast, unbiased", RenderSettings { spp: 256, adaptive: mode(AdaptiveMode::Contrast, true), ..base.clone() }),
        ("halves", RenderSettings { spp: 4096, adaptive: mode(AdaptiveMode::Halves, false), ..base.clone() }),
        ("rmse", RenderSettings { spp: 4096, adaptive: mode(AdaptiveMode::Rmse, false), ..base.clone() }),
        ("rmse, unbiased", RenderSettings { spp: 4096, adaptive: mode(AdaptiveMode::Rmse, true), ..base.clone() }),
    ] {
        let (mut covered, mut biases, mut spp) = (0.0, Vec::new(), 0.0);
        for seed in 0..seeds {
            let film = render(&data, &RenderSettings { seed: 21 + seed, ..settings.clone() });
            let (share, bias, _) = coverage(&film, truth, 0.95);
            covered += share / seeds as f64;
            biases.push(bias);
            spp += film.iter().map(|p| p.sample_count as f64).sum::<f64>() / film.len() as f64 / seeds as f64;
            if settings.adaptive.mode == AdaptiveMode::Confidence && !settings.adaptive.unbiased {
                let mut table = IntervalTable::new(0.95);
                for (i, p) in film.iter().enumerate() {
                    let e = pixel_estimate(p, &mut table).unwrap();
                    let allowed = (adaptive.target_error * e.mean).max(adaptive.error_floor);
                    assert!(e.guarded_half_width <= allowed || p.sample_count >= 4096, "pixel {i} stopped at {} samples with {e:?}", p.sample_count);
                }
            }
        }
        let k = seeds as f64;
        let bias = biases.iter().sum::<f64>() / k;
        let error = (biases.iter().map(|b| (b - bias).powi(2)).sum::<f64>() / (k - 1.0) / k).sqrt();
        eprintln!("{name}: {:.1}% of the intervals hold the truth {truth:.5}; bias {bias:+.2e} +- {error:.1e} ({:+.3}% of the truth); {spp:.1} spp on average", 100.0 * covered, 100.0 * bias / truth);
        assert!((0.90..=0.99).contains(&covered), "{name}: {:.1}% of the 95% intervals hold the truth", 100.0 * covered);
        assert!(bias.abs() < 0.2 * adaptive.target_error * truth, "{name}: bias {bias:e} against the truth {truth}");
        if settings.adaptive.unbiased || settings.adaptive.mode == AdaptiveMode::Off {
            assert!(bias.abs() < 5.9 * error, "{name}: bias {bias:e} +- {error:e}");
        }
    }
}

/// Samples past the first ones continue each pixel's own stream: a pixel that adaptive sampling
/// gave n samples holds what a uniform render of n samples gives it (the same samples, merged
/// in other batches: equal to f32 rounding). Easy pixels stop early: those that see nothing
/// take the minimum, the floor more.
pub fn check_adaptive_pixels_continue_their_streams(render: Renderer) {
    // The light (constant: converged at once) and the floor (noisy) side by side.
    let (width, height) = (8, 8);
    let scene = light_in_view(strata::scene::Camera::look_at("oblique", Vec3::new(2.0, 0.0, 0.3), Vec3::new(0.0, 0.0, 0.6), Vec3::Z, 0.9), width, height);
    let adaptive = AdaptiveSettings { mode: AdaptiveMode::Confidence, target_error: 0.05, ..Default::default() };
    let settings = RenderSettings { width, height, spp: 1024, max_depth: 2, seed: 8, adaptive, ..Default::default() };
    let film = render(&scene, &settings);
    let counts: Vec<u32> = film.iter().map(|p| p.sample_count).collect();
    let (lo, hi) = (*counts.iter().min().unwrap(), *counts.iter().max().unwrap());
    eprintln!("samples per pixel: {counts:?}");
    assert!(lo == adaptive.min_spp && hi > 4 * lo, "sample counts from {lo} to {hi}: black pixels should stop at the minimum, the floor go on");
    let mut distinct: Vec<u32> = counts.clone();
    distinct.sort();
    distinct.dedup();
    for &n in distinct.iter().take(4) {
        let uniform = render(&scene, &RenderSettings { spp: n, adaptive: AdaptiveSettings::default(), ..settings.clone() });
        for (i, (a, u)) in film.iter().zip(&uniform).enumerate().filter(|(i, _)| counts[*i] == n) {
            assert_eq!(u.sample_count, n);
            for c in 0..3 {
                assert!((a.mean[c] - u.mean[c]).abs() <= 1e-5 * u.mean[c].abs().max(1e-3), "pixel {i} ({n} samples): adaptive {a:?}, uniform {u:?}");
            }
        }
    }
}

/// Mitchell's two levels: on the light's edge against the black beyond it, the pixels whose
/// neighbourhood's contrast exceeds the thresholds (and their neighbours) are sampled to the
/// maximum and every other pixel stops at the first level: two sample counts, no others, and
/// the maximum where the light's edge is. The halves mode stops every pixel below the maximum
/// only once Cycles' error is below the target.
pub fn check_contrast_and_halves_modes(render: Renderer) {
    use strata::render::adaptive::halves_error;
    let (width, height) = (16, 16);
    let data = light_in_view(strata::scene::Camera::look_at("up", Vec3::new(0.0, 0.0, 0.1), Vec3::new(0.0, 0.0, 0.8), Vec3::X, 1.6), width, height);
    let contrast = AdaptiveSettings { mode: AdaptiveMode::Contrast, ..Default::default() };
    let settings = RenderSettings { width, height, spp: 256, max_depth: 1, seed: 4, adaptive: contrast, ..Default::default() };
    let film = render(&data, &settings);
    let mut levels: Vec<u32> = film.iter().map(|p| p.sample_count).collect();
    let at_max = levels.iter().filter(|&&n| n == 256).count();
    levels.sort();
    levels.dedup();
    eprintln!("contrast: {at_max} of {} pixels at the second level; sample counts {levels:?}", film.len());
    assert_eq!(levels, [16, 256], "two levels");
    // The light fills the middle of the view: its edge pixels are bright beside dark ones.
    let edge = |i: usize| {
        let (x, y) = (i % width as usize, i / width as usize);
        let lit = |x: usize, y: usize| film[y * width as usize + x].mean[0] > 0.5;
        (x.saturating_sub(1)..(x + 2).min(16)).any(|nx| (y.saturating_sub(1)..(y + 2).min(16)).any(|ny| lit(nx, ny) != lit(x, y)))
    };
    for (i, p) in film.iter().enumerate().filter(|&(i, _)| edge(i)) {
        assert_eq!(p.sample_count, 256, "pixel {i} on the light's edge: {p:?}");
    }
    // Pixels two or more away from any change (their 5 x 5 neighbourhood uniform) stop at once.
    let uniform = |i: usize| {
        let (x, y, w) = (i % width as usize, i / width as usize, width as usize);
        (y.saturating_sub(2)..(y + 3).min(16)).all(|ny| (x.saturating_sub(2)..(x + 3).min(16)).all(|nx| film[ny * w + nx].mean == film[i].mean))
    };
    let interior: Vec<usize> = (0..film.len()).filter(|&i| uniform(i)).collect();
    assert!(interior.len() >= 32, "the scene should have uniform regions: {}", interior.len());
    for i in interior {
        assert_eq!(film[i].sample_count, 16, "pixel {i}, far from any edge: {:?}", film[i]);
    }
    let halves = AdaptiveSettings { mode: AdaptiveMode::Halves, target_error: 0.05, ..Default::default() };
    let film = render(&data, &RenderSettings { adaptive: halves, spp: 1024, ..settings });
    for (i, p) in film.iter().enumerate() {
        assert!(p.sample_count == 1024 || halves_error(p) <= 0.05, "pixel {i} stopped at {} samples with Cycles' error {}", p.sample_count, halves_error(p));
    }
    let stopped = film.iter().filter(|p| p.sample_count < 1024).count();
    eprintln!("halves: {stopped} of {} pixels stopped early", film.len());
    assert!(stopped > 0);
}

/// The rmse mode (Neyman allocation) reaches the image RMSE it is asked for: on the calibration
/// scene, where every pixel estimates one known value, the RMSE of the pixels against it is at
/// most the target times the mean, and not far below (the chi-squared guard errs on the safe
/// side: within 60% to 110% of it).
pub fn check_rmse_mode_reaches_its_target(render: Renderer) {
    let (data, truth) = known_pixels();
    let target = 0.05;
    let adaptive = AdaptiveSettings { mode: AdaptiveMode::Rmse, target_error: target, ..Default::default() };
    let film = render(&data, &RenderSettings { width: 32, height: 32, spp: 4096, max_depth: 1, seed: 2, adaptive, ..Default::default() });
    let rmse = (film.iter().map(|p| (p.mean[0] as f64 - truth).powi(2)).sum::<f64>() / film.len() as f64).sqrt();
    let spp = film.iter().map(|p| p.sample_count as f64).sum::<f64>() / film.len() as f64;
    eprintln!("rmse mode: RMSE {rmse:.5} against the target {:.5}, {spp:.1} spp on average", target * truth);
    assert!(rmse <= 1.1 * target * truth && rmse >= 0.6 * target * truth && spp < 4096.0, "RMSE {rmse} for a target of {}", target * truth);
}
