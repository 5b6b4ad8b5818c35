//! Resuming from a checkpoint, on either device (tests/*/part.rs).

use strata::gpu::layouts::FilmPixel;
use strata::render::job::Job;
use strata::render::part::Part;
use strata::render::{Device, Renderer};

/// A render stopped after three passes (1 + 2 + 4 samples), its checkpoint written and read
/// back, and resumed, ends with the film of the uninterrupted render, byte for byte.
pub fn check_resume(job: &Job, device: Device, gpu: Option<&strata::gpu::GpuContext>) {
    let settings = &job.settings;
    let render_all = |checkpoint: Option<&Part>| {
        let mut renderer = Renderer::new(&job.data, settings, device, gpu).unwrap();
        if let Some(part) = checkpoint {
            renderer.resume(part).unwrap();
        }
        while renderer.pass().unwrap() {}
        renderer.finish().unwrap().film
    };
    let uninterrupted = render_all(None);
    // Stopped after three passes (1 + 2 + 4 samples), written and read back.
    let mut renderer = Renderer::new(&job.data, settings, device, gpu).unwrap();
    for _ in 0..3 {
        assert!(renderer.pass().unwrap());
    }
    let path = std::env::temp_dir().join(format!("strata-resume-{device:?}-{}.strata", std::process::id()));
    renderer.part("provenance").unwrap().write(&path).unwrap();
    drop(renderer);
    let checkpoint = Part::read(&path).unwrap();
    assert_eq!((checkpoint.header.first_sample, checkpoint.header.end_sample, checkpoint.header.passes), (0, 7, 3));
    let resumed = render_all(Some(&checkpoint));
    assert!(bytemuck::cast_slice::<FilmPixel, u8>(&resumed) == bytemuck::cast_slice::<FilmPixel, u8>(&uninterrupted), "the resumed render differs from the uninterrupted one");
    std::fs::remove_file(&path).ok();
}

