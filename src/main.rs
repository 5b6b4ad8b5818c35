//! The `strata` command: parses its arguments (`strata::cli`) and runs the subcommand, with
//! progress bars and messages on stderr.

use clap::Parser;
use strata::cli::*;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;
use strata::gpu::shader::ShaderFiles;
use strata::lab::bench;
use strata::gpu::GpuContext;
use strata::image::{write_exr_layers, write_png};
use strata::lab::pictures;
use strata::device_data::sampler_data::SamplerKind;
use strata::device_data::scene_data::SceneData;
use strata::render::job::Job;
use strata::render::adaptive::{AdaptiveMode, StatisticsLayer};
use strata::render::{self, Device, RenderOutput, RenderSettings};
use strata::scene::{self, LoadedScene};

/// What ends a command: any of the library's errors, or the command's own message.
type Failure = Box<dyn std::error::Error>;

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(args) => run_render(*args),
        Command::Report(args) => run_report(args),
        Command::Bench(args) => run_bench(args),
        Command::ValidateShaders => validate_shaders(),
        Command::Merge(args) => run_merge(args),
        Command::Samples(args) => run_samples(args),
        Command::Gallery(args) => {
            let sheet = pictures::gallery(args.tile as usize);
            sheet.write_png(&args.output).map_err(Failure::from).map(|()| eprintln!("wrote {}", args.output.display()))
        }
    };
    match result {
        Ok(()) if STOP.load(Ordering::Relaxed) => ExitCode::from(INTERRUPTED),
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn load_scene(path: Option<&Path>, camera: Option<&str>) -> Result<LoadedScene, Failure> {
    let loaded = match path {
        Some(p) => scene::load(p, camera, None),
        None => scene::load_default(camera),
    }
    ?;
    for w in &loaded.warnings {
        eprintln!("warning: {}: {w}", path.map_or("scenes/cornell-box.gltf".into(), |p| p.display().to_string()));
    }
    Ok(loaded)
}

fn gpu_context(device: Device) -> Result<Option<GpuContext>, Failure> {
    match device {
        Device::Gpu => Ok(Some(GpuContext::new()?)),
        Device::Cpu => Ok(None),
    }
}

fn run_render(args: RenderArgs) -> Result<(), Failure> {
    let start = Instant::now();
    let stop = interruptible();
    let shaders = match (&args.shaders, args.watch) {
        (Some(dir), _) => Some(dir.clone()),
        (None, true) => Some(source_shader_folder().ok_or("--watch reads the shaders from disk and found no shaders/ folder here: give --shaders DIR")?),
        (None, false) => None,
    };
    if let Some(dir) = &shaders
        && !dir.join("wavefront").is_dir()
    {
        return Err(format!("{}: not a shader folder (it has no wavefront/ inside)", dir.display()).into());
    }
    if args.watch {
        return run_watch(args, shaders.unwrap_or_default(), stop);
    }
    let mut flags = args.settings.clone();
    flags.film.spp = flags.film.spp.or(args.samples_to);
    let mut job = Job::prepare(args.scene.as_deref(), &flags)?;
    if let Some(dir) = shaders {
        job.settings.shaders = ShaderFiles::Directory(dir);
    }
    job.settings.range = match &args.part {
        Some(part) => {
            let parsed = part.split_once('/').and_then(|(i, n)| Some((i.trim().parse::<u32>().ok()?, n.trim().parse::<u32>().ok()?)));
            match parsed {
                Some((index, count)) if index < count && count <= job.settings.spp => Some(render::part::share(index, count, job.settings.spp)),
                _ => return Err(format!("--part takes I/N with 0 <= I < N <= spp ({}), not {part:?}", job.settings.spp).into()),
            }
        }
        None => args.samples_from.zip(args.samples_to).map(|(a, b)| [a, b]),
    };
    let checkpoint_every = args.checkpoint_every.map(std::time::Duration::from_secs_f64);
    let source = job.scene_path.as_ref().map_or("scenes/cornell-box.gltf".into(), |p| p.display().to_string());
    for w in &job.warnings {
        eprintln!("warning: {source}: {w}");
    }
    for n in &job.notes {
        eprintln!("note: {n}");
    }
    if job.settings.adaptive.mode.refines() && job.data.choices().filter != strata::device_data::filters::FilterKind::Box {
        let mode = format!("{:?}", job.settings.adaptive.mode).to_lowercase();
        eprintln!("note: the {mode} mode integrates each pixel's square (a box); the {} filter does not apply", job.data.choices().filter.name());
    }
    let settings = &job.settings;
    let output = args.output.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}.exr", scene_file_stem(args.scene.as_deref(), &job))));
    let png_path = output.with_extension("png");
    let context = gpu_context(args.device)?;
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(settings.spp as u64) };
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} spp  pass {msg}  ETA {eta}")
            .expect("progress template is valid"),
    );
    let pixels = (settings.width * settings.height) as f64;
    // Pass by pass, so Ctrl-C stops between passes with the image kept.
    let mut renderer = render::Renderer::new(&job.data, settings, args.device, context.as_ref())?;
    let device_name = context.as_ref().map_or("cpu".to_string(), |c| format!("gpu {}", c.adapter_info.name));
    let provenance = render::part::provenance(&job, settings, &device_name);
    if let Some(path) = &args.resume {
        let (spp, note) = render::checkpoint::resume(&mut renderer, &provenance, path)?;
        if let Some(note) = note {
            eprintln!("note: {note}");
        }
        eprintln!("resuming {} at {spp} samples per pixel", path.display());
    }
    let keeps_parts = args.checkpoint_every.is_some() || settings.range.is_some();
    let checkpoints = render::checkpoint::Checkpoints {
        path: output.with_extension("strata"),
        every: checkpoint_every,
        at_end: keeps_parts,
    };
    let (result, regions) = render::checkpoint::run(renderer, &provenance, Some(&checkpoints), stop, |p| show_progress(&bar, p))?;
    bar.finish_and_clear();
    write_outputs(&result, settings, &args.layers, &output, &png_path)?;
    if args.maps {
        for note in write_maps(&result, settings, regions.as_deref(), &output)? {
            eprintln!("{note}");
        }
    }
    let samples = match settings.adaptive.mode {
        AdaptiveMode::Off => format!("{} spp", result.spp),
        // Whitted's corners are shared: paths over pixels, not the pixels' counts summed.
        _ => format!("{:.1} spp on average, at most {}", result.rays.camera as f64 / pixels, result.spp),
    };
    let filter = if settings.adaptive.mode.refines() { "pixel-square box" } else { job.data.choices().filter.name() };
    if stop.load(Ordering::Relaxed) {
        eprintln!("interrupted: the image holds what was rendered");
    }
    if keeps_parts {
        eprintln!("wrote {} (the film with its statistics: for --resume and strata merge)", checkpoints.path.display());
    }
    let tiles = if result.tiles > 1 { format!(" over {} film tiles", result.tiles) } else { String::new() };
    let peak = render::host_memory::peak().map_or(String::new(), |bytes| format!(", peak memory {:.2} GiB", bytes as f64 / (1u64 << 30) as f64));
    eprintln!(
        "wrote {} and {} ({}x{}, {samples}, {} sampler, {} filter, in {} passes{tiles} on {}) in {:.2} s{peak}",
        output.display(),
        png_path.display(),
        result.width,
        result.height,
        job.data.choices().sampler.kind.name(),
        filter,
        result.passes,
        result.device_name,
        start.elapsed().as_secs_f64()
    );
    for warning in &result.warnings {
        eprintln!("warning: {warning}");
    }
    if result.dropped_samples > 0 {
        eprintln!(
            "warning: {} samples were NaN, infinite or above 2^62 and were left out of the image",
            result.dropped_samples
        );
    }
    Ok(())
}

/// Set by Ctrl-C (or SIGTERM): the render stops after its pass and writes what it has. A second
/// one exits at once.
static STOP: AtomicBool = AtomicBool::new(false);
/// The exit status of a render that was interrupted (and wrote its image): 128 + SIGINT.
const INTERRUPTED: u8 = 130;

fn interruptible() -> &'static AtomicBool {
    let installed = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::Relaxed) {
            std::process::exit(INTERRUPTED as i32);
        }
        eprintln!("\nstopping after this pass (Ctrl-C again to quit at once)");
    });
    if let Err(e) = installed {
        eprintln!("warning: Ctrl-C will not write the image: {e}");
    }
    &STOP
}

/// The shaders of a checkout: ./shaders, else the source tree this binary was built from.
fn source_shader_folder() -> Option<PathBuf> {
    [PathBuf::from("shaders"), Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders")].into_iter().find(|d| d.join("wavefront").is_dir())
}

fn show_progress(bar: &ProgressBar, p: &render::Progress) {
    bar.set_position(p.spp as u64);
    match p.convergence {
        Some(c) if c.worst > 0.0 => bar.set_message(format!("{}  {:.1}% of pixels converged, worst at {:.2}x the target", p.passes, 100.0 * c.converged, c.worst)),
        Some(c) => bar.set_message(format!("{}  {:.1}% of pixels converged", p.passes, 100.0 * c.converged)),
        None => {
            let rate = p.spp as f64 * p.pixels as f64 / p.elapsed.as_secs_f64().max(1e-9);
            bar.set_message(format!("{}  {:.2} M samples/s", p.passes, rate / 1e6));
        }
    }
}

/// A line above the progress bar, or on stderr where there is no bar (--quiet, or not a terminal).
fn say(bar: &ProgressBar, line: String) {
    if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) }
}

fn run_watch(args: RenderArgs, shaders: PathBuf, stop: &AtomicBool) -> Result<(), Failure> {
    use strata::watch::{WatchEvent, WatchSettings, run};
    let output = args.output.clone().unwrap_or_else(|| {
        let stem = args.scene.as_deref().and_then(|p| p.file_stem()).map_or("cornell-box".into(), |s| s.to_string_lossy().into_owned());
        PathBuf::from("out").join(format!("{stem}.exr"))
    });
    let write_every = std::time::Duration::from_secs_f64(args.write_every); // Rule::Seconds holds it
    let settings = WatchSettings {
        scene: args.scene.clone(),
        flags: args.settings.clone(),
        shaders: shaders.clone(),
        device: args.device,
        png: output.with_extension("png"),
        exr: output,
        write_every,
    };
    if let Some(folder) = settings.exr.parent().filter(|f| !f.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).map_err(|e| format!("{}: {e}", folder.display()))?;
    }
    let context = gpu_context(args.device)?;
    let bar = if args.quiet { ProgressBar::hidden() } else { ProgressBar::new(0) };
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} spp  pass {msg}").expect("progress template is valid"));
    eprintln!("watching {} (and the scene's files); writing {} and {} every {} s; Ctrl-C writes them and stops", shaders.display(), settings.exr.display(), settings.png.display(), args.write_every);
    let result = run(&settings, context.as_ref(), stop, |event| match event {
        WatchEvent::Pass(p) => {
            bar.set_length(p.target_spp as u64);
            show_progress(&bar, &p);
        }
        WatchEvent::ShadersReloaded { pipelines, took, files } => {
            say(&bar, format!("reloaded {pipelines} pipelines in {} ms ({})", took.as_millis(), files.join(", ")));
        }
        WatchEvent::SceneReloaded { took } => say(&bar, format!("reloaded the scene in {} ms", took.as_millis())),
        WatchEvent::ReloadFailed(e) => say(&bar, format!("error: {e}\n  (the previous version keeps rendering; fix the file to go on)")),
        WatchEvent::Note(n) => say(&bar, format!("note: {n}")),
        WatchEvent::Wrote { .. } => {}
    })
    ?;
    bar.finish_and_clear();
    eprintln!("wrote {} and {} ({} spp)", settings.exr.display(), settings.png.display(), result.spp);
    Ok(())
}

fn run_merge(args: MergeArgs) -> Result<(), Failure> {
    use strata::render::part::{Part, merge};
    let mut parts = Vec::new();
    for path in &args.parts {
        let (part, note) = Part::read_noting(path)?;
        if let Some(note) = note {
            eprintln!("note: {note}");
        }
        parts.push((path.clone(), part));
    }
    let merged = merge(&parts)?;
    let h = &merged.header;
    let image = strata::device_data::film::film_image(h.width, h.height, &merged.film);
    let attributes = strata::device_data::film::film_attributes(&merged.film, Some([h.first_sample, h.end_sample]));
    write_exr_layers(&args.output, &image, &[], &attributes)?;
    write_png(&args.output.with_extension("png"), &image)?;
    let part_path = args.output.with_extension("strata");
    merged.write(&part_path)?;
    let taken: u64 = merged.film.iter().map(|p| p.sample_count as u64).sum();
    eprintln!(
        "merged {} parts (samples {}..{}, {:.1} spp) into {}, {} and {}",
        parts.len(),
        h.first_sample,
        h.end_sample,
        taken as f64 / merged.film.len().max(1) as f64,
        args.output.display(),
        args.output.with_extension("png").display(),
        part_path.display()
    );
    Ok(())
}

/// The default output's name: the settings file's stem when one was given, else the scene's.
fn scene_file_stem(argument: Option<&Path>, job: &Job) -> String {
    argument.and_then(|p| p.file_stem()).map_or(job.scene.name.clone(), |s| s.to_string_lossy().into_owned())
}

fn write_outputs(result: &RenderOutput, settings: &RenderSettings, layers: &[StatisticsLayer], exr: &Path, png: &Path) -> Result<(), Failure> {
    let image = strata::device_data::film::film_image(result.width, result.height, &result.film);
    let extra = render::adaptive::statistics_layers(&result.film, settings.adaptive.confidence, layers);
    let samples = settings.range.map(|[first, _]| [first, first + result.spp]);
    write_exr_layers(exr, &image, &extra, &strata::device_data::film::film_attributes(&result.film, samples))?;
    Ok(write_png(png, &image)?)
}

/// Heat maps beside the image: samples per pixel on a log scale, and the estimated error from 0
/// to twice the target; what each colour means, as notes.
fn write_maps(result: &RenderOutput, settings: &RenderSettings, regions: Option<&[render::region::Region]>, exr: &Path) -> Result<Vec<String>, Failure> {
    use strata::image::plot::heat_map;
    let (w, h) = (result.width as usize, result.height as usize);
    let spp: Vec<f64> = result.film.iter().map(|p| p.sample_count as f64).collect();
    let (lo, hi) = spp.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    let spp_path = exr.with_extension("spp.png");
    heat_map(&spp, w, h, lo.max(1.0), hi.max(1.0), true).write_png(&spp_path)?;
    let mut table = render::confidence::IntervalTable::new(settings.adaptive.confidence);
    let target = settings.adaptive.target_error;
    let error: Vec<f64> = result.film.iter().map(|p| render::adaptive::relative_error(p, &mut table)).collect();
    let error_path = exr.with_extension("error.png");
    heat_map(&error, w, h, 0.0, 2.0 * target, false).write_png(&error_path)?;
    let mut notes = Vec::new();
    if let Some(regions) = regions {
        let scale = (4096 / w.max(h) as u32).clamp(1, 16);
        let bytes = render::region::draw_regions(&result.film, result.width, result.height, regions, scale);
        let split_path = exr.with_extension("split.png");
        strata::image::write_png_bytes(&split_path, result.width * scale, result.height * scale, &bytes)?;
        let what = if settings.adaptive.mode == AdaptiveMode::Whitted { "squares" } else { "k-d tree leaves" };
        notes.push(format!("wrote {}: the image {scale} times larger, with the {what} of every pixel outlined ({} in all)", split_path.display(), regions.len()));
    }
    Ok(notes.into_iter().chain([
        format!("wrote {}: samples per pixel, {lo} (dark blue) to {hi} (yellow) on a log scale", spp_path.display()),
        format!(
            "wrote {}: the {}% interval's half-width relative to the mean, 0 (dark blue) to {} (yellow, twice the target), grey below two samples",
            error_path.display(),
            100.0 * settings.adaptive.confidence,
            2.0 * target
        ),
    ]).collect())
}

fn run_report(args: ReportArgs) -> Result<(), Failure> {
    use strata::lab::report::ReportSettings;
    let samplers = if args.samplers.is_empty() { vec![SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol] } else { args.samplers };
    let settings = ReportSettings {
        scenes: args.scenes,
        output: args.output,
        width: args.width,
        height: args.height,
        max_spp: args.max_spp,
        budget: args.budget.map(std::time::Duration::from_secs_f64),
        devices: args.devices,
        integrators: args.integrators,
        samplers,
        modes: args.modes.unwrap_or(vec![AdaptiveMode::Confidence, AdaptiveMode::Contrast, AdaptiveMode::Halves, AdaptiveMode::Rmse, AdaptiveMode::Whitted, AdaptiveMode::Kajiya]),
        reference_spp: args.reference_spp,
        effect_spp: args.effect_spp,
    };
    let context = if settings.devices.contains(&Device::Gpu) { Some(GpuContext::new()?) } else { None };
    for path in strata::lab::report::run(&settings, context.as_ref())? {
        eprintln!("wrote {}", path.display());
    }
    Ok(())
}

fn run_bench(args: BenchArgs) -> Result<(), Failure> {
    let start = Instant::now();
    let loaded = load_scene(args.scene.as_deref(), None)?;
    let settings = RenderSettings { width: args.width, height: args.height, max_depth: args.max_depth, spp: args.spp, ..Default::default() };
    let data = SceneData::new(&loaded.scene, settings.width, settings.height);
    let context = GpuContext::new()?;
    let setup = start.elapsed();
    let part = |p: BenchPart| args.only.is_none_or(|only| only == p);
    if part(BenchPart::Throughput) {
        bench::throughput(&context, &loaded.scene.name, &data, &settings, args.cpu_spp, setup)?;
    }
    if part(BenchPart::Samplers) {
        bench::samplers(&context, &settings)?;
    }
    if part(BenchPart::Effects) {
        bench::effects(&context, &loaded.scene, &settings)?;
    }
    if part(BenchPart::Adaptive) {
        bench::adaptive(&context, &args.adaptive_scene)?;
    }
    if part(BenchPart::Stages) {
        bench::stages(&context, &data, &settings, args.compare_shaders.as_deref(), args.rounds)?;
    }
    if part(BenchPart::Embree) {
        bench::embree(&context, &data, &settings)?;
    }
    if part(BenchPart::Scaling) {
        bench::scaling(&context, &loaded.scene, &settings)?;
    }
    if part(BenchPart::Memory) {
        bench::memory(&context, &settings)?;
    }
    if part(BenchPart::Bvh) {
        bench::bvh(&context, &loaded.scene, &settings)?;
    }
    if part(BenchPart::Lights) {
        bench::lights(&context, args.rounds)?;
    }
    match (&args.peer_python, args.only) {
        (Some(python), _) if part(BenchPart::Peer) => bench::peer(&context, &loaded.scene, &settings, python)?,
        (None, Some(BenchPart::Peer)) => return Err("the peer part needs --peer-python PYTHON (`cargo xtask bench --peer mitsuba` sets one up)".into()),
        _ => {}
    }
    Ok(())
}

fn run_samples(args: SamplesArgs) -> Result<(), Failure> {
    if args.count == 0 || args.size < 16 {
        return Err("--count must be at least 1 and --size at least 16".into());
    }
    let canvas = match (args.sampler, args.warp) {
        (Some(kind), _) if args.spectrum => {
            println!("{}: periodogram of {} points, averaged over 64 pixels", kind.name(), args.count);
            pictures::draw_spectrum(&pictures::periodogram(kind, args.count, 64, 1, 32), args.size as usize)
        }
        (Some(kind), _) => {
            let (points, sampler, note) = pictures::sampler_points(kind, args.count, args.pixel, 1);
            println!("{}: {} points of pixel {}", kind.name(), points.len(), args.pixel);
            if let Some(note) = note {
                println!("{note}");
            }
            if kind == SamplerKind::Poisson {
                println!("minimum toroidal distance {:.4}", sampler.min_distance);
            }
            pictures::draw_points(&points, args.size as usize)
        }
        (None, Some(warp)) => {
            let (canvas, summary) = pictures::draw_warp(warp, args.count, args.size as usize);
            println!("{}: {} stratified inputs{}{}", warp.label(), args.count, if summary.is_empty() { "" } else { "; " }, summary);
            canvas
        }
        (None, None) => return Err("give --sampler NAME or --warp NAME".into()),
    };
    canvas.write_png(&args.output)?;
    eprintln!("wrote {}", args.output.display());
    Ok(())
}

fn validate_shaders() -> Result<(), Failure> {
    use strata::gpu::shader::{ShaderFiles, compose, entry_files};
    let files = ShaderFiles::Embedded;
    let mut failures = 0;
    for entry in entry_files(&files) {
        match compose(&files, &entry).and_then(|c| c.validate().map(|_| c)) {
            Ok(c) => println!("ok    shaders/{entry} ({} files, {} lines)", c.files.len(), c.line_origins.len()),
            Err(e) => {
                failures += 1;
                println!("error {e}");
            }
        }
    }
    if failures > 0 { Err(format!("{failures} shader(s) failed to validate").into()) } else { Ok(()) }
}
