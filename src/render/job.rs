//! What to render and how: a scene file (glTF, or a settings file naming one) and the command
//! line's flags resolved into one job. Flags override the settings file, which overrides the
//! defaults.

use crate::device_data::sampler_data::{SamplerData, SamplerKind};
use crate::device_data::scene_data::{DeviceScene, RenderChoices, SceneData};
use super::RenderSettings;
use super::adaptive::{AdaptiveMode, AdaptiveSettings};
use crate::render::settings::Settings;
use crate::scene::environment::EnvironmentMap;
use crate::scene::{self, Scene, SceneError};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

pub struct Job {
    /// The scene file rendered (the glTF file, also when a settings file named it).
    pub scene_path: Option<PathBuf>,
    /// Every file the render reads: the settings file, the glTF file, the buffers and images it
    /// names, the environment map (none for the built-in Cornell box).
    pub files: Vec<PathBuf>,
    pub scene: Scene,
    pub settings: RenderSettings,
    /// The scene as both devices read it, with its sampler, filter and lens.
    pub data: SceneData,
    /// What the importer and the settings want the user to know.
    pub warnings: Vec<String>,
    pub notes: Vec<String>,
    /// The exact image, where the settings file says the scene has one.
    pub analytic: Option<crate::render::settings::Analytic>,
}

pub const DEFAULT_SPP: u32 = 64;
/// The most samples a pixel takes under adaptive sampling when no --spp says.
pub const DEFAULT_ADAPTIVE_MAX_SPP: u32 = 4096;
pub const DEFAULT_WIDTH: u32 = 512;
pub const DEFAULT_MAX_DEPTH: u32 = 8;

/// The 35 mm film frame's height: with a camera's vertical field of view it gives the focal
/// length an f-number refers to.
const SENSOR_HEIGHT: f32 = 0.024;

/// FNV-1a over `bytes`, continuing from `hash` (HASH_START to begin): a fingerprint of file
/// contents, not a cryptographic hash.
pub fn content_hash(bytes: &[u8], hash: u64) -> u64 {
    bytes.iter().fold(hash, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

pub const HASH_START: u64 = 0xcbf2_9ce4_8422_2325;

impl Job {
    /// The settings of a render that draws `kind`'s samples, `spp` a pixel from `seed`, and the
    /// job's data made to hold that sampler: the sampler's seed and the render's are one.
    pub fn sample_with(&mut self, kind: SamplerKind, spp: u32, seed: u32) -> RenderSettings {
        self.data.choose(|c| c.sampler = SamplerData::new(kind, spp, seed).0);
        RenderSettings { spp, seed, ..self.settings.clone() }
    }

    /// A fingerprint of the files the render reads (`files`), or of the built-in Cornell box.
    pub fn scene_hash(&self) -> u64 {
        let mut hash = HASH_START;
        for file in &self.files {
            hash = content_hash(&std::fs::read(file).unwrap_or_default(), hash);
        }
        if self.scene_path.is_none() {
            hash = content_hash(crate::scene::DEFAULT_SCENE_GLTF, hash);
        }
        hash
    }

    /// `path` is a .gltf/.glb scene, a .toml settings file, or None for the built-in Cornell box.
    /// `flags` are the command line's settings, over the settings file's.
    pub fn prepare(path: Option<&Path>, flags: &Settings) -> Result<Job, SceneError> {
        let settings_path = path.filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")));
        let file = match settings_path {
            Some(p) => Settings::load(p)?,
            None => Settings::default(),
        };
        flags.check(Path::new("the command line"))?;
        let settings = file.overlaid_with(flags);
        let scene_path = match settings_path {
            Some(p) => Some(settings.scene.clone().ok_or_else(|| SceneError::new(p, "the settings file names no scene (scene = \"file.gltf\")"))?),
            None => path.map(Path::to_path_buf),
        };
        let error_path = settings_path.map(Path::to_path_buf).or_else(|| scene_path.clone()).unwrap_or_else(|| PathBuf::from("scenes/cornell-box.gltf"));
        settings.check(&error_path)?;
        let shutter = job_shutter(&settings).map_err(|e| SceneError::new(&error_path, e))?;

        let camera = settings.camera.name.clone();
        let loaded = match &scene_path {
            Some(p) => scene::load(p, camera.as_deref(), shutter)?,
            None => scene::load_default(camera.as_deref())?,
        };
        let mut scene = loaded.scene;
        let film = &settings.film;
        let width = film.width.unwrap_or(DEFAULT_WIDTH);
        let from_aspect = |aspect: Option<f32>| match aspect {
            Some(a) if a > 0.0 => ((width as f32 / a).round() as u32).max(1),
            _ => width,
        };
        let height = match (flags.film.height, flags.film.width) {
            (Some(height), _) => height,
            // A width given alone keeps the picture's shape: the file's, else the camera's.
            (None, Some(_)) => from_aspect(file.film.width.zip(file.film.height).map(|(w, h)| w as f32 / h as f32).or(scene.camera.aspect_ratio)),
            (None, None) => film.height.unwrap_or_else(|| from_aspect(scene.camera.aspect_ratio)),
        };
        let adaptive_file = &settings.adaptive;
        let defaults = AdaptiveSettings::default();
        let adaptive = AdaptiveSettings {
            mode: adaptive_file.mode.unwrap_or_default(),
            confidence: adaptive_file.confidence.unwrap_or(defaults.confidence),
            target_error: adaptive_file.target_error.unwrap_or(defaults.target_error),
            error_floor: adaptive_file.error_floor.unwrap_or(defaults.error_floor),
            min_spp: adaptive_file.min_spp.unwrap_or(defaults.min_spp),
            unbiased: adaptive_file.unbiased.unwrap_or(defaults.unbiased),
            contrast: adaptive_file.contrast.unwrap_or(defaults.contrast),
            split_depth: adaptive_file.split_depth.unwrap_or(defaults.split_depth),
        };
        let time_limit = film.time_limit.map(|seconds| match Duration::try_from_secs_f64(seconds) {
            Ok(limit) if seconds > 0.0 => Ok(limit),
            _ => Err(SceneError::new(&error_path, format!("the time limit (--time-limit, film.time_limit) must be a positive number of seconds, not {seconds}"))),
        });
        let time_limit = time_limit.transpose()?;
        let default_spp = if adaptive.mode == AdaptiveMode::Off { DEFAULT_SPP } else { DEFAULT_ADAPTIVE_MAX_SPP };
        let render_settings = RenderSettings {
            width,
            height,
            spp: film.spp.unwrap_or(default_spp),
            adaptive,
            time_limit,
            max_depth: settings.integrator.max_depth.unwrap_or(DEFAULT_MAX_DEPTH),
            seed: film.seed.unwrap_or(0),
            tile_pixels: film.tile_pixels,
            integrator: settings.integrator.gpu.unwrap_or_default(),
            ..Default::default()
        };
        render_settings.check().map_err(|e| SceneError::new(&error_path, e.to_string()))?;

        let mut notes = Vec::new();
        if let Some(s) = shutter {
            let moving = scene.triangles.iter().filter(|t| !t.motion.is_empty()).count();
            notes.push(match (moving, s.close > s.open) {
                (0, true) => format!("shutter open from {} s to {} s: nothing moves", s.open, s.close),
                (_, true) => format!("motion blur: {moving} of {} triangles move while the shutter is open ({} s to {} s)", scene.triangles.len(), s.open, s.close),
                _ => format!("posed at {} s, without motion blur", s.open),
            });
        }
        let mut warnings = loaded.warnings;
        let mut files: Vec<PathBuf> = settings_path.into_iter().chain(scene_path.as_deref()).map(Path::to_path_buf).collect();
        files.extend(scene_path.as_deref().map(scene::gltf::external_files).unwrap_or_default());
        let mut environment_note = None;
        if let Some(path) = settings.lights.environment.as_ref() {
            files.push(path.clone());
            let map = EnvironmentMap::load(path)?;
            let scale = settings.lights.environment_scale.unwrap_or(1.0);
            if !(scale.is_finite() && scale >= 0.0) {
                return Err(SceneError::new(path, format!("the environment scale must be 0 or more, not {scale}")));
            }
            environment_note = Some(format!("environment: {} ({}x{}, scale {scale})", path.display(), map.width, map.height));
            scene.set_environment_map(Arc::new(map), glam::Vec3::splat(scale));
            // The map lights the scene: the importer's stand-in white environment is gone.
            warnings.retain(|w| !w.contains("uniform white environment"));
        }
        let kind = film.sampler;
        let (sampler, note) = match (render_settings.adaptive.mode, kind) {
            // Mitchell's first level is a sparse Poisson-disk pattern, his second fills it in.
            (AdaptiveMode::Contrast, None | Some(SamplerKind::Poisson)) => {
                let (sampler, note) = SamplerData::two_level_poisson(render_settings.adaptive.min_spp, render_settings.spp, render_settings.seed);
                (sampler, Some(note))
            }
            (AdaptiveMode::Contrast, Some(other)) => {
                let (sampler, note) = SamplerData::new(other, render_settings.spp, render_settings.seed);
                notes.push(format!("contrast: the {} sampler for both levels (Mitchell's first level is Poisson-disk: --sampler poisson)", other.name()));
                (sampler, note)
            }
            _ => SamplerData::new(kind.unwrap_or_default(), render_settings.spp, render_settings.seed),
        };
        notes.extend(note);
        notes.extend(environment_note);
        let filter = film.filter.unwrap_or_default();
        let choices = RenderChoices {
            sampler,
            filter,
            filter_radius: film.filter_radius.unwrap_or(filter.default_radius()),
            light_selection: settings.lights.selection.unwrap_or_default(),
            material_model: settings.integrator.material_model.unwrap_or_default(),
            russian_roulette: settings.integrator.russian_roulette.unwrap_or(true),
            mipmaps: film.mipmaps.unwrap_or(true),
            ..Default::default()
        };
        let mut data = SceneData::with_choices(DeviceScene::new(&scene, width, height), choices);

        // The lens: a radius, or an f-number of the camera's focal length on a 35 mm frame.
        let focal_length = 0.5 * SENSOR_HEIGHT / scene.camera.projection.half_height();
        let aperture = settings.camera.aperture_radius.or(settings.camera.f_number.map(|n| focal_length / (2.0 * n))).unwrap_or(0.0);
        if aperture > 0.0 && settings.effects.depth_of_field != Some(false) {
            if let scene::Projection::Orthographic { .. } = scene.camera.projection {
                return Err(SceneError::new(
                    &error_path,
                    format!(
                        "depth of field (camera.aperture_radius or camera.f_number, --aperture or --f-number) needs a perspective camera: \
                         {:?} is orthographic, whose parallel rays have no lens to focus",
                        scene.camera.name
                    ),
                ));
            }
            let focus = match settings.camera.focus_distance {
                Some(f) => f,
                None => {
                    let f = crate::cpu::camera::autofocus_distance(&data).ok_or_else(|| {
                        SceneError::new(&error_path, "the image centre sees nothing to focus on: give camera.focus_distance")
                    })?;
                    notes.push(format!("depth of field: focused at {f:.4} (what the image centre sees)"));
                    f
                }
            };
            data.choose(|c| (c.lens_radius, c.focus_distance) = (aperture, focus));
        }
        Ok(Job { scene_path, files, scene, settings: render_settings, data, warnings, notes, analytic: settings.reference.analytic })
    }
}

/// The shutter the scene is posed and blurred with: none (the rest pose) unless the settings or
/// flags give one; closed at its opening instant where motion blur is switched off.
fn job_shutter(settings: &Settings) -> Result<Option<scene::Shutter>, String> {
    let (open, close) = (settings.shutter.open, settings.shutter.close);
    if open.is_none() && close.is_none() {
        if settings.effects.motion_blur == Some(true) {
            return Err("effects.motion_blur needs a shutter interval: give [shutter] open and close".into());
        }
        return Ok(None);
    }
    let open = open.unwrap_or(0.0);
    let close = close.unwrap_or(open);
    if !(open.is_finite() && close.is_finite() && open <= close) {
        return Err(format!("the shutter must open before it closes (open {open}, close {close})"));
    }
    let blur = settings.effects.motion_blur != Some(false);
    let segments = settings.shutter.segments.unwrap_or(scene::Shutter::DEFAULT_SEGMENTS);
    Ok(Some(scene::Shutter { open, close: if blur { close } else { open }, segments }))
}
