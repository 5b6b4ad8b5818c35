//! The film and its hard cases, accumulation (docs/hard-cases.md), on the CPU reference; the
//! gpu binary holds the GPU's film to the same.

use crate::common::*;
use glam::Vec3;
use strata::cpu::film::{SampleBatch, batch_add, film_merge, pixel_luminance_variance, pixel_variance};
use strata::cpu::wavefront::accumulate;
use strata::device_data::layouts::FilmPixel;
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, MAX_SAMPLES_PER_PASS, RenderSettings, render};

/// Merges `count` copies of `values` (cycled) into a pixel, in passes of the renderer's size.
fn accumulate_cycle(values: &[Vec3], count: u64) -> FilmPixel {
    let mut pixel = FilmPixel::default();
    let mut done = 0u64;
    while done < count {
        let n = (count - done).min(MAX_SAMPLES_PER_PASS as u64);
        let mut batch = SampleBatch::default();
        for i in 0..n {
            batch = batch_add(batch, values[((done + i) % values.len() as u64) as usize], (done + i) as u32);
        }
        pixel = film_merge(pixel, batch, 0);
        done += n;
    }
    pixel
}

#[test]
fn a_constant_keeps_its_value_over_a_hundred_million_samples() {
    // Not a binary fraction: a running sum in f32 would drift (Mitsuba 2 issue #82).
    let x = Vec3::new(0.3, 1e-3, 7.77);
    let pixel = accumulate_cycle(&[x], 100_000_000);
    assert_eq!(pixel.sample_count, 100_000_000);
    assert_eq!(Vec3::from(pixel.mean), x);
    assert_eq!(Vec3::from(pixel.m2), Vec3::ZERO, "a constant has no variance");
    assert_eq!(pixel.luminance_m2, 0.0, "nor has its luminance");
}

#[test]
fn the_variance_of_values_near_a_thousand_stays_positive_and_right() {
    // 1000 +- 0.01: the textbook one-pass formula (sum x^2 - (sum x)^2 / n) cancels to noise in
    // f32 (a variance of 1e-4 under squares of 1e6). Welford and Chan keep it to a fraction.
    let values = [Vec3::splat(1000.01), Vec3::splat(999.99)];
    let n = 1_000_000u64;
    let pixel = accumulate_cycle(&values, n);
    let exact = {
        let v: Vec<f64> = values.iter().map(|v| v.x as f64).collect();
        let mean = (v[0] + v[1]) / 2.0;
        ((v[0] - mean).powi(2) + (v[1] - mean).powi(2)) / 2.0 * n as f64 / (n - 1) as f64
    };
    let variance = pixel_variance(&pixel).x as f64;
    let (mut sum, mut sum2) = (0.0f32, 0.0f32);
    for i in 0..n as usize {
        sum += values[i % 2].x;
        sum2 += values[i % 2].x * values[i % 2].x;
    }
    let naive = (sum2 - sum * sum / n as f32) / (n - 1) as f32;
    eprintln!("variance of 1000 +- 0.01 over 10^6 samples: exact {exact:.6e}, film {variance:.6e}, naive one-pass f32 {naive:.3e}");
    assert!(variance > 0.0 && ((variance - exact) / exact).abs() < 0.01, "film variance {variance:e}, exact {exact:e}");
    let luminance = pixel_luminance_variance(&pixel) as f64;
    assert!(((luminance - exact) / exact).abs() < 0.01, "luminance variance {luminance:e}, exact {exact:e}");
    // Colours of different luminance: red and green alternating, Y = 0.2126 and 0.7152.
    let pixel = accumulate_cycle(&[Vec3::X, Vec3::Y], 1000);
    let exact = (0.7152f64 - 0.2126).powi(2) / 4.0 * 1000.0 / 999.0;
    let luminance = pixel_luminance_variance(&pixel) as f64;
    assert!(((luminance - exact) / exact).abs() < 1e-5, "luminance variance of red and green {luminance:e}, exact {exact:e}");
    // The samples of even index are the red ones: their half of the statistics holds red alone.
    assert_eq!((pixel.even_count, pixel.even_mean, pixel.even_luminance_m2), (500, [1.0, 0.0, 0.0], 0.0));
}

#[test]
fn nan_infinity_and_absurd_samples_are_dropped_and_counted() {
    let samples = [1.0, f32::NAN, 2.0, f32::INFINITY, 1e30, f32::NEG_INFINITY, 3.0, -f32::NAN, 4.6e18].map(Vec3::splat);
    let mut pixel = FilmPixel::default();
    accumulate(&mut pixel, 0, samples.into_iter());
    assert_eq!((pixel.sample_count, pixel.dropped), (4, 5), "{pixel:?}");
    assert!(Vec3::from(pixel.mean).is_finite() && Vec3::from(pixel.m2).is_finite());
    let expected = (1.0 + 2.0 + 3.0 + 4.6e18) / 4.0;
    assert!((pixel.mean[0] as f64 - expected).abs() < 1e-6 * expected, "{pixel:?}");
    // A channel that is fine does not save a sample whose other channel is not.
    let mut p = FilmPixel::default();
    accumulate(&mut p, 0, [Vec3::new(1.0, f32::NAN, 1.0), Vec3::ONE].into_iter());
    assert_eq!((p.sample_count, p.dropped), (1, 1));
}

#[test]
fn a_scene_where_every_path_has_one_value_renders_with_zero_variance() {
    let data = SceneData::new(&black_furnace(0.3), 16, 16);
    let out = render(&data, &RenderSettings { width: 16, height: 16, spp: 64, ..Default::default() }, Device::Cpu, None, |_| {}).unwrap();
    for p in &out.film {
        assert_eq!((p.mean, p.m2, p.sample_count), ([0.3; 3], [0.0; 3], 64), "{p:?}");
    }
}

#[test]
fn poisoned_samples_never_reach_the_image() {
    let data = SceneData::new(&poisoned_furnace(), 16, 16);
    let out = render(&data, &RenderSettings { width: 16, height: 16, spp: 16, max_depth: 4, ..Default::default() }, Device::Cpu, None, |_| {}).unwrap();
    assert!(out.dropped_samples > 0 && out.dropped_samples < 16 * 16 * 16 / 2, "some samples, not all, are poisoned: {}", out.dropped_samples);
    for p in &out.film {
        assert!(Vec3::from(p.mean).is_finite() && Vec3::from(p.m2).is_finite() && p.mean[0] < 1e3, "{p:?}");
        assert_eq!(p.sample_count + p.dropped, 16);
    }
}

#[test]
fn no_bsdf_sample_returns_more_energy_than_it_received() {
    // The Lambertian weight f cos / pdf is the albedo (1 here) for every sample, and its
    // hemispherical reflectance is at most 1 for every normal.
    use strata::cpu::bsdf::{lambert_f, sample_lambert};
    use strata::cpu::sampling::cosine_hemisphere_pdf;
    for n in [Vec3::Z, Vec3::NEG_Z, Vec3::new(0.3, -0.5, 0.8).normalize(), Vec3::new(1e-6, 0.0, -1.0).normalize()] {
        let mut reflectance = 0.0f64;
        let count = 256;
        for i in 0..count {
            for j in 0..count {
                let u = [(i as f32 + 0.5) / count as f32, (j as f32 + 0.5) / count as f32];
                let wi = sample_lambert(n, u);
                let pdf = cosine_hemisphere_pdf(n.dot(wi).max(0.0));
                if pdf == 0.0 {
                    continue;
                }
                let weight = lambert_f(Vec3::ONE).x * n.dot(wi).max(0.0) / pdf;
                assert!((0.0..=1.0 + 1e-5).contains(&weight), "normal {n}: weight {weight}");
                reflectance += weight as f64 / (count * count) as f64;
            }
        }
        assert!(reflectance <= 1.0 + 1e-5 && reflectance > 0.99, "normal {n}: reflectance {reflectance}");
    }
}

#[test]
fn the_odd_half_is_the_whole_less_the_even_half() {
    // Statistics of the samples of odd index, recovered from the whole and the even half,
    // equal those accumulated from the odd samples alone (to f32 rounding of the inputs).
    use strata::render::adaptive::half;
    let values: Vec<Vec3> = (0..301).map(|i| Vec3::new((i * 37 % 101) as f32 / 7.0, (i % 5) as f32, 100.0 + (i * 13 % 17) as f32)).collect();
    let mut whole = FilmPixel::default();
    accumulate(&mut whole, 0, values.iter().copied());
    let mut odd = FilmPixel::default();
    accumulate(&mut odd, 0, values.iter().copied().skip(1).step_by(2));
    let recovered = half(&whole, false);
    assert_eq!((recovered.sample_count, half(&whole, true).sample_count), (150, 151));
    for c in 0..3 {
        assert!((recovered.mean[c] - odd.mean[c]).abs() <= 1e-5 * odd.mean[c].abs(), "mean {c}: {recovered:?} against {odd:?}");
        assert!((recovered.m2[c] - odd.m2[c]).abs() <= 1e-3 * odd.m2[c].abs(), "m2 {c}: {recovered:?} against {odd:?}");
    }
    assert!((recovered.luminance_m2 - odd.luminance_m2).abs() <= 1e-3 * odd.luminance_m2, "{recovered:?} against {odd:?}");
}
