//! Twin of `shaders/lib/scene.wgsl`'s functions that compute: per-corner attributes and texture
//! coordinates. Its storage accessors (`load_material`, `load_light`, ...) have no twins here:
//! the CPU indexes `SceneData`'s arrays directly.

use crate::device_data::layouts::TriangleShading;
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec4};

/// A per-corner attribute (tangents, colours) starting at shading texel `first`, interpolated
/// at barycentrics (b1, b2).
pub fn interpolate_corners(scene: &SceneData, first: u32, b1: f32, b2: f32) -> Vec4 {
    (1.0 - b1 - b2) * load_corner(scene, first) + b1 * load_corner(scene, first + 1) + b2 * load_corner(scene, first + 2)
}

/// Shading texel `texel` past the triangles' records: a corner attribute.
pub fn load_corner(scene: &SceneData, texel: u32) -> Vec4 {
    Vec4::from(scene.scene.corner_attributes[texel as usize - 5 * scene.scene.triangle_shading.len()])
}

/// A triangle's texture coordinates at its corners in the set `texture` reads.
pub fn texture_uvs(scene: &SceneData, texture: u32, a: &TriangleShading) -> [Vec2; 3] {
    if scene.scene.textures[texture as usize].uv_set == 0 {
        return [a.uv0, a.uv1, a.uv2].map(Vec2::from);
    }
    if a.second_uvs == 0 {
        return [Vec2::ZERO; 3];
    }
    [0, 1, 2].map(|k| load_corner(scene, a.second_uvs + k).truncate().truncate())
}

/// The texture coordinates at barycentrics (b1, b2).
pub fn interpolate_uvs(uvs: [Vec2; 3], b1: f32, b2: f32) -> Vec2 {
    (1.0 - b1 - b2) * uvs[0] + b1 * uvs[1] + b2 * uvs[2]
}
