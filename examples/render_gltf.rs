//! Strata as a library: load a scene, render it progressively with a line per pass, write an EXR
//! (and a PNG beside it).
//!
//! ```text
//! cargo run --release --example render_gltf -- SCENE OUTPUT.exr [WIDTH [SPP [gpu|cpu]]]
//! cargo run --release --example render_gltf -- scenes/cornell-box.gltf out/cornell.exr 256 64
//! ```
//!
//! SCENE is a .gltf or .glb file, or a .toml settings file. The render runs on the GPU where wgpu
//! finds an adapter (lavapipe counts), else on the CPU reference; `cpu` asks for the CPU.

use std::path::PathBuf;
use std::process::ExitCode;
use strata::gpu::GpuContext;
use strata::render::{Device, Renderer, job::Job, settings::Settings};

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: render_gltf SCENE OUTPUT.exr [WIDTH [SPP [gpu|cpu]]]";
    let mut args = std::env::args().skip(1);
    let scene = PathBuf::from(args.next().ok_or(usage)?);
    let output = PathBuf::from(args.next().ok_or(usage)?);
    // The settings a command line would give: every key of the settings file is a field here,
    // and what is left out comes from the file (or Strata's defaults).
    let mut flags = Settings::default();
    flags.film.width = Some(args.next().map_or(Ok(256), |w| w.parse()).map_err(|_| usage)?);
    flags.film.spp = Some(args.next().map_or(Ok(64), |s| s.parse()).map_err(|_| usage)?);
    let want_cpu = match args.next().as_deref() {
        None | Some("gpu") => false,
        Some("cpu") => true,
        Some(_) => return Err(usage.into()),
    };

    // Loads the scene, checks the settings against it, and builds what the devices read.
    let job = Job::prepare(Some(&scene), &flags)?;
    for warning in &job.warnings {
        eprintln!("warning: {}: {warning}", scene.display());
    }
    let gpu = if want_cpu { None } else { GpuContext::new().ok() };
    let device = if gpu.is_some() { Device::Gpu } else { Device::Cpu };

    // One pass at a time: between passes the image so far could be read (`renderer.film()`),
    // and stopping early keeps what the passes gathered.
    let mut renderer = Renderer::new(&job.data, &job.settings, device, gpu.as_ref())?;
    while renderer.pass()? {
        let p = renderer.progress();
        println!("pass {:>3}: {:>5} of {} samples per pixel, {:.2} s", p.passes, p.spp, p.target_spp, p.elapsed.as_secs_f64());
    }
    let out = renderer.finish()?;
    let image = strata::device_data::film::film_image(out.width, out.height, &out.film);
    strata::image::write_exr(&output, &image)?;
    // And a PNG beside it, tone-mapped as `strata render` writes its own.
    strata::image::write_png(&output.with_extension("png"), &image)?;
    println!("wrote {} and its PNG ({}x{}, {} spp on {})", output.display(), out.width, out.height, out.spp, out.device_name);
    Ok(())
}
