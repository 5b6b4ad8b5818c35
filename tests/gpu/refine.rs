//! Whitted's and Kajiya's refinement on the GPU: listed samples trace the CPU's paths, and the
//! host's decisions on both devices agree.

use crate::context;
use crate::equivalence::count_divergent;
use glam::Vec3;
use strata::device_data::layouts::{FilmPixel, LIST_SAMPLES, ListedSample, PassParams, REGION_UNITS};
use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings};
use strata::device_data::scene_data::SceneData;
use strata::render::wavefront::Wavefront;
use strata::render::region::Region;
use strata::render::{Device, RenderSettings, Renderer, render};

#[test]
fn listed_samples_trace_the_paths_the_cpu_traces() {
    // Regions of every shape, points among them, on every pixel, in two batches (the list
    // buffer grows past the pixel list's size).
    let Some(gpu) = context() else { return };
    let scene = crate::common::load_scene("scenes/cornell-box.gltf");
    let (width, height) = (16, 16);
    let data = SceneData::new(&scene, width, height);
    let mut state = 12345u32;
    let mut next = |n: u32| {
        state = state.wrapping_mul(747796405).wrapping_add(2891336453);
        (state >> 8) % n
    };
    let samples: Vec<ListedSample> = (0..4000)
        .map(|i| {
            let lo = [next(REGION_UNITS), next(REGION_UNITS)];
            let hi = if i % 5 == 0 { lo } else { [lo[0] + next(REGION_UNITS - lo[0] + 1), lo[1] + next(REGION_UNITS - lo[1] + 1)] };
            ListedSample::new(next(width * height), next(1000), lo, hi)
        })
        .collect();
    let capacity = 2500;
    let mut wavefront = Wavefront::new(&gpu, &data, &strata::gpu::shader::ShaderFiles::Embedded, width * height, capacity, strata::render::wavefront::Integrator::Wavefront).unwrap();
    let template = PassParams { width, height, max_depth: 6, seed: 4, samples_per_pixel: 1, listed_pixels: LIST_SAMPLES, ..Default::default() };
    let mut on_gpu = Vec::new();
    for chunk in samples.chunks(capacity as usize) {
        wavefront.set_sample_list(&gpu, chunk);
        let pass = PassParams { pixel_count: chunk.len() as u32, path_count: chunk.len() as u32, ..template };
        wavefront.submit_batch(&gpu, &pass).unwrap();
        on_gpu.extend(wavefront.read_paths(&gpu, chunk.len() as u32).unwrap().iter().map(|p| Vec3::from(p.radiance) * p.filter_weight));
    }
    let (on_cpu, _) = strata::cpu::trace_samples(&data, &template, &samples);
    let divergent = count_divergent(&on_gpu, &on_cpu);
    eprintln!("{divergent} of {} listed samples diverge", samples.len());
    assert!(divergent * 1000 < samples.len(), "{divergent} of {} listed samples diverge", samples.len());
    let lit = on_cpu.iter().filter(|c| c.max_element() > 0.0).count();
    assert!(lit > samples.len() / 2, "only {lit} lit samples");
}

#[test]
fn whitted_and_kajiya_give_each_pixel_the_samples_the_cpu_gives_it() {
    // The host decides on radiance that agrees to f32 rounding: every pixel takes as many samples
    // on both devices; nearly every pixel has the same squares or leaves, and the same image
    // where it does. (Kajiya's greedy choice between leaves of equal share, in dark pixels whose
    // samples are mostly 0, can fall either way on a difference of an ulp.)
    let Some(gpu) = context() else { return };
    let scene = crate::common::load_scene("scenes/cornell-box.gltf");
    let data = SceneData::new(&scene, 24, 24);
    for adaptive in [
        AdaptiveSettings { mode: AdaptiveMode::Whitted, min_spp: 4, split_depth: 2, ..Default::default() },
        AdaptiveSettings { mode: AdaptiveMode::Kajiya, target_error: 0.25, ..Default::default() },
    ] {
        let settings = RenderSettings { width: 24, height: 24, spp: 256, max_depth: 4, seed: 6, adaptive, ..Default::default() };
        let run = |device, context| {
            let mut renderer = Renderer::new(&data, &settings, device, context).unwrap();
            while renderer.pass().unwrap() {}
            let regions = renderer.regions().unwrap();
            (renderer.finish().unwrap().film, regions)
        };
        let ((on_gpu, gpu_regions), (on_cpu, cpu_regions)) = (run(Device::Gpu, Some(&gpu)), run(Device::Cpu, None));
        let same = on_gpu.iter().zip(&on_cpu).filter(|(g, c)| g.sample_count == c.sample_count).count();
        let counts = |film: &[FilmPixel]| film.iter().map(|p| p.sample_count as u64).sum::<u64>();
        eprintln!("{:?}: {same} of {} pixels took as many samples on both devices ({} and {} in all)", adaptive.mode, on_gpu.len(), counts(&on_gpu), counts(&on_cpu));
        assert!(same * 100 >= on_gpu.len() * 98, "{:?}: only {same} of {} pixels took the same samples", adaptive.mode, on_gpu.len());
        let min = on_cpu.iter().map(|p| p.sample_count).min().unwrap();
        let max = on_cpu.iter().map(|p| p.sample_count).max().unwrap();
        assert!(max > 2 * min, "{:?}: the refinement should differ between pixels ({min} to {max} samples)", adaptive.mode);
        let regions_of = |regions: &[Region], pixel: usize| regions.iter().filter(|r| r.pixel == pixel as u32).copied().collect::<Vec<_>>();
        let mut same_tree = 0;
        for (i, (g, c)) in on_gpu.iter().zip(&on_cpu).enumerate() {
            if regions_of(&gpu_regions, i) != regions_of(&cpu_regions, i) {
                continue;
            }
            same_tree += 1;
            for k in 0..3 {
                assert!((g.mean[k] - c.mean[k]).abs() <= 1e-3 * c.mean[k].abs().max(1e-2), "{:?}, pixel {i}: gpu {g:?} cpu {c:?}", adaptive.mode);
            }
        }
        eprintln!("{:?}: {same_tree} pixels refined alike", adaptive.mode);
        assert!(same_tree * 100 >= on_gpu.len() * 95, "{:?}: only {same_tree} of {} pixels refined alike", adaptive.mode, on_gpu.len());
    }
}

#[test]
fn whitted_misses_a_thin_bright_bar_that_the_stochastic_schemes_see() {
    let Some(gpu) = context() else { return };
    let on = |data: &SceneData, settings: &RenderSettings| render(data, settings, Device::Gpu, Some(&gpu), |_| {}).unwrap().film;
    crate::common::refine::check_whitted_misses_a_thin_bar_the_stochastic_schemes_see(&on);
}

#[test]
fn kajiya_keeps_the_cornell_box_mean() {
    let Some(gpu) = context() else { return };
    let on = |data: &SceneData, settings: &RenderSettings| render(data, settings, Device::Gpu, Some(&gpu), |_| {}).unwrap().film;
    crate::common::refine::check_kajiya_keeps_the_cornell_box_mean(&on);
}
