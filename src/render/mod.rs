//! The progressive driver: passes of samples until the sample count or the time limit is reached,
//! on the GPU wavefront (`wavefront`) or the CPU reference (`crate::cpu`), into the same film.

pub mod distributions;
pub mod features;
pub mod filters;
pub mod adaptive;
pub mod confidence;
pub mod job;
pub mod sampler_data;
pub mod scene_data;
pub mod wavefront;

use crate::cpu;
use crate::cpu::wavefront::RayCounts;
use crate::gpu::layouts::{FilmPixel, PassParams};
use crate::gpu::{GpuContext, GpuError};
use adaptive::{AdaptiveMode, AdaptiveSettings};
use scene_data::SceneData;
use std::time::{Duration, Instant};

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Device {
    Gpu,
    Cpu,
}

#[derive(Clone, Debug)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub spp: u32,
    pub time_limit: Option<Duration>,
    pub max_depth: u32,
    pub seed: u32,
    /// Paths traced per GPU batch; a pass adds max(1, this / pixels) samples to every pixel.
    pub paths_per_batch: u32,
    /// Time every GPU stage with timestamp queries (costs a readback per batch).
    pub profile_stages: bool,
    /// Which pixels get samples past the first ones; with a mode on, `spp` is the most a pixel
    /// takes.
    pub adaptive: AdaptiveSettings,
}

/// Large enough to amortize the ~40 dispatches of a batch, small enough for 128 MiB bindings.
pub const DEFAULT_PATHS_PER_BATCH: u32 = 1 << 20;
/// Keeps every queue-driven dispatch under 65535 workgroups of 64 threads.
pub const MAX_PATHS_PER_BATCH: u32 = 1 << 21;
/// The accumulate stage loops over a pixel's samples of a pass, and lavapipe (llvmpipe) stops any
/// shader loop after 65535 iterations (measured by the platform probes in the gpu tests): passes
/// stay far below that.
pub const MAX_SAMPLES_PER_PASS: u32 = 4096;
/// The fewest paths an adaptive pass traces (while its pixels have samples left to take).
pub const MIN_ADAPTIVE_PASS_PATHS: u32 = 1 << 18;

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            width: 512,
            height: 512,
            spp: 64,
            time_limit: None,
            max_depth: 8,
            seed: 0,
            paths_per_batch: DEFAULT_PATHS_PER_BATCH,
            profile_stages: false,
            adaptive: AdaptiveSettings::default(),
        }
    }
}

/// Progress after each pass, for the progress bar.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub passes: u32,
    /// The most samples a pixel holds.
    pub spp: u32,
    pub target_spp: u32,
    pub elapsed: Duration,
    /// Where adaptive sampling stands (after its first decision).
    pub convergence: Option<Convergence>,
}

#[derive(Clone, Copy, Debug)]
pub struct Convergence {
    /// The share of pixels whose interval meets the target.
    pub converged: f64,
    /// The worst unconverged pixel's interval over what it may be (0 when all have converged).
    pub worst: f64,
}

#[derive(Clone, Debug)]
pub struct RenderOutput {
    pub width: u32,
    pub height: u32,
    pub film: Vec<FilmPixel>,
    pub spp: u32,
    pub passes: u32,
    pub elapsed: Duration,
    /// From the start of `render` (device setup and shader compilation included) to the end of
    /// the first pass.
    pub time_to_first_pass: Duration,
    pub rays: RayCounts,
    /// Samples left out of the image because they were NaN, infinite or above 2^62.
    pub dropped_samples: u64,
    pub device_name: String,
    /// GPU time per stage (in `wavefront::STAGES` order), where `profile_stages` asked for it.
    pub stage_times: Option<[Duration; 8]>,
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("invalid settings: {0}")]
    Settings(String),
}

enum Backend<'a> {
    Gpu { context: &'a GpuContext, wavefront: Box<wavefront::Wavefront> },
    Cpu { film: Vec<FilmPixel>, rays: RayCounts },
}

impl Backend<'_> {
    fn submit(&mut self, scene: &SceneData, pass: &PassParams, pixel_list: &[[u32; 2]]) -> Result<(), GpuError> {
        match self {
            Backend::Gpu { context, wavefront } => wavefront.submit_batch(context, pass),
            Backend::Cpu { film, rays } => {
                *rays += cpu::render_pass(scene, pass, pixel_list, film).rays;
                Ok(())
            }
        }
    }

    fn wait(&self) -> Result<(), GpuError> {
        match self {
            Backend::Gpu { context, .. } => context.wait(),
            Backend::Cpu { .. } => Ok(()),
        }
    }

    fn film(&self) -> Result<Vec<FilmPixel>, GpuError> {
        match self {
            Backend::Gpu { context, wavefront } => wavefront.read_film(context),
            Backend::Cpu { film, .. } => Ok(film.clone()),
        }
    }

    fn set_pixel_list(&self, pixels: &[[u32; 2]]) {
        if let Backend::Gpu { context, wavefront } = self {
            wavefront.set_pixel_list(context, pixels);
        }
    }
}

/// Where the passes stand.
struct Driver {
    /// The most samples any pixel holds.
    spp: u32,
    passes: u32,
    camera_rays: u64,
    time_to_first_pass: Duration,
    last_pass: Duration,
    decision: Option<adaptive::Decision>,
}

impl Driver {
    fn end_pass(&mut self, pass_start: Instant, start: Instant) {
        self.passes += 1;
        self.last_pass = pass_start.elapsed();
        if self.passes == 1 {
            self.time_to_first_pass = start.elapsed();
        }
    }

    fn progress(&self, settings: &RenderSettings, start: Instant) -> Progress {
        let pixels = (settings.width * settings.height) as f64;
        let convergence = self.decision.as_ref().map(|d| Convergence { converged: d.converged as f64 / pixels, worst: d.worst });
        Progress { passes: self.passes, spp: self.spp, target_spp: settings.spp, elapsed: start.elapsed(), convergence }
    }
}

impl RenderSettings {
    pub fn check(&self) -> Result<(), RenderError> {
        let err = |m: String| Err(RenderError::Settings(m));
        if self.width == 0 || self.height == 0 {
            return err(format!("image size {}x{} is empty", self.width, self.height));
        }
        if self.width as u64 * self.height as u64 > 1 << 28 {
            return err(format!("image size {}x{} is larger than 2^28 pixels", self.width, self.height));
        }
        if self.spp == 0 {
            return err("--spp must be at least 1".into());
        }
        if self.paths_per_batch == 0 || self.paths_per_batch > MAX_PATHS_PER_BATCH {
            return err(format!("paths per batch must be in 1..={MAX_PATHS_PER_BATCH}"));
        }
        if self.max_depth > 1000 {
            return err("--max-depth above 1000 is not useful".into());
        }
        if self.adaptive.mode != AdaptiveMode::Off {
            self.adaptive.check().map_err(RenderError::Settings)?;
        }
        Ok(())
    }

    /// Samples per pixel in one pass.
    pub fn samples_per_pass(&self) -> u32 {
        let pixels = self.width as u64 * self.height as u64;
        ((self.paths_per_batch as u64 / pixels).max(1) as u32).min(self.spp).min(MAX_SAMPLES_PER_PASS)
    }
}

/// Renders `scene` progressively. `gpu` must be given for Device::Gpu. `progress` is called after
/// every pass.
pub fn render(
    scene: &SceneData,
    settings: &RenderSettings,
    device: Device,
    gpu: Option<&GpuContext>,
    mut progress: impl FnMut(&Progress),
) -> Result<RenderOutput, RenderError> {
    let start = Instant::now();
    settings.check()?;
    let pixel_count = settings.width * settings.height;
    let per_pass = settings.samples_per_pass();
    // Pixels per batch: all of them, unless one sample of every pixel exceeds a batch.
    let batch_pixels = pixel_count.min(settings.paths_per_batch);
    let (mut backend, device_name) = match device {
        Device::Gpu => {
            let context = gpu.ok_or(GpuError::NoAdapter)?;
            let capacity = (batch_pixels * per_pass).max(1);
            let mut wavefront = wavefront::Wavefront::new(context, scene, settings.width, settings.height, capacity)?;
            if settings.profile_stages {
                wavefront.enable_profiling(context, settings.max_depth)?;
            }
            (Backend::Gpu { context, wavefront: Box::new(wavefront) }, format!("{} ({:?})", context.adapter_info.name, context.adapter_info.backend))
        }
        Device::Cpu => (
            Backend::Cpu { film: vec![FilmPixel::default(); pixel_count as usize], rays: RayCounts::default() },
            format!("CPU reference, {} threads", rayon::current_num_threads()),
        ),
    };
    let footprint_spread = scene.footprint_spread(settings.height, settings.spp);
    let adaptive = settings.adaptive;
    let mut controller = adaptive::Controller::new(adaptive);
    // Every pixel takes this many samples; adaptive sampling decides on the rest.
    let uniform_spp = match adaptive.mode {
        AdaptiveMode::Off => settings.spp,
        _ => adaptive.min_spp.min(settings.spp),
    };
    let mut state = Driver { spp: 0, passes: 0, camera_rays: 0, time_to_first_pass: Duration::ZERO, last_pass: Duration::ZERO, decision: None };
    let pass_template = PassParams { width: settings.width, height: settings.height, max_depth: settings.max_depth, seed: settings.seed, footprint_spread, ..Default::default() };
    // The GPU's queues hold a batch of this many paths; the CPU's batches are as large as needed.
    let capacity = match &backend {
        Backend::Gpu { wavefront, .. } => Some(wavefront.queue_capacity),
        Backend::Cpu { .. } => None,
    };
    let out_of_time = |state: &Driver| settings.time_limit.is_some_and(|limit| state.passes > 0 && start.elapsed() + state.last_pass > limit);
    // Uniform passes: from one sample, doubling up to a full batch, so a first image comes fast.
    while state.spp < uniform_spp && !out_of_time(&state) {
        let pass_start = Instant::now();
        let samples = per_pass.min(1 << state.passes.min(31)).min(uniform_spp - state.spp);
        let mut first_pixel = 0;
        while first_pixel < pixel_count {
            let count = batch_pixels.min(pixel_count - first_pixel);
            let pass = PassParams { first_sample: state.spp, samples_per_pixel: samples, first_pixel, pixel_count: count, path_count: count * samples, queue_capacity: capacity.unwrap_or(count * samples), ..pass_template };
            backend.submit(scene, &pass, &[])?;
            state.camera_rays += pass.path_count as u64;
            first_pixel += count;
        }
        backend.wait()?;
        state.spp += samples;
        state.end_pass(pass_start, start);
        progress(&state.progress(settings, start));
    }
    // Adaptive passes: the pixels that still need samples, each from its own next sample index.
    while adaptive.mode != AdaptiveMode::Off && !out_of_time(&state) {
        let pass_start = Instant::now();
        let film = backend.film()?;
        let decision = controller.decide(&film, settings.width, settings.height, settings.spp);
        let mut list: Vec<[u32; 2]> = decision.active.iter().map(|&p| [p, film[p as usize].sample_count + film[p as usize].dropped]).collect();
        state.decision = Some(decision);
        if list.is_empty() {
            break;
        }
        // A quarter more samples than the active pixels hold on average (at least the minimum
        // batch), and enough to keep a pass's paths from falling below MIN_ADAPTIVE_PASS_PATHS
        // (or four samples a pixel of the image), whose fixed cost (some forty dispatches and a
        // readback) would otherwise dominate once few pixels remain. A pixel that would pass the
        // maximum takes what it has left, in a batch with the others that have as much left
        // (most active pixels hold the same count).
        let taken: u64 = list.iter().map(|e| e[1] as u64).sum();
        let samples = ((taken / list.len() as u64 / 4) as u32).max(adaptive.min_spp / 2).max(MIN_ADAPTIVE_PASS_PATHS.min(4 * pixel_count) / list.len() as u32).clamp(1, MAX_SAMPLES_PER_PASS);
        let share = |e: &[u32; 2]| samples.min(settings.spp - e[1]);
        list.sort_by_key(|e| std::cmp::Reverse(share(e)));
        backend.set_pixel_list(&list);
        let mut first = 0;
        while first < list.len() as u32 {
            let samples = share(&list[first as usize]);
            let same = list[first as usize..].iter().take_while(|e| share(e) == samples).count() as u32;
            let per_batch = (capacity.unwrap_or(u32::MAX).min(settings.paths_per_batch) / samples).max(1);
            let count = per_batch.min(same);
            let pass = PassParams { samples_per_pixel: samples, first_pixel: first, pixel_count: count, path_count: count * samples, queue_capacity: capacity.unwrap_or(count * samples), listed_pixels: 1, ..pass_template };
            backend.submit(scene, &pass, &list)?;
            state.camera_rays += pass.path_count as u64;
            first += count;
        }
        backend.wait()?;
        state.spp = state.spp.max(list.iter().map(|e| e[1] + share(e)).max().unwrap_or(0));
        state.end_pass(pass_start, start);
        progress(&state.progress(settings, start));
    }
    let camera_rays = state.camera_rays;
    let (film, rays, stage_times) = match backend {
        Backend::Gpu { context, wavefront } => {
            let counters = wavefront.read_counters(context)?;
            let join = |v: [u32; 2]| v[0] as u64 | (v[1] as u64) << 32;
            let rays = RayCounts { camera: camera_rays, extension: join(counters.extension_rays), shadow: join(counters.shadow_rays) };
            (wavefront.read_film(context)?, rays, wavefront.stage_times())
        }
        Backend::Cpu { film, rays } => (film, rays, None),
    };
    let dropped_samples = film.iter().map(|p| p.dropped as u64).sum();
    // The image of the samples no decision saw.
    let film = if adaptive.unbiased && adaptive.mode != AdaptiveMode::Off { film.iter().map(|p| adaptive::half(p, false)).collect() } else { film };
    Ok(RenderOutput {
        width: settings.width,
        height: settings.height,
        film,
        spp: state.spp,
        passes: state.passes,
        elapsed: start.elapsed(),
        time_to_first_pass: state.time_to_first_pass,
        rays,
        dropped_samples,
        device_name,
        stage_times,
    })
}
