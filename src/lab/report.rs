//! The convergence report: what accuracy costs in time. Each scene rendered with each sampler
//! (and adaptive mode) at a ladder of sample counts, on the GPU and the CPU reference, measured
//! against a high-sample reference that is cached with its provenance; written as a CSV of every
//! figure, a README of tables a reader can act on, and log-log plots.
//!
//! Errors: MSE, relMSE = mean of (x - r)^2 / (r^2 + RELMSE_EPSILON) over pixels and channels, the
//! same with the 0.1% largest pixel errors left out, each less the reference's own variance of
//! its mean (so a reference of finite samples does not put a floor under the curve); relative
//! RMSE is sqrt(relMSE), whose log-log slope against spp is -0.5 for independent samples.

use super::LabError;
use crate::gpu::GpuContext;
use crate::device_data::layouts::FilmPixel;
use crate::image::plot::{Canvas, GREY, WHITE, hue};
use crate::image::RgbImage;
use crate::render::adaptive::{AdaptiveMode, AdaptiveSettings};
use crate::render::job::Job;
use crate::render::settings::{FilmSettings, Settings};
use crate::device_data::sampler_data::SamplerKind;
use crate::render::wavefront::Integrator;
use crate::render::{self, Device, RenderOutput, RenderSettings};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The relMSE denominator's epsilon (as in Rousselle et al.'s relMSE): keeps black pixels from
/// dominating.
pub const RELMSE_EPSILON: f64 = 1e-2;
/// The share of pixel errors the trimmed relMSE leaves out, largest first.
pub const TRIMMED_SHARE: f64 = 0.001;

#[derive(Clone, Debug)]
pub struct ReportSettings {
    /// Scene or settings files; none: the built-in Cornell box.
    pub scenes: Vec<PathBuf>,
    pub output: PathBuf,
    pub width: u32,
    pub height: u32,
    /// The ladder's last rung: 1, 2, 4, ... up to this.
    pub max_spp: u32,
    /// Wall time one configuration's ladder may take; the ladder stops at the first rung past it.
    pub budget: Option<Duration>,
    pub devices: Vec<Device>,
    /// The GPU's integrators: the first takes every configuration, the others the samplers'
    /// uniform ladders (an integrator changes what a sample costs, not what it is: the paths
    /// are the same, bit for bit), so that their times stand side by side.
    pub integrators: Vec<Integrator>,
    pub samplers: Vec<SamplerKind>,
    /// Adaptive modes besides uniform sampling, each with the independent sampler (whose
    /// samples their statistics assume) at a ladder of targets (contrast: of sample counts).
    pub modes: Vec<AdaptiveMode>,
    /// Samples per pixel of the reference (sobol).
    pub reference_spp: u32,
    /// Samples per pixel of each render of the effect-cost table (0: no table).
    pub effect_spp: u32,
}

/// The targets an adaptive mode's ladder climbs (relative errors: the interval's half-width for
/// confidence and kajiya, the image's RMSE for rmse, Cycles' error for halves). Contrast and
/// whitted climb sample counts (whitted's: paths per corner).
fn targets(mode: AdaptiveMode) -> &'static [f64] {
    match mode {
        AdaptiveMode::Confidence | AdaptiveMode::Kajiya => &[0.8, 0.4, 0.2, 0.1, 0.05],
        AdaptiveMode::Rmse => &[0.4, 0.2, 0.1, 0.05, 0.025],
        AdaptiveMode::Halves => &[0.4, 0.2, 0.1, 0.05, 0.025],
        AdaptiveMode::Off | AdaptiveMode::Contrast | AdaptiveMode::Whitted => &[],
    }
}

/// How the renderer was asked to sample: a device (the GPU with an integrator), a sampler, and
/// an adaptive mode at a target (uniform sampling has none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Configuration {
    pub device: Device,
    /// The GPU's integrator; `None` on the CPU.
    pub integrator: Option<Integrator>,
    pub sampler: SamplerKind,
    pub mode: AdaptiveMode,
}

impl Configuration {
    /// `device`'s configuration with the first of `settings`' integrators (on the GPU).
    fn on(device: Device, settings: &ReportSettings, sampler: SamplerKind, mode: AdaptiveMode) -> Configuration {
        let integrator = (device == Device::Gpu).then(|| settings.integrators.first().copied().unwrap_or_default());
        Configuration { device, integrator, sampler, mode }
    }

    /// "gpu sobol", "gpu megakernel sobol", "cpu independent rmse": the wavefront, as the
    /// default on every adapter measured, goes unnamed.
    pub fn label(&self) -> String {
        let device = match (self.device, self.integrator) {
            (Device::Gpu, Some(Integrator::Megakernel)) => "gpu megakernel",
            (Device::Gpu, _) => "gpu",
            (Device::Cpu, _) => "cpu",
        };
        match self.mode {
            AdaptiveMode::Off => format!("{device} {}", self.sampler.name()),
            mode => format!("{device} {} {}", self.sampler.name(), format!("{mode:?}").to_lowercase()),
        }
    }
}

/// The errors of an image against the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Errors {
    pub mse: f64,
    pub relmse: f64,
    pub trimmed_relmse: f64,
}

/// `film` against `reference`: squared errors less the reference's variance of its mean.
pub fn errors(film: &[FilmPixel], reference: &Reference) -> Errors {
    let mut per_pixel = Vec::with_capacity(film.len());
    let (mut mse, mut relmse) = (0.0f64, 0.0f64);
    for (i, p) in film.iter().enumerate() {
        let mut relative = 0.0;
        for c in 0..3 {
            let r = reference.image.pixels[i][c] as f64;
            let e2 = (p.mean[c] as f64 - r).powi(2) - reference.variance[c][i] as f64;
            mse += e2;
            relative += e2 / (r * r + RELMSE_EPSILON);
        }
        relmse += relative;
        per_pixel.push(relative / 3.0);
    }
    let n = (3 * film.len()) as f64;
    per_pixel.sort_by(|a, b| a.total_cmp(b));
    let kept = film.len() - (film.len() as f64 * TRIMMED_SHARE).floor() as usize;
    let trimmed = per_pixel[..kept].iter().sum::<f64>() / kept as f64;
    Errors { mse: (mse / n).max(0.0), relmse: (relmse / n).max(0.0), trimmed_relmse: trimmed.max(0.0) }
}

/// The least-squares slope of log y against log x.
pub fn log_log_slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().filter(|(x, y)| *x > 0.0 && *y > 0.0).map(|(x, y)| (x.ln(), y.ln())).collect();
    let n = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / n, logs.iter().map(|p| p.1).sum::<f64>() / n);
    let sxy: f64 = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// A reference image with the variance of each pixel's mean, per channel.
pub struct Reference {
    pub image: RgbImage,
    pub variance: [Vec<f32>; 3],
    /// Where it came from: matched in full before a cached reference is used.
    pub provenance: String,
    pub cached: bool,
}

impl Reference {
    /// A render as a reference: its means, and the variance of each mean (`variance` layers).
    pub fn from_render(out: &RenderOutput, provenance: String) -> Reference {
        let image = crate::device_data::film::film_image(out.width, out.height, &out.film);
        let layers = render::adaptive::statistics_layers(&out.film, 0.95, &[render::adaptive::StatisticsLayer::Variance]);
        let [r, g, b]: [crate::image::Channel; 3] = layers.try_into().unwrap_or_else(|_| unreachable!("three variance channels"));
        Reference { image, variance: [r.values, g.values, b.values], provenance, cached: false }
    }
}

/// The relative variance of one sample: the mean over pixels and channels of each pixel's
/// sample variance over (its mean^2 + RELMSE_EPSILON). With independent samples, the relMSE
/// after n samples per pixel is this over n, so it needs no reference.
pub fn relative_variance(film: &[FilmPixel]) -> f64 {
    let terms = film.iter().filter(|p| p.sample_count > 1).flat_map(|p| {
        (0..3).map(move |c| p.m2[c] as f64 / (p.sample_count as f64 - 1.0) / ((p.mean[c] as f64).powi(2) + RELMSE_EPSILON))
    });
    let (sum, n) = terms.fold((0.0, 0usize), |(sum, n), t| (sum + t, n + 1));
    sum / n.max(1) as f64
}

/// What one effect costs on one device: time and relative variance per sample, with the effect
/// and without.
#[derive(Clone, Debug)]
pub struct EffectCost {
    pub scene: String,
    pub device: Device,
    pub adapter: String,
    pub effect: String,
    pub spp: u32,
    /// Seconds per sample (`effects::seconds_per_sample`), with and without.
    pub seconds: [f64; 2],
    /// `relative_variance`, with and without.
    pub variance: [f64; 2],
}

impl EffectCost {
    pub fn time_ratio(&self) -> f64 {
        self.seconds[0] / self.seconds[1]
    }

    pub fn variance_ratio(&self) -> f64 {
        self.variance[0] / self.variance[1]
    }

    /// How much longer the same relMSE takes with the effect: time over efficiency.
    pub fn equal_error_ratio(&self) -> f64 {
        self.time_ratio() * self.variance_ratio()
    }
}

/// The effect-cost table of one scene on one device: each variant of
/// `effects::effect_comparisons` rendered (twice for its time), with the independent sampler (`SceneData`'s default, whose samples
/// `relative_variance` assumes), a pinhole and the box filter unless the effect is the lens.
fn effect_costs(
    job: &Job,
    (variants, comparisons): &(Vec<crate::lab::effects::Variant>, Vec<crate::lab::effects::Comparison>),
    scene: &str,
    device: Device,
    settings: &ReportSettings,
    context: Option<&GpuContext>,
) -> Result<Vec<EffectCost>, LabError> {
    let gpu = if device == Device::Gpu { context } else { None };
    let mut measured = Vec::new();
    for variant in variants {
        let run = RenderSettings {
            spp: settings.effect_spp,
            max_depth: variant.max_depth,
            adaptive: AdaptiveSettings::default(),
            profile_stages: gpu.is_some_and(|c| c.has_timestamps()),
            ..job.settings.clone()
        };
        // Timed twice, the faster kept: one render is a few hundred milliseconds, which anything
        // else the machine does can stretch.
        let out = render::render(&variant.data, &run, device, gpu, |_| {})?;
        let again = render::render(&variant.data, &run, device, gpu, |_| {})?;
        let seconds = crate::lab::effects::seconds_per_sample(&out).min(crate::lab::effects::seconds_per_sample(&again));
        measured.push((seconds, relative_variance(&out.film), out.device_name));
    }
    Ok(comparisons
        .iter()
        .map(|c| EffectCost {
            scene: scene.into(),
            device,
            adapter: measured[c.with].2.clone(),
            effect: c.effect.clone(),
            spp: settings.effect_spp,
            seconds: [measured[c.with].0, measured[c.without].0],
            variance: [measured[c.with].1, measured[c.without].1],
        })
        .collect())
}

pub const EFFECT_CSV_COLUMNS: &[&str] =
    &["scene", "device", "adapter", "effect", "spp", "seconds_per_sample_with", "seconds_per_sample_without", "relative_variance_with", "relative_variance_without", "commit"];

fn effects_csv(costs: &[EffectCost], commit: &Option<String>) -> String {
    let mut s = EFFECT_CSV_COLUMNS.join(",") + "\n";
    for c in costs {
        let _ = writeln!(
            s,
            "{},{},\"{}\",\"{}\",{},{:.6e},{:.6e},{:.6e},{:.6e},{}",
            c.scene,
            device_name(c.device),
            c.adapter,
            c.effect,
            c.spp,
            c.seconds[0],
            c.seconds[1],
            c.variance[0],
            c.variance[1],
            commit.as_deref().unwrap_or("unknown")
        );
    }
    s
}

fn device_name(device: Device) -> &'static str {
    if device == Device::Gpu { "gpu" } else { "cpu" }
}

/// One render of the ladder.
#[derive(Clone, Debug)]
pub struct Row {
    pub scene: String,
    pub configuration: Configuration,
    pub adapter: String,
    /// Image size, depth, filter and seed.
    pub settings: String,
    /// The adaptive mode's target (none for uniform sampling and contrast).
    pub target: Option<f64>,
    /// Mean samples per pixel.
    pub spp: f64,
    pub wall_seconds: f64,
    /// GPU time from timestamp queries, by stage (`render::wavefront::STAGES`), where there are any.
    pub stage_seconds: Option<[f64; 8]>,
    /// GPU time from timestamp queries, with either integrator.
    pub gpu_seconds: Option<f64>,
    /// Host time of the adaptive mode's decisions (`RenderOutput::adaptive_overhead`).
    pub adaptive_seconds: f64,
    pub errors: Errors,
}

impl Row {
    /// The time the figures are charged with: GPU time where measured, with the adaptive mode's
    /// decisions on the host (an adaptive render pays for them); wall time otherwise.
    pub fn seconds(&self) -> f64 {
        self.gpu_seconds.map_or(self.wall_seconds, |s| s + self.adaptive_seconds)
    }
}

/// The commit of the working tree, with "-dirty" when it has uncommitted changes other than in
/// `output` (a report rewriting its own files does not change the renderer); None outside a git
/// checkout.
pub fn commit(output: &Path) -> Option<String> {
    let git = |args: &[&str]| std::process::Command::new("git").args(args).output().ok().filter(|o| o.status.success());
    let text = |args: &[&str]| git(args).map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string());
    let head = text(&["rev-parse", "--short=12", "HEAD"])?;
    let root = PathBuf::from(text(&["rev-parse", "--show-toplevel"])?);
    let inside = output.canonicalize().ok().and_then(|o| o.strip_prefix(root.canonicalize().ok()?).ok().map(Path::to_path_buf));
    let exclude = inside.map(|p| format!(":(exclude,top){}", p.display()));
    let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--", ":(top)"];
    status.extend(exclude.as_deref());
    let dirty = !git(&status)?.stdout.is_empty();
    Some(if dirty { format!("{head}-dirty") } else { head })
}

fn reference(job: &mut Job, path: Option<&Path>, settings: &ReportSettings, context: Option<&GpuContext>, cache: &Path, commit: &Option<String>) -> Result<Reference, LabError> {
    if let Some(analytic) = job.analytic {
        return analytic_reference(job, analytic, settings).map_err(|e| LabError::Unsuitable(format!("{}: {e}", path.map_or("the scene".into(), |p| p.display().to_string()))));
    }
    let spp = settings.reference_spp;
    let seed = 0x5eed;
    let provenance = format!(
        "scene hash {:016x}\nsettings {}x{} max depth {} sampler sobol filter {}\nspp {spp}\nseed {seed}\ncommit {}\n",
        job.scene_hash(),
        settings.width,
        settings.height,
        job.settings.max_depth,
        job.data.choices().filter.name(),
        commit.as_deref().unwrap_or("unknown")
    );
    let image_path = cache.with_extension("exr");
    let provenance_path = cache.with_extension("provenance");
    // Only a clean, known commit vouches for the renderer that made the cached image.
    let reusable = commit.as_deref().is_some_and(|c| !c.ends_with("-dirty"));
    if reusable && std::fs::read_to_string(&provenance_path).is_ok_and(|p| p == provenance) {
        if let Ok((image, channels)) = crate::image::read_exr_layers(&image_path) {
            let variance = ["variance.R", "variance.G", "variance.B"].map(|name| channels.iter().find(|c| c.name == name).map(|c| c.values.clone()));
            if let [Some(r), Some(g), Some(b)] = variance {
                return Ok(Reference { image, variance: [r, g, b], provenance, cached: true });
            }
        }
    }
    let run = RenderSettings { adaptive: AdaptiveSettings::default(), ..job.sample_with(SamplerKind::Sobol, spp, seed) };
    let device = if context.is_some() { Device::Gpu } else { Device::Cpu };
    let out = render::render(&job.data, &run, device, context, |_| {})?;
    let reference = Reference::from_render(&out, provenance);
    let layers: Vec<crate::image::Channel> = ["R", "G", "B"].iter().zip(&reference.variance).map(|(c, v)| crate::image::Channel { name: format!("variance.{c}"), values: v.clone() }).collect();
    std::fs::create_dir_all(cache.parent().unwrap_or(Path::new("."))).map_err(super::file_error(cache))?;
    crate::image::write_exr_layers(&image_path, &reference.image, &layers, &[])?;
    std::fs::write(&provenance_path, &reference.provenance).map_err(super::file_error(&provenance_path))?;
    Ok(reference)
}

/// The exact image of a scene the settings file says has one, from the scene itself; an error
/// where the scene is not what the answer assumes.
fn analytic_reference(job: &Job, analytic: crate::render::settings::Analytic, settings: &ReportSettings) -> Result<Reference, LabError> {
    use crate::render::settings::Analytic;
    let radiance = match analytic {
        Analytic::Furnace => {
            let [m] = job.scene.materials.as_slice() else {
                return Err(LabError::Unsuitable(format!("the furnace's answer needs one material, not {}", job.scene.materials.len())));
            };
            let grey = |v: glam::Vec3| v.x == v.y && v.y == v.z;
            let textured = [m.base_color_texture, m.metallic_roughness_texture, m.transmission_texture, m.emissive_texture, m.normal_texture, m.specular_texture, m.specular_color_texture, m.clearcoat_texture, m.clearcoat_roughness_texture].iter().any(Option::is_some);
            let lambertian = m.metallic == 0.0 && m.specular == 0.0 && m.transmission == 0.0 && m.double_sided && !textured;
            if !(lambertian && grey(m.base_color) && grey(m.emission) && job.scene.lights.is_empty()) {
                return Err(LabError::Unsuitable(format!("the furnace's answer needs a grey, untextured, double-sided Lambertian emitter and no other lights; material {:?} is not", m.name)));
            }
            let (a, e) = (m.base_color.x as f64, m.emission.x as f64);
            e * (0..=job.settings.max_depth).map(|j| a.powi(j as i32)).sum::<f64>()
        }
    };
    let pixels = (settings.width * settings.height) as usize;
    let image = RgbImage { width: settings.width, height: settings.height, pixels: vec![[radiance as f32; 3]; pixels] };
    let provenance = format!("analytic: the furnace's L = e (1 + a + ... + a^k) = {radiance} at max depth {}", job.settings.max_depth);
    Ok(Reference { image, variance: [vec![0.0; pixels], vec![0.0; pixels], vec![0.0; pixels]], provenance, cached: false })
}

/// The ladder of one configuration: 1, 2, 4, ... spp (for an adaptive mode with a target: its
/// targets, at most `max_spp` a pixel), each a render of its own, until the end of the ladder or
/// the budget. The renders `thumbnails` want are written as PNGs beside the report.
#[allow(clippy::too_many_arguments)]
fn ladder(
    job: &mut Job,
    reference: &Reference,
    configuration: Configuration,
    settings: &ReportSettings,
    context: Option<&GpuContext>,
    scene: &str,
    thumbnails: &mut [Thumbnail],
    diagnostics: &mut Vec<Diagnostic>,
) -> Result<Vec<Row>, LabError> {
    // Whitted's rungs are paths per corner, and a split pixel has up to 81 corners (depth 3).
    let most = if configuration.mode == AdaptiveMode::Whitted { (settings.max_spp / 8).max(1) } else { settings.max_spp };
    let rungs: Vec<(u32, Option<f64>)> = match targets(configuration.mode) {
        [] => std::iter::successors(Some(1u32), |s| s.checked_mul(2)).take_while(|&s| s <= most).map(|s| (s, None)).collect(),
        targets => targets.iter().map(|&t| (settings.max_spp, Some(t))).collect(),
    };
    let mut rows = Vec::new();
    let mut spent = Duration::ZERO;
    let last = rungs.len() - 1;
    // Diagnostics on the first device, with the independent sampler.
    let first = Configuration::on(settings.devices[0], settings, SamplerKind::Independent, configuration.mode);
    let diagnose = configuration == first;
    let mut diagnosed: Option<(Vec<FilmPixel>, f64, Option<f64>)> = None;
    for (rung, (spp, target)) in rungs.into_iter().enumerate() {
        let sampled = job.sample_with(configuration.sampler, spp, job.settings.seed);
        let min_spp = if configuration.mode == AdaptiveMode::Whitted { spp } else { job.settings.adaptive.min_spp };
        let adaptive = AdaptiveSettings { mode: configuration.mode, target_error: target.unwrap_or(job.settings.adaptive.target_error), min_spp, ..job.settings.adaptive };
        let gpu = if configuration.device == Device::Gpu { context } else { None };
        let profile_stages = gpu.is_some_and(|c| c.has_timestamps());
        let integrator = configuration.integrator.unwrap_or(job.settings.integrator);
        let run = RenderSettings { adaptive, profile_stages, integrator, ..sampled };
        if gpu.is_some() {
            // One untimed sample first: lavapipe compiles a pipeline's machine code at its first
            // dispatch, inside the stages' timestamps, unless Mesa's shader cache already holds
            // it, and the stratified and Poisson samplers specialize on the sample count, so a
            // cold cache would charge them a compilation per rung (measured: 0.6 s of 0.65 at 1
            // spp, 64x64).
            let warm_up = RenderSettings { spp: 1, adaptive: AdaptiveSettings::default(), ..run.clone() };
            render::render(&job.data, &warm_up, configuration.device, gpu, |_| {})?;
        }
        let out: RenderOutput = render::render(&job.data, &run, configuration.device, gpu, |_| {})?;
        spent += out.elapsed;
        let row = Row {
            scene: scene.to_string(),
            configuration,
            adapter: out.device_name.clone(),
            settings: format!("{}x{} max depth {} filter {} seed {}", run.width, run.height, run.max_depth, job.data.choices().filter.name(), run.seed),
            target,
            spp: out.film.iter().map(|p| p.sample_count as f64).sum::<f64>() / out.film.len() as f64,
            wall_seconds: out.elapsed.as_secs_f64(),
            stage_seconds: out.stage_times.map(|t| t.map(|d| d.as_secs_f64())),
            gpu_seconds: out.gpu_time.map(|d| d.as_secs_f64()),
            adaptive_seconds: out.adaptive_overhead.as_secs_f64(),
            errors: errors(&out.film, reference),
        };
        let over_budget = settings.budget.is_some_and(|b| spent > b);
        let ends = rung == last || over_budget;
        // The first that wants it: where the budget ends the ladder at the middle rung, that one.
        if let Some(thumbnail) = thumbnails.iter_mut().find(|t| t.wanted(&row, ends)) {
            let file = format!("{scene}-{}-{spp}spp.png", configuration.label().replace(' ', "-"));
            crate::image::write_png(&settings.output.join(&file), &crate::device_data::film::film_image(out.width, out.height, &out.film))?;
            thumbnail.spp = spp;
            thumbnail.file = Some((file, row.errors.relmse));
        }
        // The render diagnosed: the last of uniform sampling, an adaptive mode's last that left
        // some pixels below the cap (where the cap decides everywhere, adaptive sampling is
        // uniform sampling).
        let adapting = configuration.mode != AdaptiveMode::Off && row.spp < 0.9 * settings.max_spp as f64;
        if diagnose && (ends && diagnosed.is_none() || adapting) {
            diagnosed = Some((out.film.clone(), row.spp, target));
        }
        rows.push(row);
        if over_budget {
            break;
        }
    }
    // The calibration of the error estimate, and where an adaptive mode put its samples.
    if let Some((film, spp, target)) = diagnosed {
        let stem = format!("{scene}-{}", configuration.label().replace(' ', "-"));
        let (canvas, coverage) = calibration_plot(&film, reference, job.settings.adaptive.confidence);
        let calibration = format!("{stem}-calibration.png");
        canvas.write_png(&settings.output.join(&calibration))?;
        let spp_map = (configuration.mode != AdaptiveMode::Off).then(|| format!("{stem}-spp.png"));
        if let Some(file) = &spp_map {
            let counts: Vec<f64> = film.iter().map(|p| p.sample_count as f64).collect();
            let (lo, hi) = counts.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &n| (lo.min(n), hi.max(n)));
            crate::image::plot::heat_map(&counts, settings.width as usize, settings.height as usize, lo.max(1.0), hi.max(1.0), true)
                .write_png(&settings.output.join(file))
                ?;
        }
        diagnostics.push(Diagnostic { scene: scene.into(), configuration, spp, target, calibration, coverage, spp_map });
    }
    Ok(rows)
}

/// The error estimate's calibration and the sample map at the end of one ladder.
#[derive(Clone, Debug)]
struct Diagnostic {
    scene: String,
    configuration: Configuration,
    spp: f64,
    target: Option<f64>,
    calibration: String,
    /// The share of pixels whose interval holds the reference.
    coverage: f64,
    spp_map: Option<String>,
}

/// Each pixel's true luminance error against the half-width of its interval at `confidence`,
/// log-log, with the diagonal (pixels below it are covered); and the share covered.
fn calibration_plot(film: &[FilmPixel], reference: &Reference, confidence: f64) -> (Canvas, f64) {
    use crate::render::adaptive::pixel_estimate;
    use crate::render::confidence::IntervalTable;
    let mut table = IntervalTable::new(confidence);
    let pairs: Vec<(f64, f64)> = film
        .iter()
        .zip(&reference.image.pixels)
        .filter_map(|(p, r)| {
            let e = pixel_estimate(p, &mut table)?;
            Some((e.half_width, (e.mean - crate::cpu::color::luminance(glam::Vec3::from(*r)) as f64).abs()))
        })
        .collect();
    let coverage = pairs.iter().filter(|(h, e)| e <= h).count() as f64 / pairs.len().max(1) as f64;
    let (size, margin) = (360usize, 50.0);
    let mut c = Canvas::new(size, size, WHITE);
    let shown: Vec<(f64, f64)> = pairs.iter().copied().filter(|(h, e)| *h > 0.0 && *e > 0.0).collect();
    let (lo, hi) = shown.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (h, e)| (lo.min(h.min(*e).log10()), hi.max(h.max(*e).log10())));
    let (lo, hi) = if shown.is_empty() { (-3.0, 0.0) } else { (lo.floor(), hi.ceil().max(lo.floor() + 1.0)) };
    let span = size as f64 - 1.5 * margin;
    let to_screen = |x: f64, y: f64| (margin + (x.log10() - lo) / (hi - lo) * span, margin + (hi - y.log10()) / (hi - lo) * span);
    c.rectangle((margin, margin), (margin + span, margin + span), GREY);
    c.line(to_screen(10f64.powf(lo), 10f64.powf(lo)), to_screen(10f64.powf(hi), 10f64.powf(hi)), GREY);
    for k in lo as i64..=hi as i64 {
        let (x, y) = to_screen(10f64.powi(k as i32), 10f64.powf(lo));
        c.text(x as i64 - 12, y as i64 + 8, &format!("1E{k}"), 1, GREY);
        let (x, y) = to_screen(10f64.powf(lo), 10f64.powi(k as i32));
        c.text(x as i64 - 40, y as i64 - 3, &format!("1E{k}"), 1, GREY);
    }
    for &(h, e) in &shown {
        let (x, y) = to_screen(h, e);
        c.set(x as i64, y as i64, if e <= h { [40, 90, 200] } else { [210, 60, 40] });
    }
    c.text(margin as i64, 14, &format!("TRUE ERROR AGAINST THE {:.0}% HALF-WIDTH", 100.0 * confidence), 1, [60, 60, 60]);
    c.text(margin as i64, 26, &format!("{:.1}% OF THE PIXELS COVERED", 100.0 * coverage), 1, [60, 60, 60]);
    (c, coverage)
}

/// A picture of one render of the ladder (wanted until `file` is set), shown beside the reference.
#[derive(Clone, Debug)]
struct Thumbnail {
    scene: String,
    configuration: Configuration,
    /// The rung, or `LAST_RUNG`: the last one rendered (a budget may end the ladder early).
    spp: u32,
    /// The PNG and the render's relMSE, once written.
    file: Option<(String, f64)>,
}

const LAST_RUNG: u32 = u32::MAX;

impl Thumbnail {
    /// Whether it shows `row`, the ladder's last render when `last`.
    fn wanted(&self, row: &Row, last: bool) -> bool {
        let rung = if self.spp == LAST_RUNG { last } else { row.spp.round() as u32 == self.spp };
        self.file.is_none() && row.scene == self.scene && row.configuration == self.configuration && row.target.is_none() && rung
    }
}

/// Renders the report and writes it under `settings.output`; returns what it wrote.
pub fn run(settings: &ReportSettings, context: Option<&GpuContext>) -> Result<Vec<PathBuf>, LabError> {
    let out = &settings.output;
    std::fs::create_dir_all(out).map_err(super::file_error(out))?;
    let commit = commit(out);
    let scenes: Vec<Option<&Path>> = if settings.scenes.is_empty() { vec![None] } else { settings.scenes.iter().map(|p| Some(p.as_path())).collect() };
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    let mut thumbnails = Vec::new();
    let mut diagnostics = Vec::new();
    let mut costs = Vec::new();
    let mut written = vec![out.join("results.csv"), out.join("README.md")];
    for path in scenes {
        let overrides = Settings { film: FilmSettings { width: Some(settings.width), height: Some(settings.height), ..Default::default() }, ..Default::default() };
        let mut job = Job::prepare(path, &overrides)?;
        let name = path.and_then(|p| p.file_stem()).map_or(job.scene.name.clone(), |s| s.to_string_lossy().into_owned());
        let reference = reference(&mut job, path, settings, context, &out.join("references").join(&name), &commit)?;
        notes.push(format!(
            "`{name}`: reference {} ({})",
            if reference.cached {
                "from the cache, its provenance matching"
            } else if job.analytic.is_some() {
                "exact"
            } else {
                "rendered for this report"
            },
            reference.provenance.trim().replace('\n', "; ")
        ));
        let reference_file = format!("{name}-reference.png");
        crate::image::write_png(&out.join(&reference_file), &reference.image)?;
        // Thumbnails on the first device: the independent sampler and the last one listed, at
        // 1 spp, at the middle rung and at the last.
        let middle_rung = 1 << (settings.max_spp.max(1).ilog2() / 2);
        let shown = unique([SamplerKind::Independent, *settings.samplers.last().unwrap_or(&SamplerKind::Independent)].into_iter());
        let mut wanted: Vec<Thumbnail> = shown
            .iter()
            .flat_map(|&sampler| unique([1, middle_rung, LAST_RUNG].into_iter()).into_iter().map(move |spp| (sampler, spp)))
            .map(|(sampler, spp)| Thumbnail { scene: name.clone(), configuration: Configuration::on(settings.devices[0], settings, sampler, AdaptiveMode::Off), spp, file: None })
            .collect();
        // The effect variants, built once for every device.
        let effect_variants = (settings.effect_spp > 0).then(|| crate::lab::effects::effect_comparisons(&job.scene, settings.width, settings.height, job.settings.max_depth));
        // Whitted and Kajiya integrate the pixel's square: against another filter's reference
        // they would measure the filters' difference.
        let box_filter = job.data.choices().filter == crate::device_data::filters::FilterKind::Box;
        if !box_filter && settings.modes.iter().any(|m| m.refines()) {
            eprintln!("note: {name}: its {} filter is not the pixel's square that whitted and kajiya integrate; they are left out", job.data.choices().filter.name());
        }
        for &device in &settings.devices {
            let uniform = settings.samplers.iter().map(|&sampler| Configuration::on(device, settings, sampler, AdaptiveMode::Off));
            let adaptive = settings.modes.iter().filter(|&&m| m != AdaptiveMode::Off && (box_filter || !m.refines())).map(|&mode| Configuration::on(device, settings, SamplerKind::Independent, mode));
            let other_integrators = settings.integrators.iter().skip(1).filter(|_| device == Device::Gpu);
            let uniform_by_others = other_integrators.flat_map(|&i| settings.samplers.iter().map(move |&sampler| Configuration { device, integrator: Some(i), sampler, mode: AdaptiveMode::Off }));
            for configuration in uniform.chain(adaptive).chain(uniform_by_others).collect::<Vec<_>>() {
                rows.extend(ladder(&mut job, &reference, configuration, settings, context, &name, &mut wanted, &mut diagnostics)?);
            }
            if let Some(variants) = &effect_variants {
                costs.extend(effect_costs(&job, variants, &name, device, settings, context)?);
            }
        }
        let shown: Vec<_> = wanted.into_iter().filter_map(|t| t.file.map(|f| (t.configuration, t.spp, f))).collect();
        written.extend(shown.iter().map(|(_, _, (file, _))| out.join(file)).chain([out.join(&reference_file)]));
        thumbnails.push((name.clone(), reference_file, shown));
    }
    std::fs::write(&written[0], csv(&rows, &commit)).map_err(super::file_error(&written[0]))?;
    if !costs.is_empty() {
        let path = out.join("effects.csv");
        std::fs::write(&path, effects_csv(&costs, &commit)).map_err(super::file_error(&path))?;
        written.push(path);
    }
    let mut plots = Vec::new();
    for scene in unique(rows.iter().map(|r| r.scene.clone())) {
        let of_scene: Vec<&Row> = rows.iter().filter(|r| r.scene == scene).collect();
        for (axis, file) in [(Axis::Seconds, format!("{scene}-error-vs-time.png")), (Axis::Spp, format!("{scene}-error-vs-spp.png"))] {
            let path = out.join(&file);
            plot(&of_scene, axis).write_png(&path)?;
            plots.push(file);
            written.push(path);
        }
        if let Some(bars) = stage_bars(&of_scene) {
            let file = format!("{scene}-stages.png");
            bars.write_png(&out.join(&file))?;
            written.push(out.join(&file));
            plots.push(file);
        }
    }
    written.extend(diagnostics.iter().flat_map(|d| [Some(&d.calibration), d.spp_map.as_ref()]).flatten().map(|f| out.join(f)));
    std::fs::write(&written[1], readme(&rows, &costs, &notes, &plots, &thumbnails, &diagnostics, &commit)).map_err(super::file_error(&written[1]))?;
    Ok(written)
}

fn unique<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for item in items {
        if !out.contains(&item) {
            out.push(item);
        }
    }
    out
}

/// The rows of one configuration of one scene, in ladder order.
fn series<'a>(rows: &'a [&'a Row], scene: &str, configuration: Configuration) -> Vec<&'a Row> {
    rows.iter().copied().filter(|r| r.scene == scene && r.configuration == configuration).collect()
}

fn relative_rmse_slope(series: &[&Row]) -> f64 {
    log_log_slope(&series.iter().map(|r| (r.spp, r.errors.relmse.sqrt())).collect::<Vec<_>>())
}

pub const CSV_COLUMNS: &[&str] = &[
    "scene", "device", "integrator", "adapter", "sampler", "mode", "target", "spp", "wall_seconds", "gpu_seconds", "camera_seconds", "intersect_seconds",
    "shade_seconds", "shadow_seconds", "accumulate_seconds", "adaptive_seconds", "mse", "relmse", "trimmed_relmse", "relative_rmse_slope", "efficiency", "settings", "commit",
];

fn csv(rows: &[Row], commit: &Option<String>) -> String {
    let commit = commit.as_deref().unwrap_or("unknown");
    let mut s = CSV_COLUMNS.join(",") + "\n";
    let all: Vec<&Row> = rows.iter().collect();
    for r in rows {
        let slope = relative_rmse_slope(&series(&all, &r.scene, r.configuration));
        let stage = |group: usize| r.stage_seconds.map_or(String::new(), |t| format!("{:.6}", STAGE_GROUPS[group].1.iter().map(|&i| t[i]).sum::<f64>()));
        let c = r.configuration;
        let _ = writeln!(
            s,
            "{},{},{},\"{}\",{},{},{},{:.2},{:.6},{},{},{},{},{},{},{:.6},{:.6e},{:.6e},{:.6e},{:.4},{:.6e},\"{}\",{commit}",
            r.scene,
            device_name(c.device),
            c.integrator.map_or("", Integrator::name),
            r.adapter,
            c.sampler.name(),
            format!("{:?}", c.mode).to_lowercase(),
            r.target.map_or(String::new(), |t| t.to_string()),
            r.spp,
            r.wall_seconds,
            r.gpu_seconds.map_or(String::new(), |t| format!("{t:.6}")),
            stage(0),
            stage(1),
            stage(2),
            stage(3),
            stage(4),
            r.adaptive_seconds,
            r.errors.mse,
            r.errors.relmse,
            r.errors.trimmed_relmse,
            slope,
            1.0 / (r.errors.relmse * r.seconds()),
            r.settings,
        );
    }
    s
}

/// y at x along a series' points (x, y), linearly in log-log between the two about it; None
/// outside them.
pub fn interpolate(points: &[(f64, f64)], x: f64) -> Option<f64> {
    let mut logs: Vec<(f64, f64)> = points.iter().filter(|(a, b)| *a > 0.0 && *b > 0.0).map(|(a, b)| (a.ln(), b.ln())).collect();
    logs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let x = x.ln();
    logs.windows(2).find(|w| w[0].0 <= x && x <= w[1].0).map(|w| (w[0].1 + (w[1].1 - w[0].1) * (x - w[0].0) / (w[1].0 - w[0].0)).exp())
}

/// Per scene: its reference's PNG, and the thumbnails written (configuration, spp, (PNG, relMSE)).
type Thumbnails = Vec<(String, String, Vec<(Configuration, u32, (String, f64))>)>;

fn readme(rows: &[Row], costs: &[EffectCost], notes: &[String], plots: &[String], thumbnails: &Thumbnails, diagnostics: &[Diagnostic], commit: &Option<String>) -> String {
    let mut s = String::from("# Convergence report\n\n");
    let _ = writeln!(s, "Made by `strata report` at commit {}. Every figure comes from the renders of this run; the", commit.as_deref().unwrap_or("unknown"));
    s += "references are reused only where their provenance matches in full.\n\n";
    let _ = writeln!(
        s,
        "Error: relMSE = mean of (x - r)^2 / (r^2 + {RELMSE_EPSILON}) over pixels and channels, less the reference's variance of its mean; relative RMSE = sqrt(relMSE). Time: GPU time from timestamp queries where the adapter has them, plus an adaptive mode's decisions on the host (`adaptive_seconds` in the CSV), else wall time. Efficiency = 1 / (relMSE x time).\n"
    );
    for n in notes {
        let _ = writeln!(s, "- {n}");
    }
    let all: Vec<&Row> = rows.iter().collect();
    for scene in unique(rows.iter().map(|r| r.scene.clone())) {
        let _ = writeln!(s, "\n## {scene}\n");
        let configurations = unique(rows.iter().filter(|r| r.scene == scene).map(|r| r.configuration));
        // The device's first integrator: its rows come first.
        let baseline = |device| {
            let integrator = rows.iter().find(|r| r.scene == scene && r.configuration.device == device).and_then(|r| r.configuration.integrator);
            Configuration { device, integrator, sampler: SamplerKind::Independent, mode: AdaptiveMode::Off }
        };
        s += "| configuration | relative RMSE slope | relMSE in 1 s | relMSE in 10 s | time to relMSE 1e-2 | speedup | time to relMSE 1e-3 | speedup |\n|---|---:|---:|---:|---:|---:|---:|---:|\n";
        for c in &configurations {
            let rows_of = series(&all, &scene, *c);
            let by_time: Vec<(f64, f64)> = rows_of.iter().map(|r| (r.seconds(), r.errors.relmse)).collect();
            let by_error: Vec<(f64, f64)> = rows_of.iter().map(|r| (r.errors.relmse, r.seconds())).collect();
            let base: Vec<(f64, f64)> = series(&all, &scene, baseline(c.device)).iter().map(|r| (r.errors.relmse, r.seconds())).collect();
            let at = |t: f64| interpolate(&by_time, t).map_or("-".into(), |e| format!("{e:.3e}"));
            let to = |e: f64| match (interpolate(&by_error, e), interpolate(&base, e)) {
                (Some(t), Some(b)) => (format!("{t:.3} s"), format!("{:.2}x", b / t)),
                (Some(t), None) => (format!("{t:.3} s"), "-".into()),
                _ => ("-".into(), "-".into()),
            };
            let ((t2, s2), (t3, s3)) = (to(1e-2), to(1e-3));
            let _ = writeln!(s, "| {} | {:.3} | {} | {} | {t2} | {s2} | {t3} | {s3} |", c.label(), relative_rmse_slope(&rows_of), at(1.0), at(10.0));
        }
        s += "\n(speedup: the independent sampler's time on the same device, with the first integrator listed, over this one's; \"-\": outside the ladder)\n\n";
        for p in plots.iter().filter(|p| p.starts_with(&format!("{scene}-"))) {
            let _ = writeln!(s, "![]({p})");
        }
        for (_, reference, shown) in thumbnails.iter().filter(|t| t.0 == scene) {
            s += "\nWhat an error figure looks like (the reference last):\n\n";
            let cells: Vec<String> = shown
                .iter()
                .map(|(c, spp, (file, relmse))| format!("<img src=\"{file}\" width=\"128\"><br>{}, {spp} spp: relMSE {relmse:.2e}", c.label()))
                .chain([format!("<img src=\"{reference}\" width=\"128\"><br>reference")])
                .collect();
            let _ = writeln!(s, "| {} |\n|{}\n| {} |", vec![""; cells.len()].join(" | "), "---|".repeat(cells.len()), cells.join(" | "));
        }
        let of_scene: Vec<&Diagnostic> = diagnostics.iter().filter(|d| d.scene == scene).collect();
        if !of_scene.is_empty() {
            s += "\nCalibration: each pixel's true luminance error against its interval's half-width (blue: covered, red: not), at the end of each ladder; and where the adaptive modes put their samples (log scale, dark blue fewest, yellow most):\n\n";
            let cells: Vec<String> = of_scene
                .iter()
                .flat_map(|d| {
                    let what = match d.target {
                        Some(t) => format!("{}, target {t}, {:.0} spp", d.configuration.label(), d.spp),
                        None => format!("{}, {:.0} spp", d.configuration.label(), d.spp),
                    };
                    let calibration = format!("<img src=\"{}\" width=\"240\"><br>{what}: {:.1}% covered", d.calibration, 100.0 * d.coverage);
                    [Some(calibration), d.spp_map.as_ref().map(|m| format!("<img src=\"{m}\" width=\"160\"><br>{what}: samples"))]
                })
                .flatten()
                .collect();
            let _ = writeln!(s, "| {} |\n|{}\n| {} |", vec![""; cells.len()].join(" | "), "---|".repeat(cells.len()), cells.join(" | "));
        }
        let of_scene: Vec<&EffectCost> = costs.iter().filter(|c| c.scene == scene).collect();
        if let Some(first) = of_scene.first() {
            let _ = writeln!(
                s,
                "\nWhat each effect costs, per sample and in error ({} spp per render, independent sampler, pinhole and box filter unless the effect is the lens; variance from the pixels' own samples, relative as in relMSE; equal error: the time to the same relMSE, time per sample x variance):\n",
                first.spp
            );
            s += "| effect | device | ns per sample (with / without) | time | relative variance per sample (with / without) | variance | time to equal error |\n|---|---|---:|---:|---:|---:|---:|\n";
            for c in of_scene {
                let _ = writeln!(
                    s,
                    "| {} | {} | {:.0} / {:.0} | {:.2}x | {:.3} / {:.3} | {:.2}x | {:.2}x |",
                    c.effect,
                    device_name(c.device),
                    c.seconds[0] * 1e9,
                    c.seconds[1] * 1e9,
                    c.time_ratio(),
                    c.variance[0],
                    c.variance[1],
                    c.variance_ratio(),
                    c.equal_error_ratio()
                );
            }
        }
    }
    s
}

#[derive(Clone, Copy, PartialEq)]
enum Axis {
    Seconds,
    Spp,
}

/// The stages of `render::wavefront::STAGES` as the report groups them: camera rays,
/// intersection, shading (with the queue preparations and the escaped rays), shadow rays,
/// accumulation.
const STAGE_GROUPS: [(&str, &[usize]); 5] = [("camera", &[0]), ("intersect", &[1]), ("shade", &[2, 3, 4, 5]), ("shadow", &[6]), ("accumulate", &[7])];

/// Where the time of each configuration's last render went: GPU time by stage group, the
/// adaptive mode's decisions, and the rest of the wall time (host work: pipelines, readbacks),
/// as stacked bars.
/// None without timestamps.
fn stage_bars(rows: &[&Row]) -> Option<Canvas> {
    let last: Vec<&Row> = unique(rows.iter().map(|r| r.configuration)).into_iter().filter_map(|c| rows.iter().rev().find(|r| r.configuration == c && r.stage_seconds.is_some()).copied()).collect();
    if last.is_empty() {
        return None;
    }
    let (w, bar, label_width, margin) = (840usize, 16.0, 330.0, 20.0);
    let h = (margin * 3.0 + 30.0 + last.len() as f64 * (bar + 6.0)) as usize;
    let mut c = Canvas::new(w, h, WHITE);
    let longest = last.iter().map(|r| r.wall_seconds).fold(0.0, f64::max);
    let scale = (w as f64 - label_width - 2.0 * margin) / longest;
    // A hue per stage group and the adaptive decisions, then grey for the rest of the host's time.
    let hues = STAGE_GROUPS.len() + 1;
    let colors: Vec<[u8; 3]> = (0..=hues).map(|k| if k == hues { GREY } else { hue(k as f64 / hues as f64) }).collect();
    c.text(margin as i64, 8, "THE WALL TIME OF THE LAST RENDER OF EACH CONFIGURATION, BY GPU STAGE", 1, [60, 60, 60]);
    for (k, r) in last.iter().enumerate() {
        let y = margin + 20.0 + k as f64 * (bar + 6.0);
        let label = match r.target {
            Some(t) => format!("{} {t} ({:.0} SPP, {:.2} S)", r.configuration.label(), r.spp, r.wall_seconds),
            None => format!("{} ({:.0} SPP, {:.2} S)", r.configuration.label(), r.spp, r.wall_seconds),
        };
        c.text(margin as i64, (y + 4.0) as i64, &label, 1, [60, 60, 60]);
        let stages = r.stage_seconds.expect("filtered");
        let mut x = margin + label_width;
        let groups = STAGE_GROUPS.iter().map(|(_, indices)| indices.iter().map(|&i| stages[i]).sum::<f64>());
        let gpu: f64 = stages.iter().sum();
        for (seconds, color) in groups.chain([r.adaptive_seconds, (r.wall_seconds - gpu - r.adaptive_seconds).max(0.0)]).zip(&colors) {
            c.fill_rectangle((x, y), (x + seconds * scale, y + bar), *color);
            x += seconds * scale;
        }
    }
    let y = (h as f64 - margin) as i64;
    let mut x = margin as i64;
    for (name, color) in STAGE_GROUPS.iter().map(|(n, _)| *n).chain(["adaptive decisions", "host: pipelines, readbacks"]).zip(&colors) {
        c.fill_rectangle((x as f64, y as f64 - 8.0), (x as f64 + 10.0, y as f64 + 1.0), *color);
        c.text(x + 14, y - 7, name, 1, [60, 60, 60]);
        x += 14 + 6 * name.len() as i64 + 20;
    }
    Some(c)
}

/// Relative RMSE against time or spp, log-log, a line per configuration, with dashed guide
/// slopes -0.5, -0.75 and -1 through the first point of the first series.
fn plot(rows: &[&Row], axis: Axis) -> Canvas {
    // The legend stands in a column of its own right of the axes: over the curves, a report's
    // twenty-odd configurations hid them.
    let legend_width = 220usize;
    let (w, h, margin) = (640usize + legend_width, 440usize, 60.0);
    let mut c = Canvas::new(w, h, WHITE);
    let x_of = |r: &Row| match axis {
        Axis::Seconds => r.seconds(),
        Axis::Spp => r.spp,
    };
    let points: Vec<(f64, f64)> = rows.iter().map(|r| (x_of(r), r.errors.relmse.sqrt())).filter(|(x, y)| *x > 0.0 && *y > 0.0).collect();
    if points.is_empty() {
        return c;
    }
    let bounds = |v: Vec<f64>| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x.log10()), hi.max(x.log10())));
        (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
    };
    let (x0, x1) = bounds(points.iter().map(|p| p.0).collect());
    let (y0, y1) = bounds(points.iter().map(|p| p.1).collect());
    let (pw, ph) = ((w - legend_width) as f64 - 1.5 * margin, h as f64 - 2.0 * margin);
    let to_screen = |x: f64, y: f64| (margin + (x.log10() - x0) / (x1 - x0) * pw, margin + (y1 - y.log10()) / (y1 - y0) * ph);
    c.rectangle((margin, margin), (margin + pw, margin + ph), GREY);
    for k in x0 as i64..=x1 as i64 {
        let (x, y) = to_screen(10f64.powi(k as i32), 10f64.powf(y0));
        c.line((x, y), (x, y + 5.0), GREY);
        c.text(x as i64 - 12, y as i64 + 10, &format!("1E{k}"), 1, GREY);
    }
    for k in y0 as i64..=y1 as i64 {
        let (x, y) = to_screen(10f64.powf(x0), 10f64.powi(k as i32));
        c.line((x - 5.0, y), (x, y), GREY);
        c.text(x as i64 - 40, y as i64 - 3, &format!("1E{k}"), 1, GREY);
    }
    // Guides through the first series' first point.
    let (gx, gy) = points[0];
    for (slope, label) in [(-0.5, "-0.5"), (-0.75, "-0.75"), (-1.0, "-1")] {
        let end = 10f64.powf(x1);
        let (a, b) = (to_screen(gx, gy), to_screen(end, gy * (end / gx).powf(slope)));
        let inside = |p: (f64, f64)| p.0 >= margin && p.0 <= margin + pw && p.1 >= margin && p.1 <= margin + ph;
        let steps = 60;
        let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
        let mut last_inside = None;
        for i in (0..steps).step_by(2) {
            let (p, q) = (at(i as f64 / steps as f64), at((i + 1) as f64 / steps as f64));
            if inside(p) && inside(q) {
                c.line(p, q, GREY);
                last_inside = Some(q);
            }
        }
        if let Some((x, y)) = last_inside {
            c.text(x as i64 - 36, y as i64 - 10, label, 1, GREY);
        }
    }
    let configurations = unique(rows.iter().map(|r| r.configuration));
    for (k, configuration) in configurations.iter().enumerate() {
        let color = hue(k as f64 / configurations.len() as f64);
        let mut series: Vec<(f64, f64)> = rows.iter().filter(|r| r.configuration == *configuration).map(|r| to_screen(x_of(r), r.errors.relmse.sqrt())).filter(|p| p.0.is_finite() && p.1.is_finite()).collect();
        series.sort_by(|a, b| a.0.total_cmp(&b.0));
        for pair in series.windows(2) {
            c.line(pair[0], pair[1], color);
        }
        for &(x, y) in &series {
            c.dot(x, y, 2.5, color);
        }
        let legend_x = (w - legend_width) as i64 - margin as i64 / 2 + 16;
        c.text(legend_x, margin as i64 + 12 * k as i64, &configuration.label(), 1, color);
    }
    let title = match axis {
        Axis::Seconds => "RELATIVE RMSE AGAINST SECONDS (LOG-LOG)",
        Axis::Spp => "RELATIVE RMSE AGAINST SAMPLES PER PIXEL (LOG-LOG)",
    };
    c.text(margin as i64, 24, title, 1, [60, 60, 60]);
    c
}
