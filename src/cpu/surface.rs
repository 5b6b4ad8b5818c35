//! Twin of `shaders/lib/surface.wgsl`: the shading point at a hit.

use super::bsdf::Bsdf;
use super::motion::{triangle_normals, triangle_positions};
use super::intersect::interpolation_error;
use super::texture::sample_texture;
use crate::gpu::layouts::NO_TEXTURE;
use crate::render::scene_data::SceneData;
use glam::{Vec2, Vec3};

#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub position: Vec3,
    pub position_error: Vec3,
    pub geometric_normal: Vec3,
    pub shading_normal: Vec3,
    pub area: f32,
    pub front_face: bool,
    /// The material there (its base colour textured).
    pub bsdf: Bsdf,
    pub emission: Vec3,
    pub light: u32,
}

pub fn surface_at(scene: &SceneData, triangle: u32, b1: f32, b2: f32, direction: Vec3, time: f32) -> Surface {
    let [p0, p1, p2] = triangle_positions(scene, triangle, time);
    let attributes = &scene.triangle_shading[triangle as usize];
    let [n0, n1, n2] = triangle_normals(
        scene,
        triangle,
        time,
        [attributes.normal0, attributes.normal1, attributes.normal2].map(Vec3::from),
    );
    let material = &scene.materials[attributes.material as usize];
    let b0 = 1.0 - b1 - b2;
    let position = b0 * p0 + b1 * p1 + b2 * p2;
    let c = (p1 - p0).cross(p2 - p0);
    let area = 0.5 * c.length();
    let n = c.normalize();
    let front_face = n.dot(direction) < 0.0;
    let side = if front_face { 1.0 } else { -1.0 };
    let geometric_normal = side * n;
    let interpolated = b0 * n0 + b1 * n1 + b2 * n2;
    let mut shading_normal = side * interpolated.normalize();
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN normal must take this branch too
    if !(shading_normal.dot(-direction) > 0.0) {
        shading_normal = geometric_normal;
    }
    let mut bsdf = Bsdf {
        base_color: Vec3::from(material.base_color),
        metallic: material.metallic,
        roughness: material.roughness,
        specular: material.specular,
    };
    let uv = b0 * Vec2::from(attributes.uv0) + b1 * Vec2::from(attributes.uv1) + b2 * Vec2::from(attributes.uv2);
    if material.base_color_texture != NO_TEXTURE {
        bsdf.base_color *= sample_texture(scene, material.base_color_texture, uv).truncate();
    }
    if material.metallic_roughness_texture != NO_TEXTURE {
        let t = sample_texture(scene, material.metallic_roughness_texture, uv);
        bsdf.metallic *= t.z;
        bsdf.roughness *= t.y;
    }
    let emits = front_face || material.double_sided != 0;
    Surface {
        position,
        position_error: interpolation_error(Vec3::new(b0, b1, b2), p0, p1, p2),
        geometric_normal,
        shading_normal,
        area,
        front_face,
        bsdf,
        emission: if emits { Vec3::from(material.emission) } else { Vec3::ZERO },
        light: attributes.light,
    }
}
