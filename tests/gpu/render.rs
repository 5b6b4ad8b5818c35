//! Whole renders on the GPU: analytic answers, a film that does not drift, determinism, and the
//! command line end to end.

use strata::render::settings::{FilmSettings, Settings};
use crate::common::*;
use crate::context;
use std::process::Command;
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, RenderSettings, render};

#[test]
fn furnace_converges_to_one_on_the_gpu() {
    let Some(gpu) = context() else { return };
    let (width, height, spp) = (16, 16, 256);
    let data = SceneData::new(&furnace(), width, height);
    let settings = RenderSettings { width, height, spp, max_depth: 64, seed: 5, ..Default::default() };
    let out = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    // Spread of single samples, from the CPU reference on another seed.
    let spread = estimate(&cpu_path_radiance(&data, &whole_image_pass(width, height, spp, 0, 64, 6)));
    let mean = film_mean(&out.film);
    for c in 0..3 {
        let z = (mean[c] - 1.0) / spread.standard_error[c];
        assert!(z.abs() < 5.0, "channel {c}: image mean {} (z = {z:.2})", mean[c]);
    }
    // Each pixel alone, at 6 standard errors of a 256-sample mean.
    let pixel_error = spread.standard_error.map(|e| e * ((width * height) as f64).sqrt());
    for p in &out.film {
        for c in 0..3 {
            assert!(((p.mean[c] as f64) - 1.0).abs() < 6.0 * pixel_error[c], "pixel {p:?}");
        }
    }
}

#[test]
fn cornell_box_is_finite_with_every_pixel_written_and_deterministic() {
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let data = SceneData::new(&scene, 40, 30);
    let settings = RenderSettings { width: 40, height: 30, spp: 12, ..Default::default() };
    let first = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    assert_eq!(first.dropped_samples, 0);
    for p in &first.film {
        assert_eq!(p.sample_count, 12, "every pixel receives every sample");
        assert!(p.mean.iter().all(|c| c.is_finite() && *c >= 0.0), "{p:?}");
    }
    // Atomic queue order differs from run to run; the image must not.
    let second = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    assert!(first.film == second.film, "two renders with the same seed differ");
    // Rays are counted: one camera ray per sample, and extension and shadow rays besides.
    assert_eq!(first.rays.camera, 40 * 30 * 12);
    assert!(first.rays.extension > first.rays.camera / 2 && first.rays.shadow > first.rays.camera / 2, "{:?}", first.rays);
}

#[test]
fn large_images_render_in_several_batches_per_pass() {
    // One pass over more pixels than a batch holds gives the image a single batch would.
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let data = SceneData::new(&scene, 32, 32);
    let settings = RenderSettings { width: 32, height: 32, spp: 2, ..Default::default() };
    let whole = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    let split = render(&data, &RenderSettings { paths_per_batch: 300, ..settings }, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    assert!(whole.film == split.film);
}

#[test]
fn render_command_writes_the_default_scene() {
    if context().is_none() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("strata-gpu-cli-{}", std::process::id()));
    let exr = dir.join("cornell.exr");
    let out = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(["render", "--spp", "4", "--width", "32", "--quiet", "-o", exr.to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("cornell.exr") && stderr.contains(" s"), "prints where the files went and the time: {stderr}");
    let image = strata::image::read_exr(&exr).unwrap();
    assert_eq!((image.width, image.height), (32, 32), "the Cornell camera's aspect ratio is 1");
    assert!(image.mean().iter().all(|&m| m > 0.0));
    assert!(dir.join("cornell.png").exists());
}

/// A GPU render stopped, checkpointed and resumed is the uninterrupted GPU render, bit for bit.
#[test]
fn a_resumed_gpu_render_is_the_uninterrupted_render_bit_for_bit() {
    let Some(gpu) = crate::context() else { return };
    let job = strata::render::job::Job::prepare(None, &Settings { film: FilmSettings { width: Some(24), height: Some(16), spp: Some(24), ..Default::default() }, ..Default::default() }).unwrap();
    crate::common::part::check_resume(&job, strata::render::Device::Gpu, Some(&gpu));
}

/// A scene whose textures outgrow one texture of the adapter's (by one row of texels) is refused
/// before anything is made, with the sizes and what to do. (A film past a storage binding renders
/// in tiles: tests/gpu/tiles.rs.)
#[test]
fn textures_larger_than_a_texture_are_refused_with_their_sizes() {
    let Some(gpu) = crate::context() else { return };
    let mut data = strata::device_data::scene_data::SceneData::new(&strata::scene::load_default(None).unwrap().scene, 16, 16);
    let rows = gpu.device.limits().max_texture_dimension_2d as usize + 1;
    data.scene.texels = vec![[0.0; 4]; strata::gpu::TEXELS_PER_ROW * rows];
    let settings = strata::render::RenderSettings { width: 16, height: 16, spp: 1, ..Default::default() };
    let message = strata::render::Renderer::new(&data, &settings, strata::render::Device::Gpu, Some(&gpu)).err().expect("refused").to_string();
    let mib = format!("the scene's textures: {:.1} MiB", (data.scene.texels.len() * 16) as f64 / (1 << 20) as f64);
    assert!(message.contains(&mib) && message.contains("smaller textures"), "{message}");
}

/// A device lost in the middle of a render is reported as lost (no panic, no hang), and the
/// checkpoint written before it continues on a new device to the uninterrupted render, bit for
/// bit. (`Device::destroy` loses the device as a driver reset would.)
#[test]
fn a_lost_device_is_reported_and_its_last_checkpoint_resumes() {
    use strata::render::part::Part;
    use strata::render::{Device, RenderError, Renderer};
    let Some(gpu) = crate::context() else { return };
    let job = strata::render::job::Job::prepare(None, &Settings { film: FilmSettings { width: Some(24), height: Some(16), spp: Some(24), ..Default::default() }, ..Default::default() }).unwrap();
    let mut renderer = Renderer::new(&job.data, &job.settings, Device::Gpu, Some(&gpu)).unwrap();
    for _ in 0..3 {
        assert!(renderer.pass().unwrap());
    }
    let path = std::env::temp_dir().join(format!("strata-lost-{}.strata", std::process::id()));
    renderer.part("provenance").unwrap().write(&path).unwrap();
    gpu.device.destroy();
    let error = loop {
        match renderer.pass() {
            Ok(true) => {}
            Ok(false) => panic!("the render finished on a lost device"),
            Err(e) => break e,
        }
    };
    eprintln!("{error}");
    assert!(matches!(error, RenderError::Gpu(strata::gpu::GpuError::DeviceLost(_))), "{error}");
    assert!(error.to_string().contains("--resume"), "{error}");
    drop(renderer);
    let fresh = strata::gpu::GpuContext::new().unwrap();
    let render_all = |checkpoint: Option<&Part>| {
        let mut renderer = Renderer::new(&job.data, &job.settings, Device::Gpu, Some(&fresh)).unwrap();
        if let Some(part) = checkpoint {
            renderer.resume(part).unwrap();
        }
        while renderer.pass().unwrap() {}
        renderer.finish().unwrap().film
    };
    let resumed = render_all(Some(&Part::read(&path).unwrap()));
    let uninterrupted = render_all(None);
    assert!(bytemuck::cast_slice::<_, u8>(&resumed) == bytemuck::cast_slice::<_, u8>(&uninterrupted), "the resumed render differs from the uninterrupted one");
    std::fs::remove_file(&path).ok();
}
