//! Twin of `shaders/lib/surface.wgsl`: the shading point at a hit.

use super::bsdf::Bsdf;
use super::motion::{triangle_normals, triangle_positions};
use super::intersect::interpolation_error;
use super::texture::{sample_texture, sample_texture_footprint};
use super::scene::{interpolate_corners, interpolate_uvs, texture_uvs};
use crate::device_data::layouts::{NO_TEXTURE, PROJECTION_ORTHOGRAPHIC, TriangleShading};
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3, Vec4};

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
    /// Where the ray leaves a solid (a back face): its absorption coefficient, which the
    /// segment that reached here crossed; zero elsewhere.
    pub absorption: Vec3,
}

/// A tangent-space normal in world space, in the triangle's frame from its texture coordinates.
pub fn apply_normal_map(n: Vec3, p: [Vec3; 3], uv: [Vec2; 3], local: Vec3) -> Vec3 {
    let (dp1, dp2) = (p[1] - p[0], p[2] - p[0]);
    let (duv1, duv2) = (uv[1] - uv[0], uv[2] - uv[0]);
    let r = duv1.x * duv2.y - duv1.y * duv2.x;
    let tangent = dp1 * duv2.y - dp2 * duv1.y;
    let bitangent = dp2 * duv1.x - dp1 * duv2.x;
    let t = tangent - n * n.dot(tangent);
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must keep n
    if r == 0.0 || !(t.dot(t) > 0.0) {
        return n;
    }
    let tu = t.normalize() * r.signum();
    let b = n.cross(tu) * if n.cross(tu).dot(bitangent) * r.signum() > 0.0 { -1.0 } else { 1.0 };
    let mapped = (local.x * tu + local.y * b + local.z * n).normalize();
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(mapped.dot(mapped) > 0.0) {
        return n;
    }
    mapped
}

/// A tangent-space normal in world space in the frame of the file's tangent (w: the bitangent's sign).
pub fn apply_normal_map_with_tangent(n: Vec3, tangent: glam::Vec4, local: Vec3) -> Vec3 {
    let t = tangent.truncate() - n * n.dot(tangent.truncate());
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must keep n
    if !(t.dot(t) > 0.0) {
        return n;
    }
    let tu = t.normalize();
    let b = n.cross(tu) * if tangent.w >= 0.0 { 1.0 } else { -1.0 };
    let mapped = (local.x * tu + local.y * b + local.z * n).normalize();
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    if !(mapped.dot(mapped) > 0.0) {
        return n;
    }
    mapped
}

pub fn footprint_width(scene: &SceneData, p: Vec3, n: Vec3, direction: Vec3, spread: f32) -> f32 {
    let distance = if scene.params.projection == PROJECTION_ORTHOGRAPHIC { 1.0 } else { (p - Vec3::from(scene.params.camera_position)).length() };
    spread * distance / n.dot(direction).abs().max(1e-6)
}

pub fn surface_texture(scene: &SceneData, texture: u32, a: &TriangleShading, b1: f32, b2: f32, width: f32, double_area: f32) -> Vec4 {
    let uvs = texture_uvs(scene, texture, a);
    let mut footprint = 0.0;
    if width > 0.0 {
        let (e1, e2) = (uvs[1] - uvs[0], uvs[2] - uvs[0]);
        footprint = width * ((e1.x * e2.y - e1.y * e2.x).abs() / double_area).sqrt();
    }
    sample_texture_footprint(scene, texture, interpolate_uvs(uvs, b1, b2), footprint)
}

pub fn surface_at(scene: &SceneData, triangle: u32, b1: f32, b2: f32, direction: Vec3, time: f32, footprint_spread: f32) -> Surface {
    let [p0, p1, p2] = triangle_positions(scene, triangle, time);
    let attributes = &scene.scene.triangle_shading[triangle as usize];
    let [n0, n1, n2] = triangle_normals(
        scene,
        triangle,
        time,
        [attributes.normal0, attributes.normal1, attributes.normal2].map(Vec3::from),
    );
    let material = &scene.scene.materials[attributes.material as usize];
    let b0 = 1.0 - b1 - b2;
    let position = b0 * p0 + b1 * p1 + b2 * p2;
    let c = (p1 - p0).cross(p2 - p0);
    let area = 0.5 * c.length();
    let n = c.normalize();
    let front_face = n.dot(direction) < 0.0;
    let side = if front_face { 1.0 } else { -1.0 };
    let geometric_normal = side * n;
    let mut interpolated = (b0 * n0 + b1 * n1 + b2 * n2).normalize();
    let mut bsdf = Bsdf {
        base_color: Vec3::from(material.base_color),
        metallic: material.metallic,
        roughness: material.roughness,
        specular: material.specular,
        // KHR_materials_specular's colour tints f0 (clamped at 1 once its texture is read too).
        f0: material.f0 * Vec3::from(material.specular_color),
        transmission: material.transmission,
        // A solid's index ratio: into it through its front faces (glTF's outward normals), out
        // of it through its back faces.
        eta: if material.volume_ior == 0.0 {
            0.0
        } else if front_face {
            material.volume_ior
        } else {
            1.0 / material.volume_ior
        },
        clearcoat: material.clearcoat,
        clearcoat_roughness: material.clearcoat_roughness,
    };
    if attributes.colors != 0 {
        bsdf.base_color *= interpolate_corners(scene, attributes.colors, b1, b2).truncate();
    }
    let mut emission = Vec3::from(material.emission);
    let width = footprint_width(scene, position, n, direction, footprint_spread);
    let double_area = c.length();
    let texture = |t: u32, width: f32| surface_texture(scene, t, attributes, b1, b2, width, double_area);
    if material.base_color_texture != NO_TEXTURE {
        bsdf.base_color *= texture(material.base_color_texture, width).truncate();
    }
    if material.metallic_roughness_texture != NO_TEXTURE {
        let t = texture(material.metallic_roughness_texture, width);
        bsdf.metallic *= t.z;
        bsdf.roughness *= t.y;
    }
    if material.normal_texture != NO_TEXTURE {
        let uvs = texture_uvs(scene, material.normal_texture, attributes);
        let t = sample_texture(scene, material.normal_texture, interpolate_uvs(uvs, b1, b2)).truncate() * 2.0 - Vec3::ONE;
        let local = Vec3::new(t.x * material.normal_scale, t.y * material.normal_scale, t.z);
        interpolated = if attributes.tangents != 0 {
            apply_normal_map_with_tangent(interpolated, interpolate_corners(scene, attributes.tangents, b1, b2), local)
        } else {
            apply_normal_map(interpolated, [p0, p1, p2], uvs, local)
        };
    }
    if material.emissive_texture != NO_TEXTURE {
        emission *= texture(material.emissive_texture, 0.0).truncate();
    }
    if material.transmission_texture != NO_TEXTURE {
        bsdf.transmission *= texture(material.transmission_texture, width).x;
    }
    if material.specular_texture != NO_TEXTURE {
        bsdf.specular *= texture(material.specular_texture, width).w;
    }
    if material.clearcoat_texture != NO_TEXTURE {
        bsdf.clearcoat *= texture(material.clearcoat_texture, width).x;
    }
    if material.clearcoat_roughness_texture != NO_TEXTURE {
        bsdf.clearcoat_roughness *= texture(material.clearcoat_roughness_texture, width).y;
    }
    if material.specular_color_texture != NO_TEXTURE {
        bsdf.f0 *= texture(material.specular_color_texture, width).truncate();
    }
    bsdf.f0 = bsdf.f0.min(Vec3::ONE);
    let mut shading_normal = side * interpolated;
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // a NaN normal must take this branch too
    if !(shading_normal.dot(-direction) > 0.0) {
        shading_normal = geometric_normal;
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
        emission: if emits { emission } else { Vec3::ZERO },
        light: attributes.light,
        absorption: if front_face { Vec3::ZERO } else { Vec3::from(material.absorption) },
    }
}
