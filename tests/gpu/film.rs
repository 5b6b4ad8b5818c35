//! The film and its hard cases, accumulation (docs/hard-cases.md), on the GPU, held against the
//! CPU reference.

use crate::common::*;
use crate::context;
use glam::Vec3;
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, RenderSettings, render};

#[test]
fn a_constant_keeps_its_value_over_ten_million_samples() {
    // One pixel inside the black furnace emitting 0.3 (not a binary fraction): 10^7 samples
    // through the whole wavefront keep the mean exactly and the variance at zero.
    let Some(gpu) = context() else { return };
    let data = SceneData::new(&black_furnace(0.3), 1, 1);
    let settings = RenderSettings { width: 1, height: 1, spp: 10_000_000, paths_per_batch: 1 << 18, ..Default::default() };
    let out = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    assert_eq!(out.film[0].sample_count, 10_000_000);
    assert_eq!(out.film[0].mean, [0.3f32; 3]);
    assert_eq!(out.film[0].m2, [0.0f32; 3]);
}

#[test]
fn a_scene_where_every_path_has_one_value_renders_with_zero_variance() {
    let Some(gpu) = context() else { return };
    let data = SceneData::new(&black_furnace(0.3), 16, 16);
    let out = render(&data, &RenderSettings { width: 16, height: 16, spp: 64, ..Default::default() }, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    for p in &out.film {
        assert_eq!((p.mean, p.m2, p.sample_count), ([0.3; 3], [0.0; 3], 64), "{p:?}");
    }
}

#[test]
fn nan_infinity_and_absurd_samples_are_handled_as_on_the_cpu() {
    // Samples as the film receives them from memory, NaN and infinity bit patterns included (how
    // NaN arises in arithmetic is the platform's business: lavapipe's fast math even turns 1/0
    // into NaN, see the platform probes): dropped and counted exactly as on the CPU, and the
    // statistics of the rest equal to rounding.
    use strata::cpu::film::film_merge;
    use strata::gpu::harness::{KernelData, run_test_kernel};
    use strata::device_data::layouts::FilmPixel;
    let Some(gpu) = context() else { return };
    let special = [f32::NAN, -f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30, -1e30, 4.6e18, 5e18, f32::from_bits(0x7fc0_1234)];
    let mut samples = Vec::new();
    for pixel in 0..64usize {
        for s in 0..8usize {
            let v = if (pixel + 3 * s) % 5 == 0 { special[(pixel + s) % special.len()] } else { (pixel * 8 + s) as f32 * 0.37 };
            let channel = (pixel + s) % 3;
            let mut x = [1.0f32; 4];
            x[channel] = v;
            samples.push(x);
        }
    }
    let gpu_pixels: Vec<FilmPixel> = run_test_kernel(&gpu, "test/film_test.wgsl", "film_test", &samples, 64, FilmPixel::default(), &KernelData::default()).unwrap();
    let prior = FilmPixel { mean: [0.5; 3], sample_count: 3, m2: [0.25; 3], dropped: 1, even_mean: [0.4; 3], even_count: 2, even_m2: [0.1; 3], luminance_m2: 0.2, even_luminance_m2: 0.1, ..Default::default() };
    for (pixel, g) in gpu_pixels.iter().enumerate() {
        let mut batch = strata::cpu::film::SampleBatch::default();
        let mut dropped = 0;
        for (s, x) in samples[8 * pixel..8 * pixel + 8].iter().enumerate() {
            let x = Vec3::new(x[0], x[1], x[2]);
            if strata::cpu::film::is_accumulable(x) {
                batch = strata::cpu::film::batch_add(batch, x, s as u32);
            } else {
                dropped += 1;
            }
        }
        let c = film_merge(prior, batch, dropped);
        assert_eq!((g.sample_count, g.dropped), (c.sample_count, c.dropped), "pixel {pixel}: gpu {g:?} cpu {c:?}");
        for k in 0..3 {
            assert!(g.mean[k].is_finite() && g.m2[k].is_finite(), "pixel {pixel}: {g:?}");
            assert!((g.mean[k] - c.mean[k]).abs() <= 1e-5 * c.mean[k].abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
            assert!((g.m2[k] - c.m2[k]).abs() <= 1e-4 * c.m2[k].abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
        }
        assert!((g.luminance_m2 - c.luminance_m2).abs() <= 1e-4 * c.luminance_m2.abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
        assert_eq!(g.even_count, c.even_count, "pixel {pixel}: gpu {g:?} cpu {c:?}");
        assert!((g.even_luminance_m2 - c.even_luminance_m2).abs() <= 1e-4 * c.even_luminance_m2.abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
        for k in 0..3 {
            assert!((g.even_mean[k] - c.even_mean[k]).abs() <= 1e-5 * c.even_mean[k].abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
            assert!((g.even_m2[k] - c.even_m2[k]).abs() <= 1e-4 * c.even_m2[k].abs().max(1.0), "pixel {pixel}: gpu {g:?} cpu {c:?}");
        }
    }
}

#[test]
fn poisoned_paths_are_dropped_as_on_the_cpu() {
    // Whole paths through the wavefront: samples around 1e30 from the poisoned furnace are left
    // out and counted, pixel by pixel, as the CPU reference does it, and never reach the image.
    let Some(gpu) = context() else { return };
    let data = SceneData::new(&poisoned_furnace(), 16, 16);
    let settings = RenderSettings { width: 16, height: 16, spp: 16, max_depth: 4, ..Default::default() };
    let on_gpu = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    let on_cpu = render(&data, &settings, Device::Cpu, None, |_| {}).unwrap();
    eprintln!("dropped samples: {} on the GPU, {} on the CPU, of {}", on_gpu.dropped_samples, on_cpu.dropped_samples, 16 * 16 * 16);
    let total = 16 * 16 * 16;
    assert!(on_gpu.dropped_samples > 0 && on_gpu.dropped_samples < total / 2, "some samples, not all, are poisoned");
    assert_eq!(on_gpu.dropped_samples, on_cpu.dropped_samples);
    for (g, c) in on_gpu.film.iter().zip(&on_cpu.film) {
        assert_eq!(g.dropped, c.dropped, "gpu {g:?} cpu {c:?}");
        assert!(Vec3::from(g.mean).is_finite() && Vec3::from(g.m2).is_finite() && g.mean[0] < 1e3, "{g:?}");
    }
}
