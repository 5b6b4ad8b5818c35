//! The progressive driver: passes of samples until the sample count or the time limit is reached,
//! on the GPU wavefront (`wavefront`) or the CPU reference (`crate::cpu`), into the same film.

pub mod host_memory;
pub mod adaptive;
pub mod checkpoint;
pub mod confidence;
pub mod job;
pub mod kajiya;
pub mod part;
pub mod refine;
pub mod region;
pub mod settings;
pub mod tiles;
pub mod wavefront;
pub mod whitted;

use crate::cpu;
use crate::cpu::wavefront::RayCounts;
use crate::device_data::layouts::{FilmPixel, LIST_SAMPLES, ListedSample, PassParams};
use crate::gpu::shader::ShaderFiles;
use crate::gpu::{GpuContext, GpuError};
use adaptive::{AdaptiveMode, AdaptiveSettings};
use crate::device_data::scene_data::SceneData;
use std::borrow::{Borrow, Cow};
use tiles::Tile;
use std::time::{Duration, Instant};

crate::choices! {
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Device {
        Gpu = "gpu",
        Cpu = "cpu",
    }
}

/// The longest path a render may ask for, in bounces.
pub const MAX_DEPTH: u32 = 1000;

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
    /// Time every GPU dispatch with timestamp queries (costs a readback per batch): per stage
    /// for the wavefront, as a whole for the megakernel.
    pub profile_stages: bool,
    /// How the GPU traces a batch: by stages over queues, or by one megakernel.
    pub integrator: wavefront::Integrator,
    /// Which pixels get samples past the first ones; with a mode on, `spp` is the most a pixel
    /// takes.
    pub adaptive: AdaptiveSettings,
    /// Where the shaders come from: embedded in the binary, or a folder on disk (`--shaders`).
    pub shaders: ShaderFiles,
    /// Only the sample indices first..end of the render's `spp` (one machine's share of a render
    /// split across machines, `part::merge` joins them); None: all of them.
    pub range: Option<[u32; 2]>,
    /// The most pixels a film tile holds (`tiles`); None: as many as the device allows (on the
    /// GPU, one storage binding's worth; on the CPU, the whole image). The image does not
    /// depend on it.
    pub tile_pixels: Option<u32>,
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
            integrator: wavefront::Integrator::Auto,
            profile_stages: false,
            adaptive: AdaptiveSettings::default(),
            shaders: ShaderFiles::Embedded,
            range: None,
            tile_pixels: None,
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
    pub pixels: u32,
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
    /// From the start of `render` to the start of the first pass: device setup and shader
    /// compilation.
    pub setup: Duration,
    pub rays: RayCounts,
    /// Samples left out of the image because they were NaN, infinite or above 2^62.
    pub dropped_samples: u64,
    pub device_name: String,
    /// The film tiles each pass rendered in turn (1 where the device held the whole film, and
    /// for the refining modes, whose film is the host's).
    pub tiles: u32,
    /// Host time of the film tiles' uploads and readbacks, where the film is in several tiles
    /// (the GPU waits for them).
    pub tile_copies: Duration,
    /// What the user must know about the image: a refining mode that stopped short of its
    /// settings (the host's memory could not hold its next round).
    pub warnings: Vec<String>,
    /// GPU time per stage (in `wavefront::STAGES` order), where `profile_stages` asked for it
    /// and the wavefront ran.
    pub stage_times: Option<[Duration; 8]>,
    /// GPU time of every dispatch, where `profile_stages` asked for it (either integrator).
    pub gpu_time: Option<Duration>,
    /// Host time of the adaptive modes' decisions, which no GPU timestamp sees: the film read
    /// back, the controller's decision and the pixel list, or the refining modes' planning of
    /// their sample lists and their absorbing of what was traced.
    pub adaptive_overhead: Duration,
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error("invalid settings: {0}")]
    Settings(String),
}

enum Backend<'a> {
    /// `host_film` holds the whole film where the GPU holds one tile of it at a time; None
    /// where the GPU holds it all (one tile, no copies).
    Gpu { context: &'a GpuContext, wavefront: Box<wavefront::Wavefront>, host_film: Option<Vec<FilmPixel>> },
    Cpu { film: Vec<FilmPixel>, rays: RayCounts },
}

impl Backend<'_> {
    fn submit(&mut self, scene: &SceneData, pass: &PassParams, pixel_list: &[[u32; 2]]) -> Result<(), GpuError> {
        match self {
            Backend::Gpu { context, wavefront, .. } => wavefront.submit_batch(context, pass),
            Backend::Cpu { film, rays } => {
                *rays += cpu::render_pass(scene, pass, pixel_list, &mut film[pass.tile_first_pixel as usize..]).rays;
                Ok(())
            }
        }
    }

    /// Before a tile's batches: the GPU's film becomes the tile's, where it holds one at a time.
    /// The time the copy took (the GPU is idle: the last tile was read back).
    fn begin_tile(&mut self, tile: Tile) -> Result<Duration, GpuError> {
        if let Backend::Gpu { context, wavefront, host_film: Some(film) } = self {
            let start = Instant::now();
            wavefront.upload_tile(context, &film[tile.range()])?;
            return Ok(start.elapsed());
        }
        Ok(Duration::ZERO)
    }

    /// After them: the tile's film back into the host's, once the GPU has done the tile. The time
    /// the copy took.
    fn end_tile(&mut self, tile: Tile) -> Result<Duration, GpuError> {
        if let Backend::Gpu { context, wavefront, host_film: Some(film) } = self {
            context.wait()?;
            let start = Instant::now();
            wavefront.download_tile(context, &mut film[tile.range()])?;
            return Ok(start.elapsed());
        }
        Ok(Duration::ZERO)
    }

    fn wait(&self) -> Result<(), GpuError> {
        match self {
            Backend::Gpu { context, .. } => context.wait(),
            Backend::Cpu { .. } => Ok(()),
        }
    }

    /// The whole film: the host's, or read back from the GPU.
    fn film(&self) -> Result<Cow<'_, [FilmPixel]>, GpuError> {
        match self {
            Backend::Gpu { host_film: Some(film), .. } | Backend::Cpu { film, .. } => Ok(Cow::Borrowed(film)),
            Backend::Gpu { context, wavefront, host_film: None } => wavefront.read_film(context).map(Cow::Owned),
        }
    }

    fn into_film(self) -> Result<Vec<FilmPixel>, GpuError> {
        match self {
            Backend::Gpu { host_film: Some(film), .. } | Backend::Cpu { film, .. } => Ok(film),
            Backend::Gpu { context, wavefront, host_film: None } => wavefront.read_film(context),
        }
    }

    /// Replaces the whole film (a resumed render's).
    fn write_film(&mut self, film: &[FilmPixel]) {
        match self {
            Backend::Gpu { host_film: Some(held), .. } | Backend::Cpu { film: held, .. } => held.copy_from_slice(film),
            Backend::Gpu { context, wavefront, host_film: None } => wavefront.write_film(context, film),
        }
    }

    /// Empties the film and the ray counters.
    fn clear(&mut self) {
        match self {
            Backend::Gpu { context, wavefront, host_film } => {
                wavefront.clear_film(context);
                if let Some(film) = host_film {
                    film.fill(FilmPixel::default());
                }
            }
            Backend::Cpu { film, rays } => {
                film.fill(FilmPixel::default());
                *rays = RayCounts::default();
            }
        }
    }

    /// The radiance of each listed sample (a refining mode's round), in batches of at most
    /// `capacity` paths.
    fn trace_samples(&mut self, scene: &SceneData, template: &PassParams, samples: &[ListedSample]) -> Result<Vec<glam::Vec3>, GpuError> {
        let pass = |count: usize| PassParams {
            samples_per_pixel: 1,
            first_pixel: 0,
            pixel_count: count as u32,
            path_count: count as u32,
            listed_pixels: LIST_SAMPLES,
            ..*template
        };
        match self {
            Backend::Gpu { context, wavefront, .. } => {
                let mut out = Vec::with_capacity(samples.len());
                for chunk in samples.chunks(wavefront.queue_capacity as usize) {
                    wavefront.set_sample_list(context, chunk);
                    wavefront.submit_batch(context, &pass(chunk.len()))?;
                    out.extend(wavefront.read_paths(context, chunk.len() as u32)?.iter().map(|p| glam::Vec3::from(p.radiance) * p.filter_weight));
                }
                Ok(out)
            }
            Backend::Cpu { rays, .. } => {
                let (values, counts) = cpu::trace_samples(scene, &pass(samples.len()), samples);
                *rays += counts;
                Ok(values)
            }
        }
    }

    fn set_pixel_list(&self, pixels: &[[u32; 2]]) {
        if let Backend::Gpu { context, wavefront, .. } = self {
            wavefront.set_pixel_list(context, pixels);
        }
    }
}

/// Where the passes stand.
#[derive(Default)]
struct Driver {
    /// The most samples any pixel holds.
    spp: u32,
    passes: u32,
    camera_rays: u64,
    time_to_first_pass: Duration,
    setup: Duration,
    last_pass: Duration,
    decision: Option<adaptive::Decision>,
    /// Host time spent deciding where samples go (`RenderOutput::adaptive_overhead`).
    adaptive_overhead: Duration,
    /// Host time spent copying film tiles (`RenderOutput::tile_copies`).
    tile_copies: Duration,
}

impl Driver {
    fn end_pass(&mut self, pass_start: Instant, start: Instant) {
        self.passes += 1;
        self.last_pass = pass_start.elapsed();
        if self.passes == 1 {
            self.time_to_first_pass = start.elapsed();
            self.setup = self.time_to_first_pass - self.last_pass;
        }
    }

    fn progress(&self, settings: &RenderSettings, start: Instant) -> Progress {
        let pixels = settings.width * settings.height;
        let convergence = self.decision.as_ref().map(|d| Convergence { converged: d.converged as f64 / pixels as f64, worst: d.worst });
        Progress { passes: self.passes, spp: self.spp, target_spp: settings.spp, pixels, elapsed: start.elapsed(), convergence }
    }
}

impl RenderSettings {
    pub fn check(&self) -> Result<(), RenderError> {
        let err = |m: String| Err(RenderError::Settings(m));
        if self.width == 0 || self.height == 0 {
            return err(format!("image size {}x{} is empty", self.width, self.height));
        }
        if self.width as u64 * self.height as u64 > 1 << 28 {
            let pixels = self.width as u64 * self.height as u64;
            let film = pixels as f64 * size_of::<FilmPixel>() as f64 / (1u64 << 30) as f64;
            return err(format!("image size {}x{} is {pixels} pixels, more than 2^28: its film alone would need {film:.0} GiB", self.width, self.height));
        }
        if self.spp == 0 {
            return err("--spp must be at least 1".into());
        }
        if self.paths_per_batch == 0 || self.paths_per_batch > MAX_PATHS_PER_BATCH {
            return err(format!("paths per batch must be in 1..={MAX_PATHS_PER_BATCH}"));
        }
        if self.tile_pixels == Some(0) {
            return err("--tile-pixels must be at least 1".into());
        }
        if self.max_depth > MAX_DEPTH {
            return err(format!("--max-depth above {MAX_DEPTH} is not useful"));
        }
        // Refused before anything is allocated, where the system says how much memory is left.
        let (host_bytes, what) = host_memory::render_bytes(self);
        if let Some(available) = host_memory::available()
            && host_bytes > available
        {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            let advice = match self.adaptive.mode {
                AdaptiveMode::Kajiya => "lower --spp or the image size",
                AdaptiveMode::Whitted => "lower --min-spp or the image size",
                _ => "render a smaller image",
            };
            return err(format!(
                "a {}x{} image needs about {:.1} GiB of host memory ({what}), more than the {:.1} GiB this process may still take; {advice}",
                self.width,
                self.height,
                gib(host_bytes),
                gib(available)
            ));
        }
        // Also when sampling is uniform: a bad value in the file is an error, not a value ignored.
        self.adaptive.check()?;
        if let Some([first, end]) = self.range {
            if !(first < end && end <= self.spp) {
                return err(format!("the sample range {first}..{end} must be non-empty and within the render's {} samples per pixel", self.spp));
            }
            if self.adaptive.mode != AdaptiveMode::Off {
                return err("a sample range needs uniform sampling (adaptive sampling decides from all of a pixel's samples)".into());
            }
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
    let mut renderer = Renderer::new(scene, settings, device, gpu)?;
    while renderer.pass()? {
        progress(&renderer.progress());
    }
    renderer.finish()
}

/// A progressive render, one pass at a time: the image so far can be read between passes, the
/// render restarted (after a shader reload) or stopped early, and what it holds is kept.
pub struct Renderer<'a, S: Borrow<SceneData>> {
    /// Borrowed by `render`, owned where the renderer outlives the scene it was made from.
    scene: S,
    settings: RenderSettings,
    backend: Backend<'a>,
    device_name: String,
    controller: adaptive::Controller,
    /// Every pixel takes this many samples; adaptive sampling decides on the rest.
    uniform_spp: u32,
    state: Driver,
    pass_template: PassParams,
    /// The GPU's queues hold a batch of this many paths; the CPU's batches are as large as needed.
    capacity: Option<u32>,
    per_pass: u32,
    /// Pixels per batch: all of a tile's, unless one sample of each exceeds a batch.
    batch_pixels: u32,
    /// The film's tiles, which every pass renders in turn (one where the device holds it all).
    tiles: Vec<Tile>,
    start: Instant,
    complete: bool,
    /// Whitted's or Kajiya's refinement, where the mode is one of them.
    refinement: Option<refine::Refinement>,
}

fn new_refinement(settings: &RenderSettings) -> Option<refine::Refinement> {
    let a = settings.adaptive;
    match a.mode {
        AdaptiveMode::Whitted => Some(refine::Refinement::Whitted(whitted::Whitted::new(settings.width, settings.height, a.split_depth, a.min_spp, a.contrast))),
        AdaptiveMode::Kajiya => Some(refine::Refinement::Kajiya(kajiya::Kajiya::new(settings.width, settings.height, a, settings.spp))),
        _ => None,
    }
}

impl<'a, S: Borrow<SceneData>> Renderer<'a, S> {
    pub fn new(scene: S, settings: &RenderSettings, device: Device, gpu: Option<&'a GpuContext>) -> Result<Renderer<'a, S>, RenderError> {
        let start = Instant::now();
        let data = scene.borrow();
        settings.check()?;
        let pixel_count = settings.width * settings.height;
        let per_pass = settings.samples_per_pass();
        let most_tile_pixels = match (device, gpu) {
            (Device::Gpu, Some(context)) => wavefront::Wavefront::most_film_pixels(context),
            _ => u32::MAX,
        };
        // The refining modes keep their film on the host (`refine`): the GPU holds none of it.
        let refines = settings.adaptive.mode.refines();
        let most_tile_pixels = if refines { u32::MAX } else { most_tile_pixels.min(settings.tile_pixels.unwrap_or(u32::MAX)) };
        let tiles = tiles::film_tiles(pixel_count, most_tile_pixels);
        let tile_pixels = tiles[0].pixel_count;
        let batch_pixels = tile_pixels.min(settings.paths_per_batch);
        let whole_film = || vec![FilmPixel::default(); pixel_count as usize];
        let (backend, device_name) = match device {
            Device::Gpu => {
                let context = gpu.ok_or(GpuError::NoAdapter)?;
                let capacity = (batch_pixels * per_pass).max(1);
                let film_pixels = if refines { 1 } else { tile_pixels };
                let integrator = settings.integrator.resolve(context.adapter_info.device_type);
                let mut wavefront = wavefront::Wavefront::new(context, data, &settings.shaders, film_pixels, capacity, integrator)?;
                if settings.profile_stages {
                    wavefront.enable_profiling(context, settings.max_depth)?;
                }
                let host_film = (tiles.len() > 1).then(whole_film);
                (Backend::Gpu { context, wavefront: Box::new(wavefront), host_film }, format!("{}; the {} integrator", context.describe(), integrator.name()))
            }
            Device::Cpu => (Backend::Cpu { film: whole_film(), rays: RayCounts::default() }, format!("CPU reference, {} threads", rayon::current_num_threads())),
        };
        let adaptive = settings.adaptive;
        let [first_sample, end_sample] = settings.range.unwrap_or([0, settings.spp]);
        let uniform_spp = match adaptive.mode {
            AdaptiveMode::Off => end_sample - first_sample,
            mode if mode.refines() => 0,
            _ => adaptive.min_spp.min(settings.spp),
        };
        let footprint_spread = data.footprint_spread(settings.height, settings.spp);
        let pass_template = PassParams { width: settings.width, height: settings.height, max_depth: settings.max_depth, seed: settings.seed, footprint_spread, first_sample, ..Default::default() };
        let capacity = match &backend {
            Backend::Gpu { wavefront, .. } => Some(wavefront.queue_capacity),
            Backend::Cpu { .. } => None,
        };
        Ok(Renderer {
            scene,
            settings: settings.clone(),
            backend,
            device_name,
            controller: adaptive::Controller::new(adaptive),
            uniform_spp,
            state: Driver::default(),
            pass_template,
            capacity,
            per_pass,
            batch_pixels,
            tiles,
            start,
            complete: false,
            refinement: new_refinement(settings),
        })
    }

    /// Renders the next pass; false (and nothing done) once the render is complete: every pixel
    /// has its samples, adaptive sampling has stopped them all, or the time limit is near.
    pub fn pass(&mut self) -> Result<bool, RenderError> {
        let state = &self.state;
        let out_of_time = self.settings.time_limit.is_some_and(|limit| state.passes > 0 && self.start.elapsed() + state.last_pass > limit);
        let done = if self.complete || out_of_time {
            true
        } else if self.refinement.is_some() {
            !self.refine_pass()?
        } else if self.state.spp < self.uniform_spp {
            self.uniform_pass()?;
            false
        } else if self.settings.adaptive.mode != AdaptiveMode::Off {
            !self.adaptive_pass()?
        } else {
            true
        };
        self.complete = done;
        Ok(!done)
    }

    /// Uniform passes: from one sample, doubling up to a full batch, so a first image comes fast.
    fn uniform_pass(&mut self) -> Result<(), RenderError> {
        let pass_start = Instant::now();
        let state = &mut self.state;
        let samples = self.per_pass.min(1 << state.passes.min(31)).min(self.uniform_spp - state.spp);
        for &tile in &self.tiles {
            state.tile_copies += self.backend.begin_tile(tile)?;
            let mut first_pixel = tile.first_pixel;
            while first_pixel < tile.end() {
                let count = self.batch_pixels.min(tile.end() - first_pixel);
                let pass = PassParams {
                    first_sample: self.pass_template.first_sample + state.spp,
                    samples_per_pixel: samples,
                    first_pixel,
                    pixel_count: count,
                    path_count: count * samples,
                    tile_first_pixel: tile.first_pixel,
                    ..self.pass_template
                };
                self.backend.submit(self.scene.borrow(), &pass, &[])?;
                state.camera_rays += pass.path_count as u64;
                first_pixel += count;
            }
            state.tile_copies += self.backend.end_tile(tile)?;
        }
        self.backend.wait()?;
        state.spp += samples;
        state.end_pass(pass_start, self.start);
        Ok(())
    }

    /// Adaptive passes: the pixels that still need samples, each from its own next sample
    /// index. False when none does.
    fn adaptive_pass(&mut self) -> Result<bool, RenderError> {
        let pass_start = Instant::now();
        let settings = &self.settings;
        let pixel_count = settings.width * settings.height;
        let film = self.backend.film()?;
        let decision = self.controller.decide(&film, settings.width, settings.height, settings.spp);
        let mut list: Vec<[u32; 2]> = decision.active.iter().map(|&p| [p, film[p as usize].sample_count + film[p as usize].dropped]).collect();
        drop(film);
        self.state.decision = Some(decision);
        if list.is_empty() {
            self.state.adaptive_overhead += pass_start.elapsed();
            return Ok(false);
        }
        // A quarter more samples than the active pixels hold on average (at least the minimum
        // batch), and enough to keep a pass's paths from falling below MIN_ADAPTIVE_PASS_PATHS
        // (or four samples a pixel of the image), whose fixed cost (some forty dispatches and a
        // readback) would otherwise dominate once few pixels remain. A pixel that would pass the
        // maximum takes what it has left, in a batch with the others that have as much left
        // (most active pixels hold the same count).
        let min_spp = settings.adaptive.min_spp;
        let taken: u64 = list.iter().map(|e| e[1] as u64).sum();
        let samples = ((taken / list.len() as u64 / 4) as u32).max(min_spp / 2).max(MIN_ADAPTIVE_PASS_PATHS.min(4 * pixel_count) / list.len() as u32).clamp(1, MAX_SAMPLES_PER_PASS);
        let share = |e: &[u32; 2]| samples.min(settings.spp - e[1]);
        // Tile by tile, each tile's pixels in batches of equal shares.
        let tile_of = |e: &[u32; 2]| self.tiles.partition_point(|t| t.end() <= e[0]);
        list.sort_by_key(|e| (tile_of(e), std::cmp::Reverse(share(e))));
        self.state.adaptive_overhead += pass_start.elapsed();
        let mut rest = list.as_slice();
        for &tile in &self.tiles {
            let in_tile = rest.iter().take_while(|e| tile.contains(e[0])).count();
            let tile_list;
            (tile_list, rest) = rest.split_at(in_tile);
            if tile_list.is_empty() {
                continue;
            }
            self.state.tile_copies += self.backend.begin_tile(tile)?;
            self.backend.set_pixel_list(tile_list);
            let mut first = 0;
            while first < tile_list.len() as u32 {
                let samples = share(&tile_list[first as usize]);
                let same = tile_list[first as usize..].iter().take_while(|e| share(e) == samples).count() as u32;
                let per_batch = (self.capacity.unwrap_or(u32::MAX).min(settings.paths_per_batch) / samples).max(1);
                let count = per_batch.min(same);
                let pass = PassParams {
                    samples_per_pixel: samples,
                    first_pixel: first,
                    pixel_count: count,
                    path_count: count * samples,
                    listed_pixels: 1,
                    tile_first_pixel: tile.first_pixel,
                    ..self.pass_template
                };
                self.backend.submit(self.scene.borrow(), &pass, tile_list)?;
                self.state.camera_rays += pass.path_count as u64;
                first += count;
            }
            self.state.tile_copies += self.backend.end_tile(tile)?;
        }
        self.backend.wait()?;
        self.state.spp = self.state.spp.max(list.iter().map(|e| e[1] + share(e)).max().unwrap_or(0));
        self.state.end_pass(pass_start, self.start);
        Ok(true)
    }

    /// A round of Whitted's or Kajiya's refinement; false when the scheme is done.
    fn refine_pass(&mut self) -> Result<bool, RenderError> {
        let pass_start = Instant::now();
        let Some(refinement) = self.refinement.as_mut() else { return Ok(false) };
        let scene = self.scene.borrow();
        let samples = refinement.next_samples(&scene.choices().sampler, self.settings.seed);
        self.state.adaptive_overhead += pass_start.elapsed();
        if samples.is_empty() {
            return Ok(false);
        }
        let values = self.backend.trace_samples(scene, &self.pass_template, &samples)?;
        let absorb_start = Instant::now();
        refinement.absorb(&values);
        self.state.adaptive_overhead += absorb_start.elapsed();
        self.state.camera_rays += samples.len() as u64;
        self.state.spp = refinement.spp();
        // No worst ratio is kept.
        self.state.decision = refinement.converged().map(|converged| adaptive::Decision { active: Vec::new(), converged, worst: 0.0 });
        self.state.end_pass(pass_start, self.start);
        Ok(true)
    }

    /// The film the device holds, or the refinement's estimate.
    fn current_film(&self) -> Result<Cow<'_, [FilmPixel]>, GpuError> {
        match &self.refinement {
            Some(r) => Ok(Cow::Owned(r.film())),
            None => self.backend.film(),
        }
    }

    /// The film tiles each pass renders in turn.
    pub fn tiles(&self) -> &[Tile] {
        &self.tiles
    }

    /// Whitted's squares or Kajiya's leaves, where the mode refines.
    pub fn regions(&self) -> Option<Vec<region::Region>> {
        self.refinement.as_ref().map(|r| r.regions())
    }

    pub fn progress(&self) -> Progress {
        self.state.progress(&self.settings, self.start)
    }

    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// The image so far, as `finish` would output it.
    pub fn film(&self) -> Result<Vec<FilmPixel>, RenderError> {
        Ok(output_film(&self.settings, self.current_film()?.into_owned()))
    }

    /// The film as it stands, with what made it (`provenance`): a checkpoint, or a part of a
    /// render split by sample ranges.
    pub fn part(&self, provenance: &str) -> Result<part::Part, RenderError> {
        let first_sample = self.pass_template.first_sample;
        let header = part::PartHeader {
            provenance: provenance.into(),
            width: self.settings.width,
            height: self.settings.height,
            first_sample,
            end_sample: first_sample + self.state.spp,
            passes: self.state.passes,
        };
        Ok(part::Part { header, film: self.current_film()?.into_owned() })
    }

    /// Goes on from a checkpoint of this render (same scene, settings and first sample; the
    /// caller checks the provenance): its film and its place in the pass schedule, so the
    /// finished image is the one an uninterrupted render makes, bit for bit. The confidence,
    /// halves and rmse modes decide from the film alone; the contrast mode's one decision, and
    /// the refining modes' corners and trees, are not in a checkpoint.
    pub fn resume(&mut self, checkpoint: &part::Part) -> Result<(), RenderError> {
        let h = &checkpoint.header;
        let taken = h.end_sample - h.first_sample;
        let mode = self.settings.adaptive.mode;
        let most = if mode == AdaptiveMode::Off { self.uniform_spp } else { self.settings.spp };
        if (h.width, h.height) != (self.settings.width, self.settings.height) || h.first_sample != self.pass_template.first_sample || taken > most {
            return Err(RenderError::Settings(format!(
                "the checkpoint holds samples {}..{} of a {}x{} image, which this render of samples {}..{} at {}x{} does not continue",
                h.first_sample, h.end_sample, h.width, h.height, self.pass_template.first_sample, self.pass_template.first_sample + most, self.settings.width, self.settings.height
            )));
        }
        if mode.refines() || mode == AdaptiveMode::Contrast {
            return Err(RenderError::Settings(format!("the {mode:?} mode keeps state a checkpoint does not hold: it cannot be resumed").to_lowercase()));
        }
        self.backend.write_film(&checkpoint.film);
        (self.state.spp, self.state.passes) = (taken, h.passes);
        Ok(())
    }

    /// Starts again from no samples (the clock too), with the same scene and settings.
    pub fn restart(&mut self) -> Result<(), RenderError> {
        self.backend.clear();
        self.state = Driver::default();
        self.controller = adaptive::Controller::new(self.settings.adaptive);
        self.start = Instant::now();
        self.complete = false;
        self.refinement = new_refinement(&self.settings);
        Ok(())
    }

    /// Recomposes and recreates the GPU pipelines whose sources include one of `changed` (paths
    /// under the shader folder) and, where all of them succeed, swaps them in and restarts the
    /// render; where one fails, the old pipelines stay. The number of pipelines replaced (none
    /// on the CPU, which has no shaders).
    pub fn reload_shaders(&mut self, changed: &[String]) -> Result<usize, RenderError> {
        let replaced = match &mut self.backend {
            Backend::Gpu { context, wavefront, .. } => wavefront.reload(context, &self.settings.shaders, changed)?,
            Backend::Cpu { .. } => 0,
        };
        if replaced > 0 {
            self.restart()?;
        }
        Ok(replaced)
    }

    pub fn finish(self) -> Result<RenderOutput, RenderError> {
        let camera_rays = self.state.camera_rays;
        let (rays, stage_times, gpu_time) = match &self.backend {
            Backend::Gpu { context, wavefront, .. } => {
                let counters = wavefront.read_counters(context)?;
                let join = |v: [u32; 2]| v[0] as u64 | (v[1] as u64) << 32;
                let rays = RayCounts { camera: camera_rays, extension: join(counters.extension_rays), shadow: join(counters.shadow_rays) };
                (rays, wavefront.stage_times(), wavefront.gpu_time())
            }
            Backend::Cpu { rays, .. } => (*rays, None, None),
        };
        let warnings = self.refinement.as_ref().and_then(|r| r.stopped_short()).map(String::from).into_iter().collect();
        // The film moves out (no copy of an 8K film's 2.65 GiB).
        let film = match &self.refinement {
            Some(r) => r.film(),
            None => self.backend.into_film()?,
        };
        let dropped_samples = film.iter().map(|p| p.dropped as u64).sum();
        Ok(RenderOutput {
            width: self.settings.width,
            height: self.settings.height,
            film: output_film(&self.settings, film),
            spp: self.state.spp,
            passes: self.state.passes,
            elapsed: self.start.elapsed(),
            time_to_first_pass: self.state.time_to_first_pass,
            setup: self.state.setup,
            rays,
            dropped_samples,
            device_name: self.device_name,
            tiles: self.tiles.len() as u32,
            tile_copies: self.state.tile_copies,
            warnings,
            stage_times,
            gpu_time,
            adaptive_overhead: self.state.adaptive_overhead,
        })
    }
}

/// The image of the samples no decision saw, where `unbiased` asks for it (in place).
fn output_film(settings: &RenderSettings, mut film: Vec<FilmPixel>) -> Vec<FilmPixel> {
    let adaptive = settings.adaptive;
    // Kajiya's estimate is of its own undecided samples already.
    if adaptive.unbiased && adaptive.mode != AdaptiveMode::Off && !adaptive.mode.refines() {
        film.iter_mut().for_each(|p| *p = adaptive::half(p, false));
    }
    film
}
