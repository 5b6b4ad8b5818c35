//! Twin of `shaders/lib/environment.wgsl`: the uniform or image-based environment.

use super::distribution::{piecewise_constant_2d_pdf, sample_piecewise_constant_2d};
use super::rng::ONE_MINUS_EPSILON;
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// 2 pi^2: the Jacobian of (u, v) -> direction is 2 pi^2 sin(theta).
pub const TWO_PI_SQUARED: f32 = 19.739_208;

pub fn environment_direction(uv: Vec2) -> Vec3 {
    let theta = PI * uv.y;
    let phi = 2.0 * PI * (uv.x - 0.5);
    let sin_theta = theta.sin();
    Vec3::new(sin_theta * phi.sin(), theta.cos(), -sin_theta * phi.cos())
}

pub fn environment_uv(d: Vec3) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) * (0.5 * FRAC_1_PI);
    let v = d.y.clamp(-1.0, 1.0).acos() * FRAC_1_PI;
    Vec2::new(u, v).min(Vec2::splat(ONE_MINUS_EPSILON))
}

pub fn environment_texel(scene: &SceneData, texel: [u32; 2]) -> Vec3 {
    let info = scene.scene.textures[scene.params.environment_texture as usize];
    let (x, y) = (texel[0].min(info.width - 1), texel[1].min(info.height - 1));
    Vec3::from(scene.params.environment) * Vec3::from_slice(&scene.scene.texels[(info.offset + y * info.width + x) as usize][..3])
}

pub fn environment_texel_at(scene: &SceneData, uv: Vec2) -> [u32; 2] {
    let info = scene.scene.textures[scene.params.environment_texture as usize];
    [(uv.x * info.width as f32) as u32, (uv.y * info.height as f32) as u32]
}

/// Radiance arriving along -d, that is seen looking along d.
pub fn environment_radiance(scene: &SceneData, d: Vec3) -> Vec3 {
    if !scene.scene.has_environment_map() {
        return Vec3::from(scene.params.environment);
    }
    environment_texel(scene, environment_texel_at(scene, environment_uv(d)))
}

#[derive(Clone, Copy, Debug, Default)]
pub struct EnvironmentSample {
    pub wi: Vec3,
    pub radiance: Vec3,
    /// Solid-angle density; zero means no sample.
    pub pdf: f32,
}

pub fn sample_environment(scene: &SceneData, u: [f32; 2]) -> EnvironmentSample {
    let s = sample_piecewise_constant_2d(&scene.distributions, scene.params.environment_table, u);
    let sin_theta = (PI * s.uv[1]).sin();
    if !(sin_theta > 0.0 && s.pdf > 0.0) {
        return EnvironmentSample { wi: Vec3::Y, ..Default::default() };
    }
    EnvironmentSample {
        wi: environment_direction(Vec2::from(s.uv)),
        radiance: environment_texel(scene, s.texel),
        pdf: s.pdf / (TWO_PI_SQUARED * sin_theta),
    }
}

/// sin(theta) as the length of d's horizontal part: no cancellation near the poles.
pub fn environment_pdf(scene: &SceneData, d: Vec3) -> f32 {
    let sin_theta = Vec2::new(d.x, d.z).length();
    if !(sin_theta > 0.0) {
        return 0.0;
    }
    piecewise_constant_2d_pdf(&scene.distributions, scene.params.environment_table, environment_uv(d).to_array()) / (TWO_PI_SQUARED * sin_theta)
}
