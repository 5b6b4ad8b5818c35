//! Resuming from a checkpoint, on either device (tests/*/part.rs).

use strata::device_data::layouts::FilmPixel;
use strata::render::job::Job;
use strata::render::part::Part;
use strata::render::{Device, Renderer};

/// A render stopped after three passes (1 + 2 + 4 samples), its checkpoint written and read
/// back, and resumed, ends with the film of the uninterrupted render, byte for byte; and so does
/// a confidence-mode render stopped after two of its adaptive passes (the film is all its
/// decisions read), while the contrast mode, whose one decision is not in the film, is refused.
pub fn check_resume(job: &Job, device: Device, gpu: Option<&strata::gpu::GpuContext>) {
    check_resume_after(job, &job.settings, 3, device, gpu);
    let adaptive = strata::render::adaptive::AdaptiveSettings { mode: strata::render::adaptive::AdaptiveMode::Confidence, target_error: 0.3, min_spp: 8, ..Default::default() };
    let confidence = strata::render::RenderSettings { spp: 256, adaptive, ..job.settings.clone() };
    // Passes of 1, 2, 4 and 1 uniform samples, then two adaptive ones.
    check_resume_after(job, &confidence, 6, device, gpu);
    let contrast = strata::render::RenderSettings { adaptive: strata::render::adaptive::AdaptiveSettings { mode: strata::render::adaptive::AdaptiveMode::Contrast, ..adaptive }, ..confidence };
    let mut renderer = Renderer::new(&job.data, &contrast, device, gpu).unwrap();
    for _ in 0..6 {
        renderer.pass().unwrap();
    }
    let part = renderer.part("provenance").unwrap();
    let refused = Renderer::new(&job.data, &contrast, device, gpu).unwrap().resume(&part).unwrap_err().to_string();
    assert!(refused.contains("contrast mode keeps state a checkpoint does not hold"), "{refused}");
}

fn check_resume_after(job: &Job, settings: &strata::render::RenderSettings, passes: u32, device: Device, gpu: Option<&strata::gpu::GpuContext>) {
    let render_all = |checkpoint: Option<&Part>| {
        let mut renderer = Renderer::new(&job.data, settings, device, gpu).unwrap();
        if let Some(part) = checkpoint {
            renderer.resume(part).unwrap();
        }
        while renderer.pass().unwrap() {}
        renderer.finish().unwrap().film
    };
    let uninterrupted = render_all(None);
    if settings.adaptive.mode != strata::render::adaptive::AdaptiveMode::Off {
        let counts: std::collections::BTreeSet<u32> = uninterrupted.iter().map(|p| p.sample_count).collect();
        assert!(counts.len() > 2, "the adaptive render should give pixels different counts: {counts:?}");
    }
    // Stopped after `passes`, written and read back.
    let mut renderer = Renderer::new(&job.data, settings, device, gpu).unwrap();
    for _ in 0..passes {
        assert!(renderer.pass().unwrap());
    }
    let spp = renderer.progress().spp;
    let path = std::env::temp_dir().join(format!("strata-resume-{device:?}-{}.strata", std::process::id()));
    renderer.part("provenance").unwrap().write(&path).unwrap();
    drop(renderer);
    let checkpoint = Part::read(&path).unwrap();
    assert_eq!((checkpoint.header.first_sample, checkpoint.header.end_sample, checkpoint.header.passes), (0, spp, passes));
    if passes == 3 {
        assert_eq!(spp, 7, "1 + 2 + 4 samples");
    }
    let resumed = render_all(Some(&checkpoint));
    assert!(bytemuck::cast_slice::<FilmPixel, u8>(&resumed) == bytemuck::cast_slice::<FilmPixel, u8>(&uninterrupted), "{:?}: the resumed render differs from the uninterrupted one", settings.adaptive.mode);
    std::fs::remove_file(&path).ok();
}

