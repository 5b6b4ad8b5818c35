//! What a scene's render needs beyond the plain estimator, derived on the host. Pipelines are
//! specialized on it (WGSL override constants compile the unneeded code out) and stages it does
//! not need are not dispatched, so a scene pays only for the effects it uses. Sample dimensions
//! do not depend on it: each effect reads its own fixed dimensions (`shaders/lib/sampler.wgsl`).

use crate::device_data::layouts::{ALPHA_OPAQUE, LIGHT_ENVIRONMENT, LIGHT_TRIANGLE, NO_TEXTURE};
use crate::device_data::scene_data::SceneData;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Features {
    /// A thin lens (`LENS`): the lens dimensions are read and the lens code compiled.
    pub lens: bool,
    /// Texture lookups in materials (`TEXTURES`).
    pub textures: bool,
    /// Point, spot or directional lights beside emitting triangles (`PUNCTUAL_LIGHTS`).
    pub punctual_lights: bool,
    /// Lights to sample by next-event estimation: the shadow-ray stage.
    pub light_sampling: bool,
    /// An environment that is not black: the stage for rays that leave the scene.
    pub environment: bool,
    /// An environment map (`ENVIRONMENT_MAP`): map lookups, and its sampling as a light.
    pub environment_map: bool,
    /// Metals, specular coats or transmission (`GLOSSY`): the microfacet lobes of the BSDF.
    pub glossy: bool,
    /// Surfaces with an alpha mode (`ALPHA`): the alpha test in the traversal.
    pub alpha: bool,
    /// Triangles that move while the shutter is open (`MOTION`): the time dimension is read and
    /// moving triangles are placed at each path's instant.
    pub motion: bool,
}

impl Features {
    /// Every effect's code and stage, whether or not the scene uses it.
    pub const ALL: Features =
        Features {
            lens: true,
            textures: true,
            punctual_lights: true,
            light_sampling: true,
            environment: true,
            environment_map: true,
            glossy: true,
            alpha: true,
            motion: true,
        };

    pub fn of(scene: &SceneData) -> Features {
        Features {
            lens: scene.choices().has_lens(),
            textures: scene.scene.materials.iter().any(|m| {
                [m.base_color_texture, m.metallic_roughness_texture, m.normal_texture, m.emissive_texture, m.transmission_texture, m.specular_texture, m.specular_color_texture, m.clearcoat_texture, m.clearcoat_roughness_texture].iter().any(|&t| t != NO_TEXTURE)
            }),
            punctual_lights: scene.scene.lights.iter().any(|l| ![LIGHT_TRIANGLE, LIGHT_ENVIRONMENT].contains(&l.kind)),
            light_sampling: scene.params.light_count > 0,
            environment: scene.params.environment != [0.0; 3],
            environment_map: scene.scene.has_environment_map(),
            glossy: scene.scene.materials.iter().any(|m| m.metallic > 0.0 || m.specular > 0.0 || m.transmission > 0.0 || m.clearcoat > 0.0),
            alpha: scene.scene.materials.iter().any(|m| m.alpha_mode != ALPHA_OPAQUE),
            motion: scene.scene.has_motion(),
        }
    }

    pub fn union(self, other: Features) -> Features {
        Features {
            lens: self.lens || other.lens,
            textures: self.textures || other.textures,
            punctual_lights: self.punctual_lights || other.punctual_lights,
            light_sampling: self.light_sampling || other.light_sampling,
            environment: self.environment || other.environment,
            environment_map: self.environment_map || other.environment_map,
            glossy: self.glossy || other.glossy,
            alpha: self.alpha || other.alpha,
            motion: self.motion || other.motion,
        }
    }

    /// The override constants these features set (each shader takes those it declares).
    pub fn constants(self) -> [(&'static str, f64); 7] {
        let flag = |on: bool| if on { 1.0 } else { 0.0 };
        [
            ("LENS", flag(self.lens)),
            ("TEXTURES", flag(self.textures)),
            ("PUNCTUAL_LIGHTS", flag(self.punctual_lights)),
            ("ENVIRONMENT_MAP", flag(self.environment_map)),
            ("GLOSSY", flag(self.glossy)),
            ("ALPHA", flag(self.alpha)),
            ("MOTION", flag(self.motion)),
        ]
    }
}
