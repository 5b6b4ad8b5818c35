//! The render settings file: what glTF cannot say (aperture, shutter, filter, sampler,
//! integrator, effect switches), in TOML beside the scene it names. `strata render dof.toml`
//! renders the glTF file it names with these settings; flags on the command line override them.
//! Every key is known: a misspelt one is an error naming it and the file, never a silently
//! different image.
//!
//! ```toml
//! scene = "cornell-box.gltf"   # relative to this file
//! [camera]
//! name = "main"                # the glTF camera (by camera or node name)
//! aperture_radius = 0.05       # thin lens; or f_number = 2.8 (with the camera's focal length)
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
//! [integrator]
//! max_depth = 8
//! russian_roulette = true
//! material_model = "energy-preserving"  # energy-preserving | gltf-spec
//! gpu = "wavefront"            # wavefront | megakernel: how the GPU traces paths
//! [lights]
//! selection = "power"          # power | uniform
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
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The glTF file, relative to the settings file.
    pub scene: Option<PathBuf>,
    #[serde(default)]
    pub camera: CameraSettings,
    #[serde(default)]
    pub shutter: ShutterSettings,
    #[serde(default)]
    pub film: FilmSettings,
    #[serde(default)]
    pub integrator: IntegratorSettings,
    #[serde(default)]
    pub lights: LightSettings,
    #[serde(default)]
    pub effects: EffectSettings,
    #[serde(default)]
    pub adaptive: AdaptiveSettingsFile,
    #[serde(default)]
    pub reference: ReferenceSettings,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSettings {
    pub analytic: Option<Analytic>,
}

/// A scene whose exact image is known, derived from the scene itself (`report::analytic_reference`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Analytic {
    /// Inside a closed, grey, Lambertian sphere of albedo a emitting e on both sides, every pixel
    /// sees L_k = e (1 + a + ... + a^k) after at most k bounces.
    Furnace,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSettings {
    pub name: Option<String>,
    pub aperture_radius: Option<f32>,
    pub f_number: Option<f32>,
    pub focus_distance: Option<f32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShutterSettings {
    pub open: Option<f32>,
    pub close: Option<f32>,
    pub segments: Option<u32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilmSettings {
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub spp: Option<u32>,
    pub seed: Option<u32>,
    pub sampler: Option<SamplerKind>,
    pub filter: Option<FilterKind>,
    pub filter_radius: Option<f32>,
    pub time_limit: Option<f64>,
    pub mipmaps: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IntegratorSettings {
    pub max_depth: Option<u32>,
    pub russian_roulette: Option<bool>,
    pub material_model: Option<MaterialModel>,
    pub gpu: Option<crate::render::wavefront::Integrator>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LightSettings {
    pub selection: Option<LightSelection>,
    /// A latitude-longitude EXR environment map, relative to the settings file.
    pub environment: Option<PathBuf>,
    /// A factor on the environment map's radiance.
    pub environment_scale: Option<f32>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EffectSettings {
    pub depth_of_field: Option<bool>,
    pub motion_blur: Option<bool>,
}

#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveSettingsFile {
    pub mode: Option<AdaptiveMode>,
    pub confidence: Option<f64>,
    pub target_error: Option<f64>,
    pub error_floor: Option<f64>,
    pub min_spp: Option<u32>,
    pub unbiased: Option<bool>,
    pub contrast: Option<[f64; 3]>,
    pub split_depth: Option<u32>,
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

    fn check(&self, path: &Path) -> Result<(), SceneError> {
        let error = |m: String| Err(SceneError::new(path, m));
        let positive = |name: &str, v: Option<f32>| match v {
            Some(x) if !(x.is_finite() && x > 0.0) => Err(SceneError::new(path, format!("{name} must be a positive number, not {x}"))),
            _ => Ok(()),
        };
        positive("camera.f_number", self.camera.f_number)?;
        positive("camera.focus_distance", self.camera.focus_distance)?;
        positive("film.filter_radius", self.film.filter_radius)?;
        if let Some(x) = self.lights.environment_scale
            && !(x.is_finite() && x >= 0.0)
        {
            return error(format!("lights.environment_scale must be 0 or more, not {x}"));
        }
        if let Some(r) = self.camera.aperture_radius
            && !(r.is_finite() && r >= 0.0)
        {
            return error(format!("camera.aperture_radius must be 0 or more, not {r}"));
        }
        if self.camera.aperture_radius.is_some() && self.camera.f_number.is_some() {
            return error("give camera.aperture_radius or camera.f_number, not both".into());
        }
        if let (Some(open), Some(close)) = (self.shutter.open, self.shutter.close)
            && !(open.is_finite() && close.is_finite() && open <= close)
        {
            return error(format!("shutter.open ({open}) must not be after shutter.close ({close})"));
        }
        if let Some(n) = self.shutter.segments
            && !(1..=crate::scene::Shutter::MAX_SEGMENTS).contains(&n)
        {
            return error(format!("shutter.segments must lie in 1..={}, not {n}", crate::scene::Shutter::MAX_SEGMENTS));
        }
        Ok(())
    }
}
