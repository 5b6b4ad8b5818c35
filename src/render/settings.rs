//! The render settings file: what glTF cannot say (aperture, shutter, filter, sampler,
//! integrator, effect switches), in TOML beside the scene it names. `strata render dof.toml`
//! renders the glTF file it names with these settings. Every key is also a flag of `strata
//! render` (`flag_of` names it), which overrides the file's value; both are checked by the same
//! rules (`Settings::check`). Every key is known: a misspelt one is an error naming it and the
//! file, never a silently different image.
//!
//! ```toml
//! scene = "cornell-box.gltf"   # relative to this file
//! [camera]
//! name = "main"                # the glTF camera (by camera or node name)
//! aperture_radius = 0.05       # thin lens
//! # f_number = 2.8             # in place of aperture_radius: of the camera's focal length
//! focus_distance = 8.0
//! [shutter]                    # seconds of the glTF animation timeline
//! open = 0.0
//! close = 0.5
//! segments = 8                 # keys of moving geometry (linear motion needs one segment)
//! [film]
//! width = 512
//! height = 512
//! spp = 64
//! seed = 0
//! sampler = "sobol"            # independent | stratified | poisson | sobol
//! filter = "mitchell"          # box | tent | gaussian | mitchell | lanczos
//! filter_radius = 2.0          # in pixels
//! time_limit = 30.0            # seconds
//! mipmaps = true               # false reads every texture at its finest level
//! tile_pixels = 1000000        # the most pixels of the film the device holds at a time
//! [integrator]
//! max_depth = 8
//! russian_roulette = true
//! material_model = "energy-preserving"  # energy-preserving | gltf-spec
//! gpu = "wavefront"            # wavefront | megakernel: how the GPU traces paths
//! [lights]
//! selection = "power"          # power (alias table) | power-cdf | uniform
//! environment = "sky.exr"      # a latitude-longitude map, relative to this file
//! environment_scale = 1.0
//! [effects]
//! depth_of_field = true        # false renders a pinhole image whatever the aperture
//! motion_blur = true
//! [adaptive]
//! mode = "confidence"          # off | confidence | contrast | halves | rmse | whitted | kajiya
//! confidence = 0.95
//! target_error = 0.02          # relative half-width of the interval (halves: Cycles' error)
//! error_floor = 0.001          # absolute half-width (luminance) enough for dark pixels
//! min_spp = 16
//! unbiased = false             # decide on the even samples, output the odd ones
//! contrast = [0.4, 0.3, 0.6]   # per-channel thresholds of the contrast and whitted modes
//! split_depth = 3              # the most times whitted splits a pixel's square in four
//! [reference]
//! analytic = "furnace"         # the report's reference is the exact answer, not a render
//! ```

use crate::device_data::scene_data::{LightSelection, MaterialModel};
use crate::scene::SceneError;
use crate::render::adaptive::AdaptiveMode;
use crate::device_data::filters::FilterKind;
use crate::device_data::sampler_data::SamplerKind;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

// Every section is both a table of the settings file (serde) and a group of the command's flags
// (clap, with the `cli` feature): one struct, one doc line per option, read by both. A flag is
// named as its key unless its `long = ...` says otherwise.

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The glTF file, relative to the settings file.
    #[cfg_attr(feature = "cli", arg(skip))]
    pub scene: Option<PathBuf>,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Film"))]
    pub film: FilmSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Camera"))]
    pub camera: CameraSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Shutter"))]
    pub shutter: ShutterSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Integrator"))]
    pub integrator: IntegratorSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Lights"))]
    pub lights: LightSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Effects"))]
    pub effects: EffectSettings,
    #[serde(default)]
    #[cfg_attr(feature = "cli", command(flatten, next_help_heading = "Adaptive sampling"))]
    pub adaptive: AdaptiveSettingsFile,
    #[serde(default)]
    #[cfg_attr(feature = "cli", arg(skip))]
    pub reference: ReferenceSettings,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSettings {
    pub analytic: Option<Analytic>,
}

/// A scene whose exact image is known, derived from the scene itself (`report::analytic_reference`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Analytic {
    /// Inside a closed, grey, Lambertian sphere of albedo a emitting e on both sides, every pixel
    /// sees L_k = e (1 + a + ... + a^k) after at most k bounces.
    Furnace,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct CameraSettings {
    /// The glTF camera to render through, by camera or node name, or "camera N" for the camera of
    /// index N [default: the first].
    #[cfg_attr(feature = "cli", arg(long = "camera"))]
    pub name: Option<String>,
    /// Thin-lens radius in scene units (0: a pinhole) [default: 0].
    #[cfg_attr(feature = "cli", arg(long = "aperture", value_name = "RADIUS", allow_negative_numbers = true, value_parser = key_parser::<f32>("camera.aperture_radius")))]
    pub aperture_radius: Option<f32>,
    /// The lens's f-number, of the camera's focal length on a 35 mm frame (in place of --aperture).
    #[cfg_attr(feature = "cli", arg(long, conflicts_with = "aperture_radius", allow_negative_numbers = true, value_parser = key_parser::<f32>("camera.f_number")))]
    pub f_number: Option<f32>,
    /// Distance along the view axis that is in focus [default: what the image centre sees].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f32>("camera.focus_distance")))]
    pub focus_distance: Option<f32>,
}
#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct ShutterSettings {
    /// When the shutter opens, in seconds of the glTF animation timeline: the scene is posed at
    /// this instant [default: without a shutter, the rest pose].
    #[cfg_attr(feature = "cli", arg(long = "shutter-open", value_name = "SECONDS", allow_negative_numbers = true, value_parser = key_parser::<f32>("shutter.open")))]
    pub open: Option<f32>,
    /// When the shutter closes: what the animations move in between is motion-blurred
    /// [default: the opening instant].
    #[cfg_attr(feature = "cli", arg(long = "shutter-close", value_name = "SECONDS", allow_negative_numbers = true, value_parser = key_parser::<f32>("shutter.close")))]
    pub close: Option<f32>,
    /// Keys of moving geometry over the shutter interval (linear motion needs one segment).
    #[cfg_attr(feature = "cli", arg(long = "shutter-segments", allow_negative_numbers = true, value_parser = key_parser::<u32>("shutter.segments")))]
    pub segments: Option<u32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct FilmSettings {
    /// Image width in pixels [default: 512].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("film.width")))]
    pub width: Option<u32>,
    /// Image height in pixels [default: the settings file's height, or with --width its shape; else from the camera's aspect ratio, else the width].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("film.height")))]
    pub height: Option<u32>,
    /// Samples per pixel to reach [default: 64; under adaptive sampling the most a pixel takes, 4096].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("film.spp")))]
    pub spp: Option<u32>,
    /// Seed of the sample stream: the same seed gives the same image, bit for bit [default: 0].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("film.seed")))]
    pub seed: Option<u32>,
    /// Where the sample values come from: every dimension of every path (pixel position, lens,
    /// light choice and position, BSDF direction, roulette) draws on it [default: independent].
    #[cfg_attr(feature = "cli", arg(long, value_parser = crate::choice::parser::<SamplerKind>()))]
    pub sampler: Option<SamplerKind>,
    /// The pixel reconstruction filter, sampled by importance [default: box].
    #[cfg_attr(feature = "cli", arg(long, value_parser = crate::choice::parser::<FilterKind>()))]
    pub filter: Option<FilterKind>,
    /// The filter's radius in pixels [default: box 0.5, tent 1, gaussian 1.5, mitchell 2, lanczos 3].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f32>("film.filter_radius")))]
    pub filter_radius: Option<f32>,
    /// Stop after this many seconds, even before --spp is reached (the image so far is written).
    #[cfg_attr(feature = "cli", arg(long, value_name = "SECONDS", allow_negative_numbers = true, value_parser = key_parser::<f64>("film.time_limit")))]
    pub time_limit: Option<f64>,
    /// Read colour and factor textures at the mip level of each sample's footprint; false: at
    /// their finest level [default: true].
    #[cfg_attr(feature = "cli", arg(long, require_equals = true, num_args = 0..=1, default_missing_value = "true", value_name = "BOOL"))]
    pub mipmaps: Option<bool>,
    /// The most pixels the device holds of the film at a time: larger images render in tiles
    /// (runs of consecutive pixels), each pass over all of them, to the same image [default: on the GPU, what
    /// one storage binding holds (1.68 M pixels on lavapipe); on the CPU, the whole image].
    #[cfg_attr(feature = "cli", arg(long, value_name = "PIXELS", allow_negative_numbers = true, value_parser = key_parser::<u32>("film.tile_pixels")))]
    pub tile_pixels: Option<u32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct IntegratorSettings {
    /// Longest path, in bounces (0: emitters seen directly; 1: direct lighting) [default: 8].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("integrator.max_depth")))]
    pub max_depth: Option<u32>,
    /// End paths of low throughput by Russian roulette [default: true].
    #[cfg_attr(feature = "cli", arg(long, require_equals = true, num_args = 0..=1, default_missing_value = "true", value_name = "BOOL"))]
    pub russian_roulette: Option<bool>,
    /// How the glTF materials scatter: energy-preserving (a white surface returns all it
    /// receives) or gltf-spec (the specification's appendix B, as the Khronos sample viewer
    /// renders it) [default: energy-preserving].
    #[cfg_attr(feature = "cli", arg(long, value_parser = crate::choice::parser::<MaterialModel>()))]
    pub material_model: Option<MaterialModel>,
    /// How the GPU traces paths: wavefront (a dispatch per stage over queues of rays),
    /// megakernel (one dispatch that follows each path to its end; the same estimator), or auto
    /// (the one measured faster on the adapter's kind: the megakernel on lavapipe, the wavefront
    /// elsewhere) [default: auto].
    #[cfg_attr(feature = "cli", arg(long = "integrator", value_name = "INTEGRATOR", value_parser = crate::choice::parser::<crate::render::wavefront::Integrator>()))]
    pub gpu: Option<crate::render::wavefront::Integrator>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct LightSettings {
    /// How next-event estimation picks a light [default: power].
    #[cfg_attr(feature = "cli", arg(long = "light-selection", value_parser = crate::choice::parser::<LightSelection>()))]
    pub selection: Option<LightSelection>,
    /// A latitude-longitude EXR map of the environment's radiance (+y up, the centre along -z),
    /// sampled as a light; in a settings file, relative to it.
    #[cfg_attr(feature = "cli", arg(long, value_name = "MAP.exr"))]
    pub environment: Option<PathBuf>,
    /// A factor on the environment map's radiance [default: 1].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f32>("lights.environment_scale")))]
    pub environment_scale: Option<f32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct EffectSettings {
    /// false renders a pinhole image whatever the aperture [default: true].
    #[cfg_attr(feature = "cli", arg(long, require_equals = true, num_args = 0..=1, default_missing_value = "true", value_name = "BOOL"))]
    pub depth_of_field: Option<bool>,
    /// false poses the scene at the shutter's opening instant [default: true].
    #[cfg_attr(feature = "cli", arg(long, require_equals = true, num_args = 0..=1, default_missing_value = "true", value_name = "BOOL"))]
    pub motion_blur: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize, Serialize)]
#[cfg_attr(feature = "cli", derive(clap::Args))]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSettingsFile {
    /// Adaptive sampling (then --spp is the most a pixel takes, default 4096): `confidence` stops
    /// each pixel once its confidence interval is narrow enough; `contrast` samples on where the
    /// neighbourhood's contrast exceeds --contrast (Mitchell's two levels); `halves` stops by
    /// Blender Cycles' half-buffer error; `rmse` samples each pixel in proportion to its noise
    /// until the image's RMSE is --target-error times its mean; `whitted` traces the corners of
    /// each pixel, --min-spp paths a corner, and splits squares whose corners differ by more
    /// than --contrast, --split-depth times at most; `kajiya` splits a k-d tree of strata per
    /// pixel where the variance is, until the interval is within --target-error [default: off].
    #[cfg_attr(feature = "cli", arg(long = "adaptive", value_name = "MODE", value_parser = crate::choice::parser::<AdaptiveMode>()))]
    pub mode: Option<AdaptiveMode>,
    /// Confidence level of the per-pixel intervals (and of the `error` layer) [default: 0.95].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f64>("adaptive.confidence")))]
    pub confidence: Option<f64>,
    /// The interval half-width a pixel must reach, relative to its mean luminance [default: 0.02].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f64>("adaptive.target_error")))]
    pub target_error: Option<f64>,
    /// An absolute half-width (luminance) that is enough for dark pixels [default: 0.001].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<f64>("adaptive.error_floor")))]
    pub error_floor: Option<f64>,
    /// Samples every pixel takes before adaptive sampling may stop it [default: 16].
    #[cfg_attr(feature = "cli", arg(long, allow_negative_numbers = true, value_parser = key_parser::<u32>("adaptive.min_spp")))]
    pub min_spp: Option<u32>,
    /// Decide on the samples of even index and output the others: the stopping rule then cannot
    /// bias the image (it holds half the samples) [default: false].
    #[cfg_attr(feature = "cli", arg(long, require_equals = true, num_args = 0..=1, default_missing_value = "true", value_name = "BOOL"))]
    pub unbiased: Option<bool>,
    /// The contrast and whitted modes' thresholds for red, green and blue [default: 0.4,0.3,0.6
    /// (Mitchell's)].
    #[cfg_attr(feature = "cli", arg(long, value_name = "R,G,B", value_parser = parse_thresholds))]
    pub contrast: Option<[f64; 3]>,
    /// The most times the whitted mode splits a pixel's square into four [default: 3].
    #[cfg_attr(feature = "cli", arg(long, value_name = "D", allow_negative_numbers = true, value_parser = key_parser::<u32>("adaptive.split_depth")))]
    pub split_depth: Option<u32>,
}

/// `--contrast R,G,B`.
#[cfg(feature = "cli")]
fn parse_thresholds(text: &str) -> Result<[f64; 3], Box<dyn std::error::Error + Send + Sync>> {
    let values: Vec<f64> = text.split(',').map(|v| v.trim().parse::<f64>()).collect::<Result<_, _>>()?;
    Ok(<[f64; 3]>::try_from(values).map_err(|v| format!("three thresholds, R,G,B, not {}", v.len()))?)
}

impl Settings {
    /// Parses a settings file; the paths it names are made relative to the file's folder.
    pub fn load(path: &Path) -> Result<Settings, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::new(path, format!("cannot read the settings file: {e}")))?;
        Settings::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<Settings, SceneError> {
        let mut settings: Settings = toml::from_str(text).map_err(|e| SceneError::new(path, format!("invalid settings: {}", e.to_string().trim_end())))?;
        let folder = path.parent().unwrap_or(Path::new(""));
        settings.scene = settings.scene.map(|p| folder.join(p));
        settings.lights.environment = settings.lights.environment.map(|p| folder.join(p));
        settings.check(path)?;
        Ok(settings)
    }

    /// These settings with `flags` (the command line's) over them: each key the flags give
    /// replaces the file's; a lens the flags give one way (radius or f-number) replaces the
    /// file's given the other.
    pub fn overlaid_with(&self, flags: &Settings) -> Settings {
        fn overlay(base: &mut toml::Table, over: toml::Table) {
            for (key, value) in over {
                match (base.get_mut(&key), value) {
                    (Some(toml::Value::Table(base)), toml::Value::Table(over)) => overlay(base, over),
                    (_, value) => {
                        base.insert(key, value);
                    }
                }
            }
        }
        let table = |settings: &Settings| match toml::Value::try_from(settings) {
            Ok(toml::Value::Table(table)) => table,
            other => unreachable!("settings are a table: {other:?}"),
        };
        let mut base = self.clone();
        if flags.camera.aperture_radius.is_some() || flags.camera.f_number.is_some() {
            (base.camera.aperture_radius, base.camera.f_number) = (None, None);
        }
        let mut merged = table(&base);
        overlay(&mut merged, table(flags));
        toml::Value::Table(merged).try_into().expect("what serialized deserializes")
    }

    /// The rules every value obeys, from the settings file or the flags; the error names the key.
    pub fn check(&self, path: &Path) -> Result<(), SceneError> {
        let error = |m: String| Err(SceneError::new(path, m));
        // Each numeric key by its rule (`RULES`), read from the settings as the file spells them.
        let table = toml::Value::try_from(self).expect("settings serialize");
        for &(key, rule) in RULES {
            let value = key.split('.').try_fold(&table, |t, part| t.get(part));
            if let Some(x) = value.and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64))) {
                rule.check(x).or_else(|e| error(format!("{} {e}", named(key))))?;
            }
        }
        if self.camera.aperture_radius.is_some() && self.camera.f_number.is_some() {
            return error(format!("give {} or {}, not both", named("camera.aperture_radius"), named("camera.f_number")));
        }
        if let (Some(open), Some(close)) = (self.shutter.open, self.shutter.close)
            && open > close
        {
            return error(format!("{} must not be after {} (open {open}, close {close})", named("shutter.open"), named("shutter.close")));
        }
        Ok(())
    }
}

/// A rule a number obeys wherever it comes from: a settings file's key (`Settings::check`) or a
/// flag (`rule_parser`, which clap runs; its error names the flag and exits with status 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    Finite,
    /// Above 0, finite.
    Positive,
    /// 0 or more, finite.
    NonNegative,
    /// Strictly between 0 and 1.
    Fraction,
    /// A positive number of seconds a `Duration` holds (up to 1.8e19).
    Seconds,
    /// In lo..=hi.
    Within(u64, u64),
}

impl Rule {
    pub fn check(self, x: f64) -> Result<(), String> {
        let (ok, what) = match self {
            Rule::Finite => (x.is_finite(), "a finite number".to_string()),
            Rule::Positive => (x.is_finite() && x > 0.0, "a positive number".to_string()),
            Rule::NonNegative => (x.is_finite() && x >= 0.0, "0 or more".to_string()),
            Rule::Fraction => (x > 0.0 && x < 1.0, "between 0 and 1 (exclusive)".to_string()),
            Rule::Seconds => (x > 0.0 && std::time::Duration::try_from_secs_f64(x).is_ok(), "a positive number of seconds, at most 1.8e19".to_string()),
            Rule::Within(lo, hi) => (x >= lo as f64 && x <= hi as f64, format!("in {lo}..={hi}")),
        };
        // 1e40 as 1e40, not its forty digits.
        let shown = if x.is_finite() && x.abs() >= 1e9 { format!("{x:e}") } else { format!("{x}") };
        if ok { Ok(()) } else { Err(format!("must be {what}, not {shown}")) }
    }
}

const ANY_U32: u64 = u32::MAX as u64;

/// Every numeric key's rule, for the settings file and the flags alike (`key_parser`).
pub const RULES: &[(&str, Rule)] = &[
    ("camera.aperture_radius", Rule::NonNegative),
    ("camera.f_number", Rule::Positive),
    ("camera.focus_distance", Rule::Positive),
    ("shutter.open", Rule::Finite),
    ("shutter.close", Rule::Finite),
    ("shutter.segments", Rule::Within(1, crate::scene::Shutter::MAX_SEGMENTS as u64)),
    ("film.width", Rule::Within(1, ANY_U32)),
    ("film.height", Rule::Within(1, ANY_U32)),
    ("film.spp", Rule::Within(1, ANY_U32)),
    ("film.seed", Rule::Within(0, ANY_U32)),
    ("film.filter_radius", Rule::Positive),
    ("film.time_limit", Rule::Seconds),
    ("film.tile_pixels", Rule::Within(1, ANY_U32)),
    ("integrator.max_depth", Rule::Within(0, super::MAX_DEPTH as u64)),
    ("lights.environment_scale", Rule::NonNegative),
    ("adaptive.confidence", Rule::Fraction),
    ("adaptive.target_error", Rule::Positive),
    ("adaptive.error_floor", Rule::NonNegative),
    ("adaptive.min_spp", Rule::Within(1, ANY_U32)),
    ("adaptive.split_depth", Rule::Within(0, super::whitted::MAX_SPLIT_DEPTH as u64)),
];

/// The rule of a key of `RULES`.
pub fn rule_of(key: &str) -> Rule {
    RULES.iter().find(|(k, _)| *k == key).map(|&(_, rule)| rule).unwrap_or_else(|| panic!("{key} has no rule"))
}

/// clap's parser of a number obeying `rule`.
#[cfg(feature = "cli")]
pub fn rule_parser<T>(rule: Rule) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + Copy + Into<f64> + Send + Sync + 'static,
    T::Err: std::fmt::Display,
{
    move |text: &str| {
        let value: T = text.trim().parse().map_err(|e| format!("{e}"))?;
        rule.check(value.into())?;
        Ok(value)
    }
}

/// clap's parser of the flag that sets `key`, by the key's rule.
#[cfg(feature = "cli")]
fn key_parser<T>(key: &str) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: std::str::FromStr + Copy + Into<f64> + Send + Sync + 'static,
    T::Err: std::fmt::Display,
{
    rule_parser(rule_of(key))
}

/// The command-line flag that sets a settings file's key ("camera.aperture_radius": "--aperture").
pub fn flag_of(key: &str) -> String {
    let renamed = [
        ("camera.name", "camera"),
        ("camera.aperture_radius", "aperture"),
        ("shutter.open", "shutter-open"),
        ("shutter.close", "shutter-close"),
        ("shutter.segments", "shutter-segments"),
        ("integrator.gpu", "integrator"),
        ("lights.selection", "light-selection"),
        ("adaptive.mode", "adaptive"),
    ];
    let flag = renamed.iter().find(|(k, _)| *k == key).map_or_else(|| key.rsplit('.').next().unwrap_or(key).replace('_', "-"), |(_, f)| f.to_string());
    format!("--{flag}")
}

/// A key as errors name it: the key and its flag, "camera.focus_distance (--focus-distance)".
fn named(key: &str) -> String {
    format!("{key} ({})", flag_of(key))
}
