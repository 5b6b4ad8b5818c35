//! What a sampler buys, measured with Strata as a library: a reference rendered with many
//! samples, then every sampler at a few, each image's error against the reference.
//!
//! ```text
//! cargo run --release --example compare_samplers -- [SCENE [WIDTH [SPP [gpu|cpu]]]]
//! cargo run --release --example compare_samplers -- scenes/soft-shadows.toml 64 16
//! ```
//!
//! The reference takes 64 times SPP samples a pixel from another seed; the errors are the mean
//! squared error and the relative one (squared error over the reference's square), each less the
//! reference's own variance of its mean, as `strata report` computes them.

use std::path::PathBuf;
use std::process::ExitCode;
use strata::choice::Choice;
use strata::device_data::sampler_data::SamplerKind;
use strata::gpu::GpuContext;
use strata::lab::report::{Reference, errors};
use strata::render::{Device, job::Job, render, settings::Settings};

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
    let usage = "usage: compare_samplers [SCENE [WIDTH [SPP [gpu|cpu]]]]";
    let mut args = std::env::args().skip(1);
    let scene = args.next().map(PathBuf::from);
    let mut flags = Settings::default();
    flags.film.width = Some(args.next().map_or(Ok(64), |w| w.parse()).map_err(|_| usage)?);
    let spp: u32 = args.next().map_or(Ok(16), |s| s.parse()).map_err(|_| usage)?;
    let want_cpu = match args.next().as_deref() {
        None | Some("gpu") => false,
        Some("cpu") => true,
        Some(_) => return Err(usage.into()),
    };

    // No scene: the built-in Cornell box.
    let mut job = Job::prepare(scene.as_deref(), &flags)?;
    let gpu = if want_cpu { None } else { GpuContext::new().ok() };
    let device = if gpu.is_some() { Device::Gpu } else { Device::Cpu };

    let settings = job.sample_with(SamplerKind::Independent, 64 * spp, 1);
    let reference = Reference::from_render(&render(&job.data, &settings, device, gpu.as_ref(), |_| {})?, String::new());
    println!("reference: {} spp on {device:?}; each sampler at {spp} spp", 64 * spp);
    println!("{:<12} {:>12} {:>12}", "sampler", "MSE", "relMSE");
    for &kind in SamplerKind::ALL {
        let settings = job.sample_with(kind, spp, 0);
        let out = render(&job.data, &settings, device, gpu.as_ref(), |_| {})?;
        let e = errors(&out.film, &reference);
        println!("{:<12} {:>12.4e} {:>12.4e}", kind.name(), e.mse, e.relmse);
    }
    Ok(())
}
