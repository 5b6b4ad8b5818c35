//! The progressive driver: passes of samples until the sample count or the time limit is reached,
//! on the GPU wavefront (`wavefront`) or the CPU reference (`crate::cpu`), into the same film.

pub mod distributions;
pub mod features;
pub mod filters;
pub mod confidence;
pub mod job;
pub mod sampler_data;
pub mod scene_data;
pub mod wavefront;

use crate::cpu;
use crate::cpu::wavefront::RayCounts;
use crate::gpu::layouts::{FilmPixel, PassParams};
use crate::gpu::{GpuContext, GpuError};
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
}

/// Large enough to amortize the ~40 dispatches of a batch, small enough for 128 MiB bindings.
pub const DEFAULT_PATHS_PER_BATCH: u32 = 1 << 20;
/// Keeps every queue-driven dispatch under 65535 workgroups of 64 threads.
pub const MAX_PATHS_PER_BATCH: u32 = 1 << 21;
/// The accumulate stage loops over a pixel's samples of a pass, and lavapipe (llvmpipe) stops any
/// shader loop after 65535 iterations (measured by the platform probes in the gpu tests): passes
/// stay far below that.
pub const MAX_SAMPLES_PER_PASS: u32 = 4096;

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
        }
    }
}

/// Progress after each pass, for the progress bar.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub passes: u32,
    pub spp: u32,
    pub target_spp: u32,
    pub elapsed: Duration,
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
    let mut spp = 0;
    let mut passes = 0;
    let mut camera_rays = 0u64;
    let mut time_to_first_pass = Duration::ZERO;
    let mut last_pass = Duration::ZERO;
    while spp < settings.spp {
        if let Some(limit) = settings.time_limit {
            // Do not start a pass that would end past the limit (but always render one).
            if passes > 0 && start.elapsed() + last_pass > limit {
                break;
            }
        }
        let pass_start = Instant::now();
        // Passes start at one sample and double up to a full batch: a first image comes fast.
        let samples = per_pass.min(1 << passes.min(31)).min(settings.spp - spp);
        let mut first_pixel = 0;
        while first_pixel < pixel_count {
            let count = batch_pixels.min(pixel_count - first_pixel);
            let pass = PassParams {
                width: settings.width,
                height: settings.height,
                max_depth: settings.max_depth,
                seed: settings.seed,
                first_sample: spp,
                samples_per_pixel: samples,
                first_pixel,
                pixel_count: count,
                path_count: count * samples,
                queue_capacity: match &backend {
                    Backend::Gpu { wavefront, .. } => wavefront.queue_capacity,
                    Backend::Cpu { .. } => count * samples,
                },
                footprint_spread,
            };
            match &mut backend {
                Backend::Gpu { context, wavefront } => wavefront.submit_batch(context, &pass)?,
                Backend::Cpu { film, rays } => *rays += cpu::render_pass(scene, &pass, film).rays,
            }
            camera_rays += pass.path_count as u64;
            first_pixel += count;
        }
        if let Backend::Gpu { context, .. } = &backend {
            context.wait()?;
        }
        spp += samples;
        passes += 1;
        last_pass = pass_start.elapsed();
        if passes == 1 {
            time_to_first_pass = start.elapsed();
        }
        progress(&Progress { passes, spp, target_spp: settings.spp, elapsed: start.elapsed() });
    }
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
    Ok(RenderOutput {
        width: settings.width,
        height: settings.height,
        film,
        spp,
        passes,
        elapsed: start.elapsed(),
        time_to_first_pass,
        rays,
        dropped_samples,
        device_name,
        stage_times,
    })
}
