//! The CPU reference renderer against analytic answers.

use crate::common::*;
use glam::Vec3;
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, RenderSettings, render};

#[test]
fn furnace_converges_to_one_on_the_cpu() {
    // Albedo 0.5 and emission 0.5 everywhere: L = 0.5 + 0.5 L, so L = 1. With max depth 64 the
    // truncated series misses 0.5^65, far below the statistical bound.
    let data = SceneData::new(&furnace(), 16, 16);
    let pass = whole_image_pass(16, 16, 256, 0, 64, 1);
    let samples = cpu_path_radiance(&data, &pass);
    let e = estimate(&samples);
    for c in 0..3 {
        let z = (e.mean[c] - 1.0) / e.standard_error[c];
        assert!(z.abs() < 5.0, "channel {c}: mean {} +- {} (z = {z:.2})", e.mean[c], e.standard_error[c]);
        assert!(e.standard_error[c] < 0.01, "the test must be able to fail: standard error {}", e.standard_error[c]);
    }
}

#[test]
fn furnace_without_emission_seen_directly_is_one_half_per_bounce() {
    // max_depth 0: only the emission the camera ray sees, exactly 0.5 for every path.
    let data = SceneData::new(&furnace(), 8, 8);
    let pass = whole_image_pass(8, 8, 4, 0, 0, 0);
    for radiance in cpu_path_radiance(&data, &pass) {
        assert_eq!(radiance, Vec3::splat(0.5));
    }
}

#[test]
fn cornell_box_on_the_cpu_is_finite_and_every_pixel_written() {
    let scene = strata::scene::load_default(None).unwrap().scene;
    let settings = RenderSettings { width: 32, height: 32, spp: 8, ..Default::default() };
    let data = SceneData::new(&scene, 32, 32);
    let out = render(&data, &settings, Device::Cpu, None, |_| {}).unwrap();
    assert_eq!(out.spp, 8);
    assert_eq!(out.dropped_samples, 0);
    for p in &out.film {
        assert_eq!(p.sample_count, 8);
        assert!(p.mean.iter().all(|c| c.is_finite() && *c >= 0.0), "{p:?}");
    }
    let mean = film_mean(&out.film);
    assert!(mean.iter().all(|&m| m > 0.01), "the box is lit: mean {mean:?}");
}

#[test]
fn progressive_passes_equal_one_big_pass() {
    // The sample stream depends on the sample index only, so 8 spp in passes of 2 and 8 spp in one
    // pass sum the same samples (in a different merge order: equal within rounding).
    let scene = strata::scene::load_default(None).unwrap().scene;
    let data = SceneData::new(&scene, 16, 16);
    let base = RenderSettings { width: 16, height: 16, spp: 8, ..Default::default() };
    let small = render(&data, &RenderSettings { paths_per_batch: 2 * 256, ..base.clone() }, Device::Cpu, None, |_| {}).unwrap();
    let large = render(&data, &base, Device::Cpu, None, |_| {}).unwrap();
    assert!(small.passes > large.passes, "{} vs {} passes", small.passes, large.passes);
    for (a, b) in small.film.iter().zip(&large.film) {
        for c in 0..3 {
            assert!((a.mean[c] - b.mean[c]).abs() <= 1e-5 * b.mean[c].abs().max(1.0), "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn punctual_lights_give_the_analytic_radiance() {
    // Direct lighting only (max depth 1) of a Lambertian plane seen along its normal, at the point
    // under the light: L = albedo / pi * E with E = I / h^2 (point, and spot inside its inner cone)
    // or E = irradiance (directional). The camera's field of view is tiny, so every sample sees the
    // same point to within 4e-4 of a unit (a relative change of 1e-7 in the answer).
    use strata::scene::PunctualLightKind::*;
    let cases = [
        (Point, 2.0f32, 8.0f32, 0.5 / std::f32::consts::PI * 8.0 / 4.0),
        (Spot { inner_cone_angle: 0.3, outer_cone_angle: 0.5 }, 3.0, 9.0, 0.5 / std::f32::consts::PI * 9.0 / 9.0),
        (Directional, 1.0, 2.0, 0.5 / std::f32::consts::PI * 2.0),
    ];
    for (kind, h, intensity, expected) in cases {
        let data = SceneData::new(&crate::common::lit_plane(kind, h, intensity), 4, 4);
        let pass = whole_image_pass(4, 4, 8, 0, 1, 0);
        for radiance in cpu_path_radiance(&data, &pass) {
            for c in 0..3 {
                assert!((radiance[c] - expected).abs() < 1e-5 * expected, "{kind:?}: {radiance} vs {expected}");
            }
        }
    }
}

#[test]
fn mip_levels_halve_the_size_and_keep_every_block_and_the_mean() {
    use strata::device_data::scene_data::mip_chain;
    let value = |i: usize| [(i * 37 % 11) as f32 / 10.0, (i % 3) as f32, 1.0, 0.5];
    // Even sizes: each texel is its 2 x 2 block's mean.
    let even: Vec<[f32; 4]> = (0..16).map(value).collect();
    let chain = mip_chain(4, 4, &even);
    assert_eq!(chain.iter().map(Vec::len).collect::<Vec<_>>(), [16, 4, 1]);
    for (i, t) in chain[1].iter().enumerate() {
        let (x, y) = (2 * (i % 2), 2 * (i / 2));
        let block = [even[y * 4 + x], even[y * 4 + x + 1], even[y * 4 + 4 + x], even[y * 4 + 5 + x]];
        for c in 0..4 {
            let mean = block.iter().map(|b| b[c]).sum::<f32>() / 4.0;
            assert!((t[c] - mean).abs() < 1e-6, "texel {i} channel {c}: {} against {mean}", t[c]);
        }
    }
    // Odd sizes, 5 x 3 -> 2 x 1 -> 1 x 1: every level keeps the mean.
    let odd: Vec<[f32; 4]> = (0..15).map(value).collect();
    let chain = mip_chain(5, 3, &odd);
    assert_eq!(chain.iter().map(Vec::len).collect::<Vec<_>>(), [15, 2, 1]);
    for c in 0..4 {
        let mean = |level: &Vec<[f32; 4]>| level.iter().map(|t| t[c] as f64).sum::<f64>() / level.len() as f64;
        for (l, level) in chain.iter().enumerate() {
            assert!((mean(level) - mean(&chain[0])).abs() < 1e-6, "level {l} channel {c}: mean {} against {}", mean(level), mean(&chain[0]));
        }
    }
}
