//! Twin of `shaders/lib/light.wgsl`: light selection (by power, through a CDF or an alias table,
//! or uniform) and light sampling.

use super::motion::triangle_positions;
use super::intersect::interpolation_error;
use super::distribution::{alias_probability, discrete_probability, sample_alias, sample_discrete};
use super::sampling::{area_to_solid_angle_pdf, sample_uniform_triangle};
use super::environment::{environment_pdf, sample_environment};
use crate::device_data::layouts::{LIGHT_DIRECTIONAL, LIGHT_ENVIRONMENT, LIGHT_SELECTION_POWER_CDF, LIGHT_SELECTION_UNIFORM, LIGHT_SPOT, LIGHT_TRIANGLE, Light};
use crate::device_data::scene_data::SceneData;
use super::texture::sample_texture;
use super::scene::{interpolate_uvs, texture_uvs};
use crate::device_data::layouts::NO_TEXTURE;
use glam::Vec3;

/// `shaders/lib/light.wgsl`'s LIGHT_DISTRIBUTION: the lights' CDF or alias table is the first
/// table.
pub const LIGHT_DISTRIBUTION: u32 = 0;

pub fn select_light(scene: &SceneData, u: f32) -> u32 {
    let n = scene.params.light_count;
    if scene.params.light_selection == LIGHT_SELECTION_UNIFORM {
        return ((u * n as f32) as u32).min(n - 1);
    }
    if scene.params.light_selection == LIGHT_SELECTION_POWER_CDF {
        return sample_discrete(&scene.distributions, LIGHT_DISTRIBUTION, u).index;
    }
    let scaled = u * n as f32;
    sample_alias(&scene.distributions, LIGHT_DISTRIBUTION, [u, scaled - scaled.floor()]).index
}

pub fn light_selection_pdf(scene: &SceneData, light: u32) -> f32 {
    if scene.params.light_selection == LIGHT_SELECTION_UNIFORM {
        return 1.0 / scene.params.light_count as f32;
    }
    if scene.params.light_selection == LIGHT_SELECTION_POWER_CDF {
        return discrete_probability(&scene.distributions, LIGHT_DISTRIBUTION, light);
    }
    alias_probability(&scene.distributions, LIGHT_DISTRIBUTION, light)
}

#[derive(Clone, Copy, Debug, Default)]
pub struct LightSample {
    pub radiance: Vec3,
    pub pdf: f32,
    pub wi: Vec3,
    pub is_delta: bool,
    pub position: Vec3,
    pub normal: Vec3,
    pub position_error: Vec3,
}

pub fn spot_falloff(light: &Light, wi: Vec3) -> f32 {
    let cd = Vec3::from(light.direction).dot(-wi);
    let scale = 1.0 / (light.cos_inner - light.cos_outer).max(0.001);
    let a = ((cd - light.cos_outer) * scale).clamp(0.0, 1.0);
    a * a
}

/// `time` places a moving emitter.
pub fn sample_light(scene: &SceneData, p: Vec3, u_choice: f32, u_position: [f32; 2], time: f32) -> LightSample {
    let mut s = LightSample::default();
    if scene.params.light_count == 0 {
        return s;
    }
    let index = select_light(scene, u_choice);
    let light = &scene.scene.lights[index as usize];
    let p_select = light_selection_pdf(scene, index);
    if light.kind == LIGHT_TRIANGLE {
        let [p0, p1, p2] = triangle_positions(scene, light.triangle, time);
        let b = sample_uniform_triangle(u_position);
        let x = b.x * p0 + b.y * p1 + b.z * p2;
        let c = (p1 - p0).cross(p2 - p0);
        let area = 0.5 * c.length();
        let n = c.normalize();
        let d = x - p;
        let distance_squared = d.dot(d);
        if distance_squared == 0.0 || area == 0.0 {
            return s;
        }
        let wi = d / distance_squared.sqrt();
        let cos_light = n.dot(-wi);
        if cos_light < 0.0 && light.two_sided == 0 {
            return s;
        }
        s.radiance = Vec3::from(light.intensity);
        if light.emissive_texture != NO_TEXTURE {
            let uvs = texture_uvs(scene, light.emissive_texture, &scene.scene.triangle_shading[light.triangle as usize]);
            s.radiance *= sample_texture(scene, light.emissive_texture, interpolate_uvs(uvs, b.y, b.z)).truncate();
        }
        s.pdf = p_select * area_to_solid_angle_pdf(1.0 / area, distance_squared, cos_light);
        s.wi = wi;
        s.is_delta = false;
        s.position = x;
        s.normal = if cos_light > 0.0 { n } else { -n };
        s.position_error = interpolation_error(b, p0, p1, p2);
        return s;
    }
    // Lights at infinity: the shadow ray ends 4 scene radii away, past all geometry.
    if light.kind == LIGHT_ENVIRONMENT {
        let e = sample_environment(scene, u_position);
        if e.pdf > 0.0 {
            s.radiance = e.radiance;
            s.pdf = p_select * e.pdf;
            s.wi = e.wi;
            s.is_delta = false;
            s.position = p + e.wi * (4.0 * scene.params.scene_radius);
            s.normal = -e.wi;
            s.position_error = Vec3::ZERO;
        }
        return s;
    }
    s.is_delta = true;
    s.normal = Vec3::ZERO;
    if light.kind == LIGHT_DIRECTIONAL {
        s.wi = -Vec3::from(light.direction);
        s.radiance = Vec3::from(light.intensity);
        s.pdf = p_select;
        s.position = p + s.wi * (4.0 * scene.params.scene_radius);
        return s;
    }
    let d = Vec3::from(light.position) - p;
    let distance_squared = d.dot(d);
    if distance_squared == 0.0 {
        return s;
    }
    s.wi = d / distance_squared.sqrt();
    s.radiance = Vec3::from(light.intensity) / distance_squared;
    if light.kind == LIGHT_SPOT {
        s.radiance *= spot_falloff(light, s.wi);
    }
    s.pdf = p_select;
    s.position = Vec3::from(light.position);
    s
}

/// Density of sample_light producing direction d from the environment map.
pub fn environment_light_pdf(scene: &SceneData, d: Vec3) -> f32 {
    light_selection_pdf(scene, scene.params.environment_light) * environment_pdf(scene, d)
}

pub fn triangle_light_pdf(scene: &SceneData, light: u32, distance: f32, cos_light: f32, area: f32) -> f32 {
    light_selection_pdf(scene, light) * area_to_solid_angle_pdf(1.0 / area, distance * distance, cos_light)
}
