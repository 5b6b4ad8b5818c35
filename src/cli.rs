//! The `strata` command's arguments (clap): each subcommand's flags, the render's as the
//! settings file's keys (`render::settings`). `src/main.rs` parses them and dispatches.

use crate::device_data::sampler_data::SamplerKind;
use crate::lab::pictures::WarpKind;
use crate::render::adaptive::{AdaptiveMode, StatisticsLayer};
use crate::render::settings::{Rule, Settings, rule_parser};
use crate::render::{self, Device};
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "strata", version, about = "A progressive Monte Carlo path tracer: WGSL on wgpu, with a CPU reference twin")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Render a scene progressively to EXR (linear f32 RGB) and a PNG preview beside it.
    Render(Box<RenderArgs>),
    /// Measure samples and rays per second on the GPU path and the CPU reference.
    Bench(BenchArgs),
    /// What accuracy costs in time: each scene with each sampler at a ladder of sample counts,
    /// against a cached high-sample reference; a CSV, a README of tables and log-log plots.
    Report(ReportArgs),
    /// Compose and validate every WGSL entry point with naga (errors point into shaders/).
    ValidateShaders,
    /// Draw a sampler's point set (or its periodogram), or a warp applied to a stratified grid.
    Samples(SamplesArgs),
    /// One sheet with every sampler (points and spectrum) and every warp side by side.
    Gallery(GalleryArgs),
    /// Join the parts of a render split by sample ranges (the OUT.strata files of `render
    /// --samples-from A --samples-to B`) into one image, as one render of their samples.
    Merge(MergeArgs),
}

#[derive(Args)]
pub struct MergeArgs {
    /// Part files (.strata) of the same scene and settings, over disjoint sample ranges.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The merged image; the merged part (OUT.strata) goes beside it, so merges can be merged.
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct SamplesArgs {
    /// The sampler whose first COUNT 2D samples of one pixel are drawn.
    #[arg(long, value_parser = crate::choice::parser::<SamplerKind>(), conflicts_with = "warp")]
    pub sampler: Option<SamplerKind>,
    /// The warp to draw, applied to COUNT stratified samples coloured by stratum.
    #[arg(long, value_parser = crate::choice::parser::<WarpKind>())]
    pub warp: Option<WarpKind>,
    #[arg(long, default_value_t = 256, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, 1 << 20)))]
    pub count: u32,
    /// With --sampler: the periodogram (Fourier power spectrum) averaged over 64 pixels instead.
    #[arg(long, requires = "sampler")]
    pub spectrum: bool,
    /// The pixel whose samples are drawn.
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(0, u32::MAX as u64)))]
    pub pixel: u32,
    /// Picture size in pixels.
    #[arg(long, default_value_t = 512, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(16, 16384)))]
    pub size: u32,
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct GalleryArgs {
    /// Tile size in pixels.
    #[arg(long, default_value_t = 256, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(16, 4096)))]
    pub tile: u32,
    #[arg(short, long, value_name = "OUT.png", default_value = "out/gallery.png")]
    pub output: PathBuf,
}

#[derive(Args)]
pub struct RenderArgs {
    /// A .gltf or .glb scene, or a .toml settings file naming one (see scenes/*.toml); the
    /// built-in Cornell box when omitted. Flags override the settings file.
    pub scene: Option<PathBuf>,
    /// What a settings file can say, flag for flag (`render::settings`).
    #[command(flatten)]
    pub settings: Settings,
    /// gpu: the WGSL wavefront (any Vulkan GPU, or lavapipe); cpu: the Rust reference kernel.
    #[arg(long, value_parser = crate::choice::parser::<Device>(), default_value_t = Device::Gpu)]
    pub device: Device,
    /// Per-pixel statistics to add to the EXR as layers: variance (of the mean, per channel),
    /// spp, error (the interval's half-width relative to the mean luminance), comma-separated.
    #[arg(long, value_parser = crate::choice::parser::<StatisticsLayer>(), value_delimiter = ',')]
    pub layers: Vec<StatisticsLayer>,
    /// Write heat maps of samples per pixel (OUT.spp.png) and of the estimated error
    /// (OUT.error.png) beside the image, and under whitted or kajiya the squares or leaves each
    /// pixel was split into (OUT.split.png).
    #[arg(long)]
    pub maps: bool,
    /// Output EXR; the PNG preview goes beside it (default: out/<scene name>.exr).
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Keep rendering while the shaders (and the scene and settings files) change: each change
    /// reloads what it touches and starts the image again; an error leaves the previous version
    /// rendering. Ctrl-C writes the image and stops. Reads the shaders from --shaders.
    #[arg(long)]
    pub watch: bool,
    /// Read the shaders from this folder instead of the copies built into the binary [default
    /// with --watch: ./shaders, else the source tree's].
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<PathBuf>,
    /// With --watch, rewrite the image this often while it converges, so an image viewer that
    /// reloads its files shows the progress.
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0, allow_negative_numbers = true, value_parser = rule_parser::<f64>(Rule::Seconds))]
    pub write_every: f64,
    /// Render only the sample indices from A (with --samples-to B) of the render's --spp (default
    /// B): one machine's share of a render split across machines. Writes OUT.strata beside the
    /// image for `strata merge`.
    #[arg(long, value_name = "A", requires = "samples_to", allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(0, u32::MAX as u64)))]
    pub samples_from: Option<u32>,
    /// The end (exclusive) of the sample range of --samples-from.
    #[arg(long, value_name = "B", requires = "samples_from", allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub samples_to: Option<u32>,
    /// Render part I of N of the --spp samples (0 <= I < N; each a range of about spp/N samples,
    /// together all of them): a batch system's task index in, OUT.strata out.
    #[arg(long, value_name = "I/N", conflicts_with_all = ["samples_from", "samples_to"])]
    pub part: Option<String>,
    /// Write a checkpoint (OUT.strata, atomically: a crash while writing keeps the last one) this
    /// often, and when the render ends or is interrupted.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true, value_parser = rule_parser::<f64>(Rule::Seconds))]
    pub checkpoint_every: Option<f64>,
    /// Go on from a checkpoint of the same scene and settings: the finished image is the one an
    /// uninterrupted render makes, bit for bit.
    #[arg(long, value_name = "CHECKPOINT.strata")]
    pub resume: Option<PathBuf>,
}

#[derive(Args)]
pub struct BenchArgs {
    /// Scene (default: the built-in Cornell box).
    pub scene: Option<PathBuf>,
    #[arg(long, default_value_t = 256, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub width: u32,
    #[arg(long, default_value_t = 256, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub height: u32,
    #[arg(long, default_value_t = 8, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(0, render::MAX_DEPTH as u64)))]
    pub max_depth: u32,
    /// Samples per pixel of each timed GPU render.
    #[arg(long, default_value_t = 64, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub spp: u32,
    /// Samples per pixel of the CPU reference render.
    #[arg(long, default_value_t = 8, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub cpu_spp: u32,
    /// The scene adaptive sampling is measured on (uniform against adaptive, equal time and
    /// equal error).
    #[arg(long, default_value = "scenes/mixed-difficulty.toml")]
    pub adaptive_scene: PathBuf,
    /// Run only this part of the bench [default: all of them].
    #[arg(long, value_enum)]
    pub only: Option<BenchPart>,
    /// A Python with Mitsuba 3 installed: the peer part renders the scene with it too (`cargo
    /// xtask bench --peer mitsuba` sets one up).
    #[arg(long, value_name = "PYTHON")]
    pub peer_python: Option<PathBuf>,
    /// The stages part alternates the built-in shaders with this folder's (a shader change
    /// measured without a rebuild, in the same minutes: this host's speed drifts) and prints
    /// each stage's median time with both and their ratio.
    #[arg(long, value_name = "DIR")]
    pub compare_shaders: Option<PathBuf>,
    /// Rounds of the stages and lights parts (each round renders once with each set of shaders,
    /// or each light selection).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, 1000)))]
    pub rounds: u32,
}

#[derive(Args)]
pub struct ReportArgs {
    /// Scenes or settings files [default: the built-in Cornell box].
    pub scenes: Vec<PathBuf>,
    /// Where the report goes.
    #[arg(short, long, default_value = "report")]
    pub output: PathBuf,
    #[arg(long, default_value_t = 128, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub width: u32,
    #[arg(long, default_value_t = 128, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub height: u32,
    /// The ladder's last rung (1, 2, 4, ... spp).
    #[arg(long, default_value_t = 256, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub max_spp: u32,
    /// Seconds one configuration's ladder may take; it stops at the first rung past them.
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true, value_parser = rule_parser::<f64>(Rule::Seconds))]
    pub budget: Option<f64>,
    /// Devices, comma-separated.
    #[arg(long, value_parser = crate::choice::parser::<Device>(), value_delimiter = ',', default_values_t = [Device::Gpu, Device::Cpu])]
    pub devices: Vec<Device>,
    /// The GPU's integrators, comma-separated: the first takes every configuration, the others
    /// the samplers' uniform ladders, their times side by side.
    #[arg(long, value_parser = crate::choice::parser::<render::wavefront::Integrator>(), value_delimiter = ',', default_values_t = [render::wavefront::Integrator::Wavefront, render::wavefront::Integrator::Megakernel])]
    pub integrators: Vec<render::wavefront::Integrator>,
    /// Samplers, comma-separated [default: all four].
    #[arg(long, value_parser = crate::choice::parser::<SamplerKind>(), value_delimiter = ',')]
    pub samplers: Vec<SamplerKind>,
    /// Adaptive modes, comma-separated, each with the independent sampler at a ladder of targets
    /// (contrast: of sample counts; whitted: of paths per corner, up to max-spp / 8) [default:
    /// all six: confidence, contrast, halves, rmse, whitted, kajiya].
    #[arg(long, value_parser = crate::choice::parser::<AdaptiveMode>(), value_delimiter = ',')]
    pub modes: Option<Vec<AdaptiveMode>>,
    /// Samples per pixel of the reference.
    #[arg(long, default_value_t = 4096, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(1, u32::MAX as u64)))]
    pub reference_spp: u32,
    /// Samples per pixel of each render of the effect-cost table (0: no table).
    #[arg(long, default_value_t = 64, allow_negative_numbers = true, value_parser = rule_parser::<u32>(Rule::Within(0, u32::MAX as u64)))]
    pub effect_spp: u32,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchPart {
    /// Samples and rays per second, GPU and CPU, and the time to a first image.
    Throughput,
    Samplers,
    Effects,
    Adaptive,
    /// GPU time by wavefront stage.
    Stages,
    /// Strata beside Mitsuba 3 on the same scene (needs --peer-python).
    Peer,
    /// Throughput as the geometry (10k to 1M triangles) and the image (128^2 to 3840x2160, in
    /// film tiles past the device's binding) grow, and what tiles cost.
    Scaling,
    /// Peak host memory of 4K and 8K renders on both devices (each its own process).
    Memory,
    /// BVH builders (the SAH builder's knobs, and the `obvhs` crate's trees): tree cost and
    /// throughput.
    Bvh,
    /// Rays per second beside Embree's `viewer` and `pathtracer` on their Cornell box (needs
    /// Debian's embree-tools).
    Embree,
    /// Light selection by the CDF against the alias table, at 16 to 65536 lights.
    Lights,
}
