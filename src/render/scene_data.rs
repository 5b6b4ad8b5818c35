//! The scene flattened into the arrays both renderers read: the GPU uploads them as bind group 0
//! (`shaders/lib/scene.wgsl`), the CPU reference reads the very same arrays.

use crate::bvh::Bvh;
use crate::render::sampler_data::SamplerData;
use crate::gpu::layouts::{self, BvhNode, Light, SceneParams, TextureInfo, TriangleShading};
use crate::scene::{PunctualLightKind, Scene, Wrap};
use glam::Vec3;
use std::f32::consts::PI;

pub struct SceneData {
    pub params: SceneParams,
    pub nodes: Vec<BvhNode>,
    /// Three vertices per triangle (w unused), in BVH order.
    pub triangle_vertices: Vec<[f32; 4]>,
    pub triangle_shading: Vec<TriangleShading>,
    pub materials: Vec<layouts::Material>,
    pub lights: Vec<Light>,
    /// lights.len() + 1 entries from 0 to exactly 1.
    pub light_cdf: Vec<f32>,
    pub textures: Vec<TextureInfo>,
    pub texels: Vec<[f32; 4]>,
    pub bvh_depth: usize,
    /// The sampler the render draws its samples from (independent unless set).
    pub sampler: SamplerData,
}

fn wrap_code(w: Wrap) -> u32 {
    match w {
        Wrap::Repeat => layouts::WRAP_REPEAT,
        Wrap::ClampToEdge => layouts::WRAP_CLAMP,
        Wrap::MirroredRepeat => layouts::WRAP_MIRROR,
    }
}

fn average(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

impl SceneData {
    /// Builds the BVH and the light list for rendering `scene` at width x height.
    pub fn new(scene: &Scene, width: u32, height: u32) -> SceneData {
        let corners: Vec<[Vec3; 3]> = scene.triangles.iter().map(|t| t.positions).collect();
        let bvh = Bvh::build(&corners);
        let scene_radius = scene
            .triangles
            .iter()
            .flat_map(|t| t.positions)
            .chain(scene.lights.iter().filter(|l| l.kind != PunctualLightKind::Directional).map(|l| l.position))
            .map(|p| p.length())
            .fold(1.0f32, f32::max);

        let mut triangle_vertices = Vec::with_capacity(3 * bvh.triangle_order.len());
        let mut triangle_shading = Vec::with_capacity(bvh.triangle_order.len());
        let mut lights = Vec::new();
        let mut powers = Vec::new();
        for (slot, &original) in bvh.triangle_order.iter().enumerate() {
            let t = &scene.triangles[original as usize];
            triangle_vertices.extend(t.positions.map(|p| p.extend(0.0).to_array()));
            let material = &scene.materials[t.material as usize];
            let mut light = layouts::NO_LIGHT;
            if material.emission != Vec3::ZERO {
                light = lights.len() as u32;
                lights.push(Light {
                    kind: layouts::LIGHT_TRIANGLE,
                    intensity: material.emission.to_array(),
                    triangle: slot as u32,
                    two_sided: material.double_sided as u32,
                    ..Default::default()
                });
                let sides = if material.double_sided { 2.0 } else { 1.0 };
                powers.push(sides * PI * t.area() * average(material.emission));
            }
            triangle_shading.push(TriangleShading {
                normal0: t.normals[0].to_array(),
                normal1: t.normals[1].to_array(),
                normal2: t.normals[2].to_array(),
                material: t.material,
                light,
                uv0: t.uvs[0].to_array(),
                uv1: t.uvs[1].to_array(),
                uv2: t.uvs[2].to_array(),
                ..Default::default()
            });
        }
        for l in &scene.lights {
            let (kind, cos_inner, cos_outer, power) = match l.kind {
                PunctualLightKind::Point => (layouts::LIGHT_POINT, 1.0, -1.0, 4.0 * PI * average(l.intensity)),
                PunctualLightKind::Spot { inner_cone_angle, outer_cone_angle } => {
                    let (ci, co) = (inner_cone_angle.cos(), outer_cone_angle.cos());
                    // pbrt's estimate of a smooth-edged spot's power.
                    (layouts::LIGHT_SPOT, ci, co, 2.0 * PI * (1.0 - 0.5 * (ci + co)) * average(l.intensity))
                }
                PunctualLightKind::Directional => {
                    (layouts::LIGHT_DIRECTIONAL, 1.0, 1.0, PI * scene_radius * scene_radius * average(l.intensity))
                }
            };
            lights.push(Light {
                position: l.position.to_array(),
                kind,
                intensity: l.intensity.to_array(),
                triangle: 0,
                direction: l.direction.to_array(),
                cos_outer,
                cos_inner,
                ..Default::default()
            });
            powers.push(power);
        }
        let light_cdf = discrete_cdf(&powers);
        // Lights that cannot emit anything are not lights at all.
        let light_count = if light_cdf.is_empty() { 0 } else { lights.len() as u32 };

        let mut textures = Vec::new();
        let mut texels = Vec::new();
        for t in &scene.textures {
            textures.push(TextureInfo {
                offset: texels.len() as u32,
                width: t.width,
                height: t.height,
                wrap: wrap_code(t.wrap_s) | wrap_code(t.wrap_t) << 8,
            });
            texels.extend_from_slice(&t.texels);
        }
        let materials = scene
            .materials
            .iter()
            .map(|m| layouts::Material {
                base_color: m.base_color.to_array(),
                base_color_texture: m.base_color_texture.unwrap_or(layouts::NO_TEXTURE),
                emission: m.emission.to_array(),
                double_sided: m.double_sided as u32,
            })
            .collect();

        let camera = &scene.camera;
        let tan_half = (camera.yfov * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let params = SceneParams {
            camera_position: camera.position.to_array(),
            light_count,
            camera_forward: camera.forward.to_array(),
            triangle_count: scene.triangles.len() as u32,
            camera_horizontal: (camera.right * tan_half * aspect).to_array(),
            camera_vertical: (camera.up * tan_half).to_array(),
            environment: scene.environment.to_array(),
            scene_radius,
            ..Default::default()
        };
        SceneData {
            params,
            nodes: bvh.nodes,
            triangle_vertices,
            triangle_shading,
            materials,
            lights,
            light_cdf: if light_cdf.is_empty() { vec![0.0] } else { light_cdf },
            textures,
            texels,
            bvh_depth: bvh.depth,
            sampler: SamplerData::default(),
        }
    }
}

/// Normalized running sums of `weights` (summed in f64), ending at exactly 1; empty when the
/// weights sum to zero.
pub fn discrete_cdf(weights: &[f32]) -> Vec<f32> {
    let total: f64 = weights.iter().map(|&w| w.max(0.0) as f64).sum();
    if !(total.is_finite() && total > 0.0) {
        return Vec::new();
    }
    let mut cdf = Vec::with_capacity(weights.len() + 1);
    let mut sum = 0.0f64;
    cdf.push(0.0);
    for &w in weights {
        sum += w.max(0.0) as f64;
        cdf.push((sum / total) as f32);
    }
    *cdf.last_mut().unwrap() = 1.0;
    cdf
}
