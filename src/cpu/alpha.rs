//! Twin of `shaders/lib/alpha.wgsl`: glTF's alpha modes in the traversal.

use super::rng::{pcg4d, u32_to_unit_float};
use super::scene::{interpolate_corners, interpolate_uvs, texture_uvs};
use super::texture::sample_texture;
use crate::device_data::layouts::{ALPHA_MASK, NO_TEXTURE};
use crate::device_data::scene_data::SceneData;
use glam::Vec3;

/// Whether a ray from `origin` (its inverse direction given) that meets the triangle at
/// barycentrics (b1, b2) stops there.
pub fn stops_at(scene: &SceneData, triangle: u32, b1: f32, b2: f32, origin: Vec3, inverse_direction: Vec3) -> bool {
    let flag = scene.scene.triangle_vertices[3 * triangle as usize + 2][3].to_bits();
    if flag == 0 {
        return true;
    }
    let material = &scene.scene.materials[flag as usize - 1];
    let mut alpha = material.alpha;
    let a = &scene.scene.triangle_shading[triangle as usize];
    if material.base_color_texture != NO_TEXTURE {
        let uvs = texture_uvs(scene, material.base_color_texture, a);
        alpha *= sample_texture(scene, material.base_color_texture, interpolate_uvs(uvs, b1, b2)).w;
    }
    if a.colors != 0 {
        alpha *= interpolate_corners(scene, a.colors, b1, b2).w;
    }
    if material.alpha_mode == ALPHA_MASK {
        return alpha >= material.alpha_cutoff;
    }
    let (o, d) = (origin.to_array().map(f32::to_bits), inverse_direction.to_array().map(f32::to_bits));
    let h = pcg4d([o[0] ^ d[1], o[1] ^ d[2], o[2] ^ d[0], triangle]);
    u32_to_unit_float(h[0]) < alpha
}
