//! `strata bench`: each part a function the command calls (`--only PART`). Every figure is a
//! ratio measured in the same run, against the CPU reference, the other integrator, a previous
//! shader folder or a peer renderer, since this kind of host drifts within minutes.

use super::LabError;
use crate::gpu::GpuContext;
use crate::gpu::shader::ShaderFiles;
use crate::lab::effects;
use crate::lab::peer::{PeerRender, PeerResults, embree_mrays_per_second, export_mitsuba};
use crate::render::job::Job;
use crate::render::settings::{AdaptiveSettingsFile, FilmSettings, Settings};
use crate::device_data::sampler_data::{SamplerData, SamplerKind};
use crate::device_data::scene_data::{DeviceScene, RenderChoices, SceneData};
use crate::render::{self, Device, RenderOutput, RenderSettings};
use crate::scene;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A run's figures in order: the median (the upper of the middle two for an even count) and the
/// range.
struct Spread {
    median: f64,
    low: f64,
    high: f64,
}

fn spread(values: &[f64]) -> Spread {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    Spread { median: v[v.len() / 2], low: v[0], high: v[v.len() - 1] }
}

/// Renders of each integrator in the throughput part's comparison of the two.
const MEGAKERNEL_ROUNDS: usize = 5;

/// Samples and rays per second on both devices and with both GPU integrators, and the cold start
/// to a first image.
pub fn throughput(context: &GpuContext, name: &str, data: &SceneData, settings: &RenderSettings, cpu_spp: u32, setup: std::time::Duration) -> Result<(), LabError> {
    // Cold: device, pipelines and the first pass, as a user's first render sees them.
    let cold = render::render(data, &RenderSettings { spp: settings.samples_per_pass(), ..settings.clone() }, Device::Gpu, Some(context), |_| {})
        ?;
    let wavefront_settings = RenderSettings { integrator: render::wavefront::Integrator::Wavefront, ..settings.clone() };
    let gpu = render::render(data, &wavefront_settings, Device::Gpu, Some(context), |_| {})?;
    // The megakernel against the wavefront, alternated (this host's speed drifts within a
    // minute): the median of the rounds' ratios.
    let megakernel_settings = RenderSettings { integrator: render::wavefront::Integrator::Megakernel, ..settings.clone() };
    render::render(data, &RenderSettings { spp: settings.samples_per_pass(), ..megakernel_settings.clone() }, Device::Gpu, Some(context), |_| {})?;
    let megakernel = render::render(data, &megakernel_settings, Device::Gpu, Some(context), |_| {})?;
    // The passes' time, without the setup (the megakernel compiles its own pipelines).
    let passes = |r: &RenderOutput| (r.elapsed - r.setup).as_secs_f64();
    let mut ratios = vec![passes(&gpu) / passes(&megakernel)];
    let mut setups = vec![(gpu.setup.as_secs_f64(), megakernel.setup.as_secs_f64())];
    for _ in 0..MEGAKERNEL_ROUNDS - 1 {
        let wavefront = render::render(data, &wavefront_settings, Device::Gpu, Some(context), |_| {})?;
        let megakernel = render::render(data, &megakernel_settings, Device::Gpu, Some(context), |_| {})?;
        ratios.push(passes(&wavefront) / passes(&megakernel));
        setups.push((wavefront.setup.as_secs_f64(), megakernel.setup.as_secs_f64()));
    }
    let cpu_settings = RenderSettings { spp: cpu_spp, ..settings.clone() };
    let cpu = render::render(data, &cpu_settings, Device::Cpu, None, |_| {})?;
    let report = |device: &str, r: &RenderOutput| {
        let seconds = r.elapsed.as_secs_f64();
        let samples = r.spp as f64 * (r.width * r.height) as f64;
        let rays = (r.rays.camera + r.rays.extension + r.rays.shadow) as f64;
        println!(
            "{device:4} {:>9.3} M samples/s {:>9.3} M rays/s  ({:.2} rays/sample: camera {}, extension {}, shadow {}; {} spp in {:.2} s) on {}",
            samples / seconds / 1e6,
            rays / seconds / 1e6,
            rays / samples,
            r.rays.camera,
            r.rays.extension,
            r.rays.shadow,
            r.spp,
            seconds,
            r.device_name
        );
        (samples / seconds, rays / seconds)
    };
    println!("scene {name} at {}x{}, max depth {}", settings.width, settings.height, settings.max_depth);
    let (gpu_samples, gpu_rays) = report("gpu wavefront", &gpu);
    let (megakernel_samples, _) = report("gpu megakernel", &megakernel);
    let (cpu_samples, cpu_rays) = report("cpu", &cpu);
    println!("gpu wavefront/cpu ratio: {:.2}x samples/s, {:.2}x rays/s", gpu_samples / cpu_samples, gpu_rays / cpu_rays);
    let median_setup = |pick: fn(&(f64, f64)) -> f64| spread(&setups.iter().map(pick).collect::<Vec<_>>()).median;
    let ratio = spread(&ratios);
    println!(
        "megakernel/wavefront: {:.2}x samples/s in the first round, setup included; the passes alone over {MEGAKERNEL_ROUNDS} rounds, alternated, median {:.3}x ({:.3}x to {:.3}x); setup (device, pipelines) median {:.3} s against {:.3} s",
        megakernel_samples / gpu_samples,
        ratio.median,
        ratio.low,
        ratio.high,
        median_setup(|s| s.1),
        median_setup(|s| s.0),
    );
    println!(
        "time to first finished pass: {:.3} s (device {:.3} s + pipelines and first pass {:.3} s)",
        (setup + cold.time_to_first_pass).as_secs_f64(),
        setup.as_secs_f64(),
        cold.time_to_first_pass.as_secs_f64()
    );
    Ok(())
}

/// Strata and Mitsuba 3 on the same scene and settings, in the same run: samples per second of
/// warm renders (Strata: after its first pass; Mitsuba: a second render of the same sample
/// count, after its JIT compilation), the time to a first image, and the images' means (the
/// same estimator of the same scene: they agree within noise); then the time each takes to an
/// image error. This machine's speed drifts by tens of percent within a minute, so the renderers
/// take turns, `PEER_ROUNDS` times, and each ratio is the median of the rounds' own.
pub fn peer(context: &GpuContext, scene: &scene::Scene, settings: &RenderSettings, python: &Path) -> Result<(), LabError> {
    const PEER_ROUNDS: usize = 3;
    let request = PeerRender { width: settings.width, height: settings.height, max_depth: settings.max_depth, spp: vec![settings.spp], variants: vec!["llvm_ad_rgb".into(), "scalar_rgb".into()], samplers: vec!["independent".into()] };
    let mut data = SceneData::new(scene, settings.width, settings.height);
    data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, settings.spp, 0).0);
    let pixels = (settings.width * settings.height) as f64;
    // Each row: its name, (M samples/s, ratio to Strata's GPU path) per round, and the last
    // round's time to a first image and image mean.
    struct Row {
        name: String,
        rounds: Vec<(f64, f64)>,
        first: String,
        mean: [f64; 3],
    }
    let mut rows: Vec<Row> = Vec::new();
    let mut unavailable: Vec<String> = Vec::new();
    let mut record = |name: String, rate: f64, gpu_rate: f64, first: String, mean: [f64; 3]| match rows.iter_mut().find(|r| r.name == name) {
        Some(row) => {
            row.rounds.push((rate / 1e6, rate / gpu_rate));
            (row.first, row.mean) = (first, mean);
        }
        None => rows.push(Row { name, rounds: vec![(rate / 1e6, rate / gpu_rate)], first, mean }),
    };
    for _ in 0..PEER_ROUNDS {
        let (peer, dir) = run_peer(scene, &request, python)?;
        let mut gpu_rate = None;
        for device in [Device::Gpu, Device::Cpu] {
            let cold = Instant::now();
            let out = render::render(&data, settings, device, (device == Device::Gpu).then_some(context), |_| {})?;
            let rate = 1.0 / effects::seconds_per_sample(&out);
            let reference = *gpu_rate.get_or_insert(rate);
            let first = out.time_to_first_pass.as_secs_f64() + (cold.elapsed() - out.elapsed).as_secs_f64();
            let name = format!("Strata {} ({})", if device == Device::Gpu { "GPU" } else { "CPU" }, out.device_name);
            record(name, rate, reference, format!("{first:.3} s (in process)"), crate::device_data::film::film_image(out.width, out.height, &out.film).mean());
        }
        let gpu_rate = gpu_rate.unwrap_or(1.0);
        for variant in &peer.variant {
            let Some(run) = variant.runs.last().filter(|_| variant.error.is_none()) else { continue };
            let mean = crate::image::read_exr(&run.image).map_or([f64::NAN; 3], |i| i.mean());
            let name = format!("Mitsuba {} ({} threads)", variant.name, variant.threads);
            record(name, run.spp as f64 * pixels / run.seconds, gpu_rate, format!("{:.3} s (from process start)", variant.cold_start), mean);
        }
        for variant in peer.variant.iter().filter(|v| v.error.is_some()) {
            let line = format!("  (Mitsuba {} unavailable: {})", variant.name, variant.error.as_deref().unwrap_or_default());
            if !unavailable.contains(&line) {
                unavailable.push(line);
            }
        }
        std::fs::remove_dir_all(&dir).ok();
    }
    println!("{} at {}x{}, max depth {}, {} spp, independent samples, box filter (Mitsuba: path, max_depth {}); {PEER_ROUNDS} rounds, the renderers in turn:", scene.name, settings.width, settings.height, settings.max_depth, settings.spp, settings.max_depth + 1);
    println!("  | renderer | M samples/s (median, range) | relative to Strata on the GPU (median of the rounds', range) | time to first image | image mean (R, G, B) |");
    println!("  |---|---:|---:|---:|---:|");
    let shown = |values: Vec<f64>, unit: &str| {
        let s = spread(&values);
        format!("{:.3}{unit} ({:.3} to {:.3})", s.median, s.low, s.high)
    };
    for row in &rows {
        let [r, g, b] = row.mean;
        println!(
            "  | {} | {} | {} | {} | {r:.4}, {g:.4}, {b:.4} |",
            row.name,
            shown(row.rounds.iter().map(|r| r.0).collect(), ""),
            shown(row.rounds.iter().map(|r| r.1).collect(), "x"),
            row.first
        );
    }
    for line in &unavailable {
        println!("{line}");
    }
    peer_error(context, scene, settings, python)
}

/// Renders `request` with the Mitsuba script; its results and the folder holding its images.
/// Strata's rays per second (GPU, both integrators, and the CPU reference; every camera,
/// extension and shadow ray over the render's passes, shading included) beside Embree's tutorials
/// on their own Cornell box, each measured in turn, three rounds. Traversal's anchor: Embree's
/// SIMD kernels on the same cores lavapipe runs on.
pub fn embree(context: &GpuContext, data: &SceneData, settings: &RenderSettings) -> Result<(), LabError> {
    const ROUNDS: usize = 3;
    let tools = ["pathtracer", "viewer"];
    let megakernel = RenderSettings { integrator: render::wavefront::Integrator::Megakernel, ..settings.clone() };
    let cpu = RenderSettings { spp: settings.spp.div_ceil(8), ..settings.clone() };
    let wavefront = RenderSettings { integrator: render::wavefront::Integrator::Wavefront, ..settings.clone() };
    let strata_runs = [("Strata GPU, wavefront", &wavefront, Device::Gpu), ("Strata GPU, megakernel", &megakernel, Device::Gpu), ("Strata CPU reference", &cpu, Device::Cpu)];
    let mut rows: Vec<(String, Vec<f64>)> = Vec::new();
    let mut record = |name: String, rate: f64| match rows.iter_mut().find(|r| r.0 == name) {
        Some(row) => row.1.push(rate),
        None => rows.push((name, vec![rate])),
    };
    let mut unavailable = None;
    for _ in 0..ROUNDS {
        for &(name, run, device) in &strata_runs {
            let out = render::render(data, run, device, (device == Device::Gpu).then_some(context), |_| {})?;
            let rays = (out.rays.camera + out.rays.extension + out.rays.shadow) as f64;
            // Without the setup, as Embree's benchmark mode times frames after its setup.
            record(name.to_string(), rays / (out.elapsed - out.setup).as_secs_f64() / 1e6);
        }
        for tool in tools {
            match embree_mrays_per_second(tool, settings.width, settings.height) {
                Ok(rate) => record(format!("Embree {tool} (its Cornell box)"), rate),
                Err(e) => unavailable = Some(e),
            }
        }
    }
    println!("rays per second at {}x{}, max depth {} ({} spp; the CPU reference {}), beside Embree's tutorials; {ROUNDS} rounds, in turn; Strata's GPU: {}:", settings.width, settings.height, settings.max_depth, settings.spp, cpu.spp, context.describe());
    println!("  | renderer | M rays/s (median, range) | relative to Strata's wavefront |");
    println!("  |---|---:|---:|");
    let reference = spread(&rows[0].1).median;
    for (name, rates) in &rows {
        let s = spread(rates);
        println!("  | {name} | {:.2} ({:.2} to {:.2}) | {:.2}x |", s.median, s.low, s.high, s.median / reference);
    }
    if let Some(e) = unavailable {
        println!("  (Embree unavailable: {e})");
    }
    Ok(())
}

/// Mitsuba's renders of `request`, by the script `peer::export_mitsuba` writes, run in `python`;
/// and the folder holding its files, for the caller to remove.
fn run_peer(scene: &scene::Scene, request: &PeerRender, python: &Path) -> Result<(PeerResults, PathBuf), LabError> {
    let dir = std::env::temp_dir().join(format!("strata-peer-{}-{}", std::process::id(), request.width));
    let script = export_mitsuba(scene, request, &dir)?;
    let output = std::process::Command::new(python).arg(&script).output().map_err(super::file_error(python))?;
    if !output.status.success() {
        return Err(super::program_error(format!("{} {}", python.display(), script.display()), String::from_utf8_lossy(&output.stderr).trim()));
    }
    Ok((PeerResults::parse(&String::from_utf8_lossy(&output.stdout))?, dir))
}

/// Equal error: the time Strata (GPU; independent and Sobol' samples, rmse adaptive sampling)
/// and Mitsuba's llvm variant (each of its samplers) take to each relMSE, and the samples per
/// pixel (what a sample buys, apart from its cost), interpolated log-log
/// along ladders of sample counts (Strata's adaptive mode: of targets) at 128x128, each image
/// against one reference (Strata's CPU reference, independent samples, its variance
/// subtracted). Times are warm: Strata's passes without its setup, Mitsuba's second render.
pub fn peer_error(context: &GpuContext, scene: &scene::Scene, settings: &RenderSettings, python: &Path) -> Result<(), LabError> {
    use render::adaptive::{AdaptiveMode, AdaptiveSettings};
    use crate::lab::report::{Reference, errors, interpolate};
    let size = 128;
    let ladder = vec![4, 8, 16, 32, 64, 128, 256];
    let base = RenderSettings { width: size, height: size, ..settings.clone() };
    // Mitsuba's ladder goes further: it reaches the smallest error target past Strata's last rung.
    let peer_ladder = ladder.iter().copied().chain([512, 1024]).collect();
    // Mitsuba's default sampler, and its stratified and low-discrepancy ones: best against best.
    let samplers = ["independent", "stratified", "multijitter", "orthogonal", "ldsampler"].map(String::from).to_vec();
    let request = PeerRender { width: size, height: size, max_depth: settings.max_depth, spp: peer_ladder, variants: vec!["llvm_ad_rgb".into()], samplers };
    let (peer, dir) = run_peer(scene, &request, python)?;
    // One scene, its sampler set for each render (SceneData's default: independent).
    let mut data = SceneData::new(scene, size, size);
    let reference_spp = 2048;
    let reference_run = RenderSettings { spp: reference_spp, seed: 77, ..base.clone() };
    let out = render::render(&data, &reference_run, Device::Cpu, None, |_| {})?;
    let reference = Reference::from_render(&out, String::new());
    // (seconds, relMSE, samples per pixel) of each render of a configuration.
    type Curve = Vec<(f64, f64, f64)>;
    let mut curves: Vec<(String, Curve)> = Vec::new();
    for variant in peer.variant.iter().filter(|v| v.error.is_none()) {
        let mut points = Vec::new();
        for run in &variant.runs {
            let image = crate::image::read_exr(&run.image)?;
            let film: Vec<crate::device_data::layouts::FilmPixel> = image.pixels.iter().map(|&mean| crate::device_data::layouts::FilmPixel { mean, ..Default::default() }).collect();
            points.push((run.seconds, errors(&film, &reference).relmse, run.actual_spp.unwrap_or(run.spp) as f64));
        }
        curves.push((format!("Mitsuba {}, {}", variant.name, variant.sampler), points));
    }
    std::fs::remove_dir_all(&dir).ok();
    let passes = |data: &SceneData, run: &RenderSettings| -> Result<(f64, f64, f64), LabError> {
        let mut renderer = render::Renderer::new(data, run, Device::Gpu, Some(context))?;
        let start = Instant::now();
        while renderer.pass()? {}
        let seconds = start.elapsed().as_secs_f64();
        let out = renderer.finish()?;
        Ok((seconds, errors(&out.film, &reference).relmse, out.rays.camera as f64 / out.film.len() as f64))
    };
    for kind in [SamplerKind::Independent, SamplerKind::Sobol] {
        let mut points = Vec::new();
        for &spp in &ladder {
            data.choose(|c| c.sampler = SamplerData::new(kind, spp, 0).0);
            points.push(passes(&data, &RenderSettings { spp, ..base.clone() })?);
        }
        curves.push((format!("Strata GPU, {}", kind.name()), points));
    }
    data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, 1024, 0).0);
    let adaptive = |target: f64| RenderSettings { spp: 1024, adaptive: AdaptiveSettings { mode: AdaptiveMode::Rmse, target_error: target, ..AdaptiveSettings::default() }, ..base.clone() };
    let points = [0.4, 0.2, 0.1, 0.05, 0.025].iter().map(|&t| passes(&data, &adaptive(t))).collect::<Result<Vec<_>, _>>()?;
    curves.push(("Strata GPU, independent, rmse adaptive".into(), points));
    let targets = [1e-2, 3e-3, 1e-3];
    println!("equal error ({size}x{size}, depth {}; relMSE against {reference_spp} spp of Strata's CPU reference, its variance subtracted; warm times):", settings.max_depth);
    println!("  | configuration | {} |", targets.iter().map(|t| format!("time to relMSE {t:.0e} | vs Mitsuba | vs Mitsuba's best")).collect::<Vec<_>>().join(" | "));
    println!("  |---|{}", "---:|---:|---:|".repeat(targets.len()));
    let time_to = |points: &[(f64, f64, f64)], target: f64| interpolate(&points.iter().map(|&(s, e, _)| (e, s)).collect::<Vec<_>>(), target);
    let spp_to = |points: &[(f64, f64, f64)], target: f64| interpolate(&points.iter().map(|&(_, e, n)| (e, n)).collect::<Vec<_>>(), target);
    let mitsuba: Vec<&Curve> = curves.iter().filter(|(name, _)| name.starts_with("Mitsuba")).map(|(_, p)| p).collect();
    // Mitsuba's default (its first curve, independent samples) and its fastest sampler at each target.
    let peer = |target: f64| mitsuba.first().and_then(|m| time_to(m, target));
    let peer_best = |target: f64| mitsuba.iter().filter_map(|m| time_to(m, target)).min_by(f64::total_cmp);
    for (name, points) in &curves {
        let cells: Vec<String> = targets
            .iter()
            .map(|&t| {
                let ratio = |m: Option<f64>, s: f64| m.map_or("-".to_string(), |m| format!("{:.2}x", m / s));
                match time_to(points, t) {
                    Some(s) => format!("{s:.3} s | {} | {}", ratio(peer(t), s), ratio(peer_best(t), s)),
                    None => "- | - | -".into(),
                }
            })
            .collect();
        println!("  | {name} | {} |", cells.join(" | "));
    }
    println!("  (vs Mitsuba: Mitsuba's time (independent samples) over this one's; vs Mitsuba's best: its fastest sampler's at that error; \"-\": outside the ladder)");
    // What a sample buys, apart from what it costs: fewer samples to an error is a better
    // sampler (or, for the adaptive mode, better placed samples).
    println!("samples per pixel to each error (the same renders; Mitsuba's as its samplers rounded them):");
    println!("  | configuration | {} |", targets.iter().map(|t| format!("spp to relMSE {t:.0e}")).collect::<Vec<_>>().join(" | "));
    println!("  |---|{}", "---:|".repeat(targets.len()));
    for (name, points) in &curves {
        let cells: Vec<String> = targets.iter().map(|&t| spp_to(points, t).map_or("-".to_string(), |n| format!("{n:.0}"))).collect();
        println!("  | {name} | {} |", cells.join(" | "));
    }
    Ok(())
}

/// How throughput holds up as the scene and the image grow: the scene with a sphere of 10k, 100k
/// and 1M triangles (BVH build rate, GPU memory per triangle, samples per second against the
/// scene alone), and the scene at 128^2 to 1024^2 (about two million samples each).
pub fn scaling(context: &GpuContext, scene: &scene::Scene, settings: &RenderSettings) -> Result<(), LabError> {
    // Samples per second after the first pass, the tiles, and the share of the render's time
    // their copies took.
    let measure = |data: &SceneData, run: &RenderSettings| -> Result<(f64, u32, f64), LabError> {
        let out = render::render(data, run, Device::Gpu, Some(context), |_| {})?;
        Ok((1.0 / effects::seconds_per_sample(&out), out.tiles, out.tile_copies.as_secs_f64() / out.elapsed.as_secs_f64()))
    };
    let rate = |data: &SceneData, run: &RenderSettings| Ok::<_, LabError>(measure(data, run)?.0);
    let rendered = |run: RenderSettings| measure(&SceneData::new(scene, run.width, run.height), &run);
    let run = RenderSettings { spp: 8, ..settings.clone() };
    let plain = rate(&SceneData::new(scene, settings.width, settings.height), &run)?;
    println!("geometry scaling ({}x{}, {} spp, depth {}; a sphere of n triangles in the scene; time after the first pass):", run.width, run.height, run.spp, run.max_depth);
    println!("  | triangles | scene data build | M triangles/s | GPU bytes per triangle | M samples/s | relative to the scene alone |");
    println!("  |---:|---:|---:|---:|---:|---:|");
    println!("  | {} | | | | {:.3} | 1.00x |", scene.triangles.len(), plain / 1e6);
    for n in [10_000, 100_000, 1_000_000] {
        let big = effects::with_tessellated_sphere(scene, n);
        let start = Instant::now();
        let data = SceneData::new(&big, run.width, run.height);
        let build = start.elapsed().as_secs_f64();
        let bytes = data.scene.nodes.len() * size_of::<crate::bvh::wide::WideBvhNode>()
            + data.scene.triangle_vertices.len() * 16
            + data.scene.triangle_shading.len() * size_of::<crate::device_data::layouts::TriangleShading>()
            + data.scene.corner_attributes.len() * 16;
        let count = big.triangles.len();
        let r = rate(&data, &run)?;
        println!("  | {count} | {build:.2} s | {:.2} | {:.0} | {:.3} | {:.2}x |", count as f64 / build / 1e6, bytes as f64 / count as f64, r / 1e6, r / plain);
    }
    println!("resolution scaling ({}, depth {}, about 2M samples each; time after the first pass):", scene.name, settings.max_depth);
    println!("  | image | spp | M samples/s | relative to 256x256 |");
    println!("  |---|---:|---:|---:|");
    let at = |size: u32| -> Result<f64, LabError> {
        let spp = ((1u32 << 21) / (size * size)).max(2);
        Ok(rendered(RenderSettings { width: size, height: size, spp, ..settings.clone() })?.0)
    };
    let base = at(256)?;
    for size in [128, 256, 512, 1024] {
        let r = if size == 256 { base } else { at(size)? };
        println!("  | {size}x{size} | {} | {:.3} | {:.2}x |", ((1u32 << 21) / (size * size)).max(2), r / 1e6, r / base);
    }
    // Frames of one shape, so the share of the view the scene fills stays the same, past the
    // size one film tile holds on this device.
    println!("frames in film tiles ({} pixels a tile on {}; at least 2M samples after the first pass):", render::wavefront::Wavefront::most_film_pixels(context), context.adapter_info.name);
    println!("  | frame | tiles | spp | M samples/s | relative to 1280x720 | the tiles' uploads and readbacks |");
    println!("  |---|---:|---:|---:|---:|---:|");
    let mut first = None;
    for (width, height) in [(1280, 720), (1600, 900), (1920, 1080), (2560, 1440), (3840, 2160)] {
        let spp = 1 + (1u32 << 21).div_ceil(width * height);
        let (rate, tiles, copies) = rendered(RenderSettings { width, height, spp, ..settings.clone() })?;
        let base = *first.get_or_insert(rate);
        println!("  | {width}x{height} | {tiles} | {spp} | {:.3} | {:.2}x | {:.1}% of the time |", rate / 1e6, rate / base, 100.0 * copies);
    }
    // What tiles cost: one frame that fits a tile, in one tile and in four, in turn (this
    // machine's speed drifts over tens of seconds), three pairs; batches of a tile's pixels in
    // both, so that only the tiles differ.
    let (width, height) = (1600u32, 900u32);
    let four = (width * height).div_ceil(4);
    let timed = |tile_pixels: Option<u32>| Ok::<_, LabError>(rendered(RenderSettings { width, height, spp: 3, tile_pixels, paths_per_batch: four, ..settings.clone() })?.0);
    let mut ratios = Vec::new();
    for _ in 0..3 {
        let one = timed(None)?;
        ratios.push(timed(Some(four))? / one);
    }
    let ratio = spread(&ratios);
    println!("  {width}x{height} in four tiles against one, in batches of {four} paths (each tile's film uploaded and read back every pass): {:.3}x the samples per second (median of 3 pairs, {:.3}x to {:.3}x)", ratio.median, ratio.low, ratio.high);
    Ok(())
}

/// The peak memory of 3840x2160 and 7680x4320 renders of the built-in scene, one sample a pixel,
/// on each device, beside the estimate a render is refused by (`host_memory::render_bytes`);
/// then the refining modes' structures at 960x540 on the CPU, above a uniform render's, beside
/// the estimate their rounds are checked by. Each render is a process of its own (`strata
/// render`, which reports its peak resident memory), so no other part's memory counts.
pub fn memory(context: &GpuContext, settings: &RenderSettings) -> Result<(), LabError> {
    use render::host_memory::*;
    let exe = std::env::current_exe().map_err(super::file_error(Path::new("the strata executable")))?;
    let dir = std::env::temp_dir().join(format!("strata-bench-memory-{}", std::process::id()));
    let gib = |bytes: f64| bytes / (1u64 << 30) as f64;
    // The peak in bytes, the mean samples a pixel, and the seconds, of `strata render ARGS`.
    let render = |args: &[String]| -> Result<(f64, f64, String), LabError> {
        let run = std::process::Command::new(&exe).arg("render").args(args).args(["--quiet", "-o"]).arg(dir.join("memory.exr")).output().map_err(super::file_error(&exe))?;
        let stderr = String::from_utf8_lossy(&run.stderr);
        let last = stderr.lines().last().unwrap_or_default();
        let peak = last.split(", peak memory ").nth(1).and_then(|p| p.strip_suffix(" GiB")).and_then(|p| p.parse::<f64>().ok());
        let (Some(peak), true) = (peak, run.status.success()) else { return Err(super::program_error(format!("strata render {}", args.join(" ")), stderr)) };
        let spp = last.split(" spp on average").next().and_then(|r| r.rsplit(' ').next()).and_then(|n| n.parse::<f64>().ok()).unwrap_or(1.0);
        let seconds = last.split(") in ").nth(1).and_then(|r| r.split(" s").next()).unwrap_or("?").to_string();
        Ok((peak * (1u64 << 30) as f64, spp, seconds))
    };
    let words = |line: &str| line.split_whitespace().map(String::from).collect::<Vec<_>>();
    println!("peak memory (the built-in scene, 1 spp, depth {}; on lavapipe the GPU's memory is the host's):", settings.max_depth);
    println!("  | frame | device | film tiles | film on the host | peak resident memory | bytes a pixel | estimate refused by | time |");
    println!("  |---|---|---:|---:|---:|---:|---:|---:|");
    for (width, height) in [(3840u32, 2160u32), (7680, 4320)] {
        for device in ["gpu", "cpu"] {
            let (peak, _, seconds) = render(&words(&format!("--device {device} --width {width} --height {height} --spp 1 --max-depth {}", settings.max_depth)))?;
            let pixels = width as u64 * height as u64;
            let most = if device == "gpu" { render::wavefront::Wavefront::most_film_pixels(context) } else { u32::MAX };
            let tiles = render::tiles::film_tiles(width * height, most).len();
            let estimate = render_bytes(&RenderSettings { width, height, spp: 1, ..settings.clone() }).0 as f64;
            let film = render::tiles::film_bytes(pixels) as f64;
            println!("  | {width}x{height} | {device} | {tiles} | {:.2} GiB | {:.2} GiB | {:.0} | {:.2} GiB | {seconds} s |", gib(film), gib(peak), peak / pixels as f64, gib(estimate));
        }
    }
    let (width, height) = (960u32, 540u32);
    let pixels = (width * height) as f64;
    let base = format!("--device cpu --width {width} --height {height} --max-depth {}", settings.max_depth);
    let (uniform, _, _) = render(&words(&format!("{base} --spp 1")))?;
    println!("the refining modes' structures ({width}x{height} on the CPU reference, above a uniform render's {:.2} GiB; the estimate per pixel from the mean samples a pixel took):", gib(uniform));
    println!("  | mode | mean spp | peak resident memory | bytes a pixel above uniform | estimate | time |");
    println!("  |---|---:|---:|---:|---:|---:|");
    let whitted = |depth: u32, k: u32| (format!("whitted, depth {depth}, {k} paths a corner"), format!("--adaptive whitted --split-depth {depth} --min-spp {k} --spp 400"), k);
    let kajiya = |spp: u32| (format!("kajiya, at most {spp} spp"), format!("--adaptive kajiya --min-spp 4 --spp {spp}"), 0);
    let modes = [whitted(0, 2), whitted(1, 2), whitted(2, 2), whitted(3, 2), whitted(0, 16), whitted(1, 16), whitted(2, 16), kajiya(4), kajiya(16), kajiya(64)];
    for (name, flags, k) in modes {
        let (peak, spp, seconds) = render(&words(&format!("{base} {flags}")))?;
        let estimate = if k > 0 { WHITTED_BYTES_PER_PIXEL as f64 + spp / k as f64 * whitted_round_bytes(1, k) as f64 } else { KAJIYA_BYTES_PER_PIXEL as f64 + KAJIYA_BYTES_PER_SAMPLE as f64 * spp };
        println!("  | {name} | {spp:.1} | {:.2} GiB | {:.0} | {estimate:.0} | {seconds} s |", gib(peak), (peak - uniform) / pixels);
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}

/// Trees from different builders for the same scenes (the bench's scene, and it with a sphere of
/// 100k triangles): their SAH cost (`bvh::sah_cost`, traversal cost 2, summed over the kinds'
/// trees), shape and the GPU's
/// samples per second relative to the default tree's, each render paired with one of the default
/// just before it (this machine's speed drifts over tens of seconds), three pairs, the median
/// and the range.
pub fn bvh(context: &GpuContext, scene: &scene::Scene, settings: &RenderSettings) -> Result<(), LabError> {
    use crate::bvh::{Bvh, SahParams};
    type Builder = Box<dyn Fn(&[(glam::Vec3, glam::Vec3)]) -> Option<Bvh>>;
    let sah = |params: SahParams| -> Builder { Box::new(move |boxes| Some(Bvh::build_with(boxes, params))) };
    let default = SahParams::DEFAULT;
    let mut builders: Vec<(String, Builder)> = vec![
        (
            format!(
                "Strata binned SAH, traversal cost {}, leaves to {}, {} bins, {} reinsertion pass (the default)",
                default.traversal_cost, default.max_leaf_size, default.bins, default.reinsertion_passes
            ),
            sah(default),
        ),
        ("Strata, no reinsertion (the default before 2026-12-18)".into(), sah(SahParams { reinsertion_passes: 0, ..default })),
        ("Strata, traversal cost 2 (the default with binary nodes)".into(), sah(SahParams { traversal_cost: 2.0, ..default })),
        ("Strata, traversal cost 4".into(), sah(SahParams { traversal_cost: 4.0, ..default })),
        ("Strata, leaves to 4".into(), sah(SahParams { max_leaf_size: 4, ..default })),
        (format!("Strata, {} bins", crate::bvh::MAX_BINS), sah(SahParams { bins: crate::bvh::MAX_BINS, ..default })),
        ("Strata, 3 reinsertion passes".into(), sah(SahParams { reinsertion_passes: 3, ..default })),
    ];
    // obvhs's presets, without pre-splitting (a triangle in several leaves would be several
    // triangles, and several lights).
    let obvhs = |params: obvhs::BvhBuildParams| -> Builder { Box::new(move |boxes| crate::bvh::obvhs::build(boxes, params)) };
    builders.push(("obvhs PLOC, medium_build".into(), obvhs(obvhs::BvhBuildParams::medium_build())));
    builders.push(("obvhs PLOC, slow_build".into(), obvhs(obvhs::BvhBuildParams { pre_split: false, ..obvhs::BvhBuildParams::slow_build() })));
    builders.push(("obvhs PLOC, slow_build, leaf collapse at traversal cost 2".into(), obvhs(obvhs::BvhBuildParams { pre_split: false, collapse_traversal_cost: 2.0, ..obvhs::BvhBuildParams::slow_build() })));
    let run = RenderSettings { spp: 8, ..settings.clone() };
    for scene in [scene.clone(), effects::with_tessellated_sphere(scene, 100_000)] {
        println!("BVH builders on {} ({} triangles; {}x{}, {} spp, depth {}, time after the first pass):", scene.name, scene.triangles.len(), run.width, run.height, run.spp, run.max_depth);
        println!("  | builder | scene data build | SAH cost | nodes | wide nodes | mean leaf size | depth | M samples/s relative to the default (median of 3 pairs, range) |");
        println!("  |---|---:|---:|---:|---:|---:|---:|---:|");
        let mut built = Vec::new();
        for (name, build) in &builders {
            let failed = std::cell::Cell::new(false);
            // The binary trees' SAH cost (every ray traverses each kind's tree), nodes, leaves.
            let shape = std::cell::Cell::new((0.0, 0, 0));
            let start = Instant::now();
            let device_scene = DeviceScene::with_bvh_builder(&scene, run.width, run.height, &|boxes| {
                let tree = build(boxes).unwrap_or_else(|| {
                    failed.set(true);
                    Bvh::build_over_boxes(boxes)
                });
                let (sah, nodes, leaves) = shape.get();
                let leaf_count = tree.nodes.iter().filter(|n| n.count > 0).count();
                shape.set((sah + crate::bvh::sah_cost(&tree.nodes, 0, 2.0), nodes + tree.nodes.len(), leaves + leaf_count));
                tree
            });
            let data = SceneData::with_choices(device_scene, RenderChoices::default());
            let seconds = start.elapsed().as_secs_f64();
            if failed.get() {
                println!(
                    "  | {name} | deeper than the traversal stack's {} levels or leaves over {} triangles: not rendered | | | | | | |",
                    crate::bvh::MAX_DEPTH,
                    crate::bvh::MAX_LEAF_SIZE
                );
                continue;
            }
            built.push((name, data, seconds, shape.get()));
        }
        let rate = |data: &SceneData| -> Result<f64, LabError> {
            let out = render::render(data, &run, Device::Gpu, Some(context), |_| {})?;
            Ok(1.0 / effects::seconds_per_sample(&out))
        };
        let mut defaults = Vec::new();
        for (k, (name, data, seconds, (sah, nodes, leaves))) in built.iter().enumerate() {
            // Each against the default rendered just before it, three times: the median ratio.
            let mut ratios = Vec::new();
            if k > 0 {
                for _ in 0..3 {
                    let before = rate(&built[0].1)?;
                    defaults.push(before);
                    ratios.push(rate(data)? / before);
                }
                ratios.sort_by(f64::total_cmp);
            }
            let relative = match ratios.as_slice() {
                [low, median, high] => format!("{median:.3}x ({low:.3} to {high:.3})"),
                _ => "1".into(),
            };
            println!(
                "  | {name} | {seconds:.2} s | {sah:.1} | {nodes} | {} | {:.2} | {} | {relative} |",
                data.scene.nodes.len(),
                scene.triangles.len() as f64 / *leaves as f64,
                data.scene.bvh_depth,
            );
        }
        defaults.sort_by(f64::total_cmp);
        if let Some(median) = defaults.get(defaults.len() / 2) {
            println!("  (the default's median: {:.3} M samples/s over {} renders)", median / 1e6, defaults.len());
        }
    }
    Ok(())
}

/// Where the GPU time goes, from timestamp queries around every dispatch (a render of its own:
/// the readback after every batch would slow a timed one), the wavefront's stages; with
/// `compare`, a shader folder's against the built-in shaders, alternated `rounds` times.
pub fn stages(context: &GpuContext, data: &SceneData, settings: &RenderSettings, compare: Option<&Path>, rounds: u32) -> Result<(), LabError> {
    if !context.has_timestamps() {
        return Ok(());
    }
    // The stages are the wavefront's.
    let settings = &RenderSettings { integrator: render::wavefront::Integrator::Wavefront, ..settings.clone() };
    let mut variants = vec![("built-in shaders".to_string(), ShaderFiles::Embedded)];
    if let Some(dir) = compare {
        if !dir.join("wavefront").is_dir() {
            return Err(LabError::Unsuitable(format!("--compare-shaders {}: not a shader folder (no wavefront/ in it; copy shaders/ and edit the copy)", dir.display())));
        }
        variants.push((format!("shaders from {}", dir.display()), ShaderFiles::from_dir(dir)));
    }
    // times[variant][round][stage]
    let mut times = vec![Vec::new(); variants.len()];
    let mut rays = vec![None; variants.len()];
    if compare.is_some() {
        // Untimed, so that neither variant's first round pays for the process's first render.
        render::render(data, &RenderSettings { spp: settings.samples_per_pass(), ..settings.clone() }, Device::Gpu, Some(context), |_| {})?;
    }
    for round in 0..rounds.max(1) {
        // Alternate the order (AB, BA, ...) so that a steady drift favours neither.
        let order: Vec<usize> = if round % 2 == 0 { (0..variants.len()).collect() } else { (0..variants.len()).rev().collect() };
        for v in order {
            let (name, shaders) = &variants[v];
            let run = RenderSettings { profile_stages: true, shaders: shaders.clone(), ..settings.clone() };
            let profiled = render::render(data, &run, Device::Gpu, Some(context), |_| {}).map_err(|e| super::program_error(name, e.to_string()))?;
            let stage_times: Vec<f64> = profiled.stage_times.expect("profiling was enabled").iter().map(|t| t.as_secs_f64()).collect();
            if rounds > 1 || compare.is_some() {
                println!("round {} ({name}): {:.3} s of GPU time", round + 1, stage_times.iter().sum::<f64>());
            }
            times[v].push(stage_times);
            rays[v].get_or_insert(profiled.rays);
        }
    }
    let median = |mut x: Vec<f64>| {
        x.sort_by(f64::total_cmp);
        let n = x.len();
        (x[(n - 1) / 2] + x[n / 2]) / 2.0
    };
    // Each variant's median time of each stage over the rounds.
    let medians: Vec<Vec<f64>> = times.iter().map(|rounds| (0..render::wavefront::STAGES.len()).map(|s| median(rounds.iter().map(|r| r[s]).collect())).collect()).collect();
    // The rays each tracing stage handles: camera and extension rays, and shadow rays.
    let stage_rays = |rays: &crate::cpu::wavefront::RayCounts, stage: render::wavefront::Stage| match stage {
        render::wavefront::Stage::IntersectClosest => Some(rays.camera + rays.extension),
        render::wavefront::Stage::TraceShadowRays => Some(rays.shadow),
        _ => None,
    };
    let rays: Vec<crate::cpu::wavefront::RayCounts> = rays.into_iter().map(|r| r.expect("one round at least")).collect();
    for (((name, _), m), rays) in variants.iter().zip(&medians).zip(&rays) {
        let total: f64 = m.iter().sum();
        println!("gpu time by stage ({name}; {} spp, {:.2} s of GPU time{}):", settings.spp, total, if rounds > 1 { format!(", each stage's median of {rounds} rounds") } else { String::new() });
        for (&stage, &t) in render::wavefront::STAGES.iter().zip(m) {
            let rate = stage_rays(rays, stage).map_or(String::new(), |n| format!("  {:.2} M rays/s ({n} rays)", n as f64 / t / 1e6));
            println!("  {:22} {:8.3} s {:5.1}%{rate}", stage.name(), t, 100.0 * t / total);
        }
    }
    if let [base, other] = &times[..] {
        if rays[0] != rays[1] {
            println!("note: the two traced different rays (above): the compared shaders changed the paths, not only their cost");
        }
        // Paired by round (the two renders of a round ran in the same minutes), then the median.
        let ratio = |f: &dyn Fn(&Vec<f64>) -> f64| median(base.iter().zip(other).map(|(a, b)| f(a) / f(b)).collect());
        println!("built-in time over the compared shaders', the median of the rounds' ratios (above 1: the compared ones are faster):");
        for (s, &stage) in render::wavefront::STAGES.iter().enumerate() {
            if medians[0][s] > 0.0 {
                println!("  {:22} {:.3}x", stage.name(), ratio(&|r| r[s]));
            }
        }
        println!("  {:22} {:.3}x", "all stages", ratio(&|r| r.iter().sum()));
        let totals: Vec<String> = base.iter().zip(other).map(|(a, b)| format!("{:.3}", a.iter().sum::<f64>() / b.iter().sum::<f64>())).collect();
        println!("  each round's ratio of totals: {}", totals.join(", "));
    }
    Ok(())
}

/// What each sampler costs per 2D sample, on the GPU (`shaders/test/sampler_bench.wgsl`) and on
/// the CPU twin, for the render's sample count (stratified strata and the Poisson pattern depend
/// on it).
pub fn samplers(context: &GpuContext, settings: &RenderSettings) -> Result<(), LabError> {
    use crate::cpu::sampler::{SampleKey, sample_2d};
    use crate::gpu::harness::{KernelData, time_test_kernel};
    let threads = 1u32 << 20;
    let per_thread = 16u64;
    println!("sampler cost ({} spp settings, {} 2D samples per run):", settings.spp, threads as u64 * per_thread);
    for kind in [SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol] {
        let (sampler, _) = SamplerData::new(kind, settings.spp, 1);
        let data = KernelData { sampler: sampler.clone(), ..Default::default() };
        let repeats = 4;
        let gpu = time_test_kernel(context, "test/sampler_bench.wgsl", "sampler_bench", &[0], threads, repeats, &data)
            ?;
        let gpu_rate = (threads as u64 * per_thread * repeats as u64) as f64 / gpu.as_secs_f64();
        let start = Instant::now();
        let checksum: u32 = (0..threads)
            .into_par_iter()
            .map(|i| {
                let key = SampleKey { pixel: i % 65536, index: i / 65536, seed: 7 };
                (0..per_thread as u32).fold(0u32, |c, d| {
                    let u = sample_2d(&sampler, key, 2 * d);
                    c ^ u[0].to_bits() ^ (u[1].to_bits() << 1)
                })
            })
            .reduce(|| 0, |a, b| a ^ b);
        let cpu_rate = (threads as u64 * per_thread) as f64 / start.elapsed().as_secs_f64();
        println!("  {:12} gpu {:8.1} M samples/s   cpu {:8.1} M samples/s (checksum {checksum:08x})", kind.name(), gpu_rate / 1e6, cpu_rate / 1e6);
    }
    Ok(())
}

/// What each effect costs: GPU time per sample relative to the plain scene (pinhole, box
/// filter, the scene's lights, the bench's depth), each a render of its own in this run. The
/// plain scene is timed first and last, so the table shows the run-to-run spread too.
pub fn effects(context: &GpuContext, scene: &scene::Scene, settings: &RenderSettings) -> Result<(), LabError> {
    let settings = RenderSettings { spp: 16, ..settings.clone() };
    let (width, height) = (settings.width, settings.height);
    println!("effect cost ({width}x{height}, {} spp each, time after the first pass):", settings.spp);
    println!("  | effect | ns per sample | relative to plain |");
    println!("  |---|---:|---:|");
    let mut plain_time = None;
    for variant in effects::bench_variants(scene, width, height, settings.max_depth) {
        let run = RenderSettings { max_depth: variant.max_depth, ..settings.clone() };
        let out = render::render(&variant.data, &run, Device::Gpu, Some(context), |_| {})?;
        let per_sample = effects::seconds_per_sample(&out);
        let plain = *plain_time.get_or_insert(per_sample);
        println!("  | {} | {:.0} | {:.2}x |", variant.name, per_sample * 1e9, per_sample / plain);
    }
    unused_effects(context, scene, settings.max_depth)
}

/// What the effects a scene does not use cost it: its batches on pipelines specialized for it
/// against pipelines with every effect compiled in and every stage dispatched, alternated (the
/// same paths, bit for bit: `plain_scenes_render_bit_identically_with_every_effect_compiled_in`).
/// At 256x256 and 16 spp, one batch of 2^20 paths, whatever the bench's image size.
pub fn unused_effects(context: &GpuContext, scene: &scene::Scene, max_depth: u32) -> Result<(), LabError> {
    use crate::device_data::features::Features;
    use render::wavefront::Wavefront;
    const ROUNDS: usize = 9;
    let (size, spp) = (256, 16);
    let data = &SceneData::new(scene, size, size);
    let pixels = size * size;
    let pass = crate::device_data::layouts::PassParams {
        width: size,
        height: size,
        max_depth,
        seed: 1,
        samples_per_pixel: spp,
        pixel_count: pixels,
        path_count: pixels * spp,
        ..Default::default()
    };
    let wavefront = |features| Wavefront::with_features(context, data, features, &ShaderFiles::Embedded, pixels, pass.path_count, render::wavefront::Integrator::Wavefront);
    let (mut specialized, mut everything) = (wavefront(Features::of(data))?, wavefront(Features::ALL)?);
    let time = |w: &mut Wavefront| -> Result<f64, LabError> {
        let start = Instant::now();
        w.submit_batch(context, &pass).and_then(|()| context.wait())?;
        Ok(start.elapsed().as_secs_f64())
    };
    // Each once untimed: lavapipe compiles a pipeline's code at its first dispatch.
    time(&mut specialized)?;
    time(&mut everything)?;
    let mut ratios = Vec::new();
    for _ in 0..ROUNDS {
        ratios.push(time(&mut everything)? / time(&mut specialized)?);
    }
    let ratio = spread(&ratios);
    println!(
        "the plain scene on pipelines with every effect compiled in and dispatched ({size}x{size}, {spp} spp, {ROUNDS} rounds, alternated): {:.3}x the time of its specialized pipelines (median; {:.3}x to {:.3}x)",
        ratio.median,
        ratio.low,
        ratio.high
    );
    Ok(())
}

/// What adaptive sampling buys, counting its own overhead (the film read back and judged after
/// every pass): uniform renders at a ladder of sample counts and confidence renders at a ladder
/// of targets, each one's RMSE against a high-sample reference (the reference's own variance
/// subtracted), and from the uniform curve (log-log interpolated) the uniform RMSE at each
/// adaptive render's time and the uniform time at its RMSE. Times exclude the device setup
/// (pipelines). Every render integrates the pixel's square (a box filter), as whitted and kajiya
/// do.
pub fn adaptive(context: &GpuContext, scene: &Path) -> Result<(), LabError> {
    use render::adaptive::{AdaptiveMode, AdaptiveSettings};
    if !scene.exists() {
        println!("adaptive sampling: {} not found (run the bench from the repository), skipped", scene.display());
        return Ok(());
    }
    // The independent sampler: the reference's variance (subtracted from each error) and the
    // intervals adaptive sampling judges by both assume independent samples.
    let overrides = Settings { film: FilmSettings { width: Some(96), height: Some(72), sampler: Some(SamplerKind::Independent), filter: Some(crate::device_data::filters::FilterKind::Box), ..Default::default() }, adaptive: AdaptiveSettingsFile { mode: Some(AdaptiveMode::Off), ..Default::default() }, ..Default::default() };
    let job = Job::prepare(Some(scene), &overrides)?;
    let base = job.settings.clone();
    let run = |settings: &RenderSettings| render::render(&job.data, settings, Device::Gpu, Some(context), |_| {});
    let reference_spp = 2048;
    let reference = run(&RenderSettings { spp: reference_spp, seed: 99, ..base.clone() })?;
    // RMSE, and the relative RMSE sqrt(mean(e^2 / (ref^2 + 0.01^2))) that weighs dark pixels as
    // the eye (and a relative target) does; each squared error less the reference's variance.
    let errors = |film: &[crate::device_data::layouts::FilmPixel]| {
        let (mut sum, mut relative) = (0.0f64, 0.0f64);
        for (p, r) in film.iter().zip(&reference.film) {
            for c in 0..3 {
                let reference_variance = r.m2[c] as f64 / (r.sample_count as f64 * (r.sample_count as f64 - 1.0));
                let e2 = (p.mean[c] as f64 - r.mean[c] as f64).powi(2) - reference_variance;
                sum += e2;
                relative += e2 / ((r.mean[c] as f64).powi(2) + 1e-4);
            }
        }
        let n = (3 * film.len()) as f64;
        ((sum / n).max(0.0).sqrt(), (relative / n).max(0.0).sqrt())
    };
    // Without the device setup; paths over pixels (whitted's corners are shared).
    let seconds = |r: &RenderOutput| (r.elapsed - r.setup).as_secs_f64();
    let mean_spp = |r: &RenderOutput| r.rays.camera as f64 / r.film.len() as f64;
    // (spp, seconds, RMSE, relative RMSE) of each uniform render.
    let mut uniform: Vec<[f64; 4]> = Vec::new();
    for spp in [16, 32, 64, 128, 256, 512] {
        let r = run(&RenderSettings { spp, ..base.clone() })?;
        let (e, relative) = errors(&r.film);
        uniform.push([spp as f64, seconds(&r), e, relative]);
    }
    // Log-log interpolation along the uniform curve: column `to` where column `from` is x.
    let along = |x: f64, from: usize, to: usize| crate::lab::report::interpolate(&uniform.iter().map(|u| (u[from], u[to])).collect::<Vec<_>>(), x);
    println!(
        "adaptive sampling ({} at {}x{}, depth {}, independent sampler; errors against {reference_spp} spp, its own variance subtracted; time after the device setup):",
        scene.display(),
        base.width,
        base.height,
        base.max_depth
    );
    println!("  | render | spp (mean) | seconds | RMSE | uniform RMSE in this time | uniform time to this RMSE | relative RMSE | uniform time to this relative RMSE |");
    println!("  |---|---:|---:|---:|---:|---:|---:|---:|");
    for u in &uniform {
        println!("  | uniform {} spp | {} | {:.2} | {:.5} | | | {:.4} | |", u[0], u[0], u[1], u[2], u[3]);
    }
    let beyond = || "beyond the ladder".to_string();
    let equal_time = |x: f64, column: usize, t: f64| along(x, column, 1).map_or_else(beyond, |u| format!("{u:.2} s ({:.2}x)", u / t));
    let equal_error = |t: f64, e: f64| along(t, 1, 2).map_or_else(beyond, |u| format!("{u:.5} ({:.2}x)", u / e));
    let modes: [(AdaptiveMode, &[f64]); 6] = [
        (AdaptiveMode::Confidence, &[0.4, 0.2, 0.1]),
        (AdaptiveMode::Rmse, &[0.2, 0.1, 0.05]),
        (AdaptiveMode::Halves, &[0.1, 0.05]),
        // The contrast and whitted modes have thresholds, not a target (Mitchell's).
        (AdaptiveMode::Contrast, &[0.0]),
        (AdaptiveMode::Whitted, &[0.0]),
        (AdaptiveMode::Kajiya, &[0.4, 0.2, 0.1]),
    ];
    for (mode, target) in modes.iter().flat_map(|(m, targets)| targets.iter().map(move |&t| (*m, t))) {
        let adaptive = AdaptiveSettings { mode, target_error: if target > 0.0 { target } else { job.settings.adaptive.target_error }, ..job.settings.adaptive };
        let r = run(&RenderSettings { spp: 1024, adaptive, ..base.clone() })?;
        let (t, (e, relative)) = (seconds(&r), errors(&r.film));
        let name = match mode {
            AdaptiveMode::Contrast => "contrast, Mitchell's thresholds".to_string(),
            AdaptiveMode::Whitted => format!("whitted, Mitchell's thresholds, depth {}, {} paths a corner", adaptive.split_depth, adaptive.min_spp),
            _ => format!("{}, target {target}", format!("{mode:?}").to_lowercase()),
        };
        println!(
            "  | {name} | {:.1} | {t:.2} | {e:.5} | {} | {} | {relative:.4} | {} |",
            mean_spp(&r),
            equal_error(t, e),
            equal_time(e, 2, t),
            equal_time(relative, 3, t)
        );
    }
    Ok(())
}

/// A floor lit by `quads` small emitting squares (two triangle lights each) in a grid above it,
/// of powers from 1 to 1000 (a fixed spread), seen from above: where light selection matters.
pub fn many_lights_scene(quads: u32) -> scene::Scene {
    use glam::Vec3;
    let side = (quads as f32).sqrt().ceil() as u32;
    let square = |centre: Vec3, half: f32, material: u32, down: bool| {
        let (u, v) = if down { (Vec3::Y * half, Vec3::X * half) } else { (Vec3::X * half, Vec3::Y * half) };
        let corners = [centre - u - v, centre + u - v, centre + u + v, centre - u + v];
        let n = u.cross(v).normalize();
        let triangle = |a: usize, b: usize, c: usize| scene::Triangle { positions: [corners[a], corners[b], corners[c]], normals: [n; 3], uvs: Default::default(), material, motion: Vec::new(), tangents: None, colors: None, second_uvs: None };
        [triangle(0, 1, 2), triangle(0, 2, 3)]
    };
    let mut triangles = square(Vec3::ZERO, 1.0, 0, false).to_vec();
    let mut materials = vec![scene::Material { base_color: Vec3::splat(0.7), ..Default::default() }];
    for i in 0..quads {
        let (x, y) = ((i % side) as f32 + 0.5, (i / side) as f32 + 0.5);
        let centre = Vec3::new(2.0 * x / side as f32 - 1.0, 2.0 * y / side as f32 - 1.0, 0.5);
        // Powers spread over three decades, in a scrambled order (a golden-ratio sequence).
        let power = 1000f32.powf((i as f32 * 0.618_034).fract());
        materials.push(scene::Material { base_color: Vec3::ZERO, emission: Vec3::splat(power / quads as f32), ..Default::default() });
        triangles.extend(square(centre, 0.3 / side as f32, i + 1, true));
    }
    scene::Scene {
        name: format!("{} lights", 2 * quads),
        triangles,
        materials,
        textures: vec![],
        lights: vec![],
        camera: scene::Camera::look_at("above", Vec3::new(0.0, 0.0, 2.5), Vec3::ZERO, Vec3::Y, 0.9),
        environment: Vec3::ZERO,
        environment_map: None,
    }
}

/// Light selection by power through the CDF (a binary search, O(log n)) against the alias table
/// (O(1)): GPU time per sample of `many_lights_scene` at three light counts, the two alternated
/// over `rounds` renders each, and the CPU reference's once each.
pub fn lights(context: &GpuContext, rounds: u32) -> Result<(), LabError> {
    use crate::device_data::scene_data::LightSelection;
    let run = RenderSettings { width: 128, height: 128, spp: 16, max_depth: 3, profile_stages: true, ..Default::default() };
    println!("light selection ({}x{}, {} spp, depth {}; GPU time per sample, {rounds} rounds alternated; the bench's --width and --spp do not apply):", run.width, run.height, run.spp, run.max_depth);
    for quads in [8u32, 512, 32768] {
        let scene = many_lights_scene(quads);
        let data = |selection| {
            let mut data = SceneData::new(&scene, run.width, run.height);
            data.choose(|c| c.light_selection = selection);
            data
        };
        let (cdf, alias) = (data(LightSelection::PowerCdf), data(LightSelection::Power));
        let time = |data: &SceneData, device| -> Result<f64, LabError> {
            let gpu = (device == Device::Gpu).then_some(context);
            Ok(effects::seconds_per_sample(&render::render(data, &run, device, gpu, |_| {})?))
        };
        time(&cdf, Device::Gpu)?;
        time(&alias, Device::Gpu)?;
        let (mut ratios, mut cdf_times, mut alias_times) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..rounds.max(1) {
            let (c, a) = (time(&cdf, Device::Gpu)?, time(&alias, Device::Gpu)?);
            cdf_times.push(c);
            alias_times.push(a);
            ratios.push(a / c);
        }
        let (c, a, r) = (spread(&cdf_times), spread(&alias_times), spread(&ratios));
        let (cpu_cdf, cpu_alias) = (time(&cdf, Device::Cpu)?, time(&alias, Device::Cpu)?);
        println!(
            "  {:6} lights: gpu cdf {:.0} ns, alias {:.0} ns per sample (medians): alias/cdf {:.3}x ({:.3}x to {:.3}x); cpu cdf {:.0} ns, alias {:.0} ns ({:.3}x)",
            2 * quads,
            c.median * 1e9,
            a.median * 1e9,
            r.median,
            r.low,
            r.high,
            cpu_cdf * 1e9,
            cpu_alias * 1e9,
            cpu_alias / cpu_cdf
        );
    }
    Ok(())
}
