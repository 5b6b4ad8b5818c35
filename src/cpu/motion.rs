//! Twin of `shaders/lib/motion.wgsl`: moving triangles, keyed at evenly spaced instants of the
//! shutter interval and linear between keys.

use crate::device_data::scene_data::SceneData;
use glam::Vec3;

/// Texels per key: three corners, three shading normals.
pub const TEXELS_PER_KEY: u32 = 6;

#[derive(Clone, Copy, Debug)]
pub struct MotionKey {
    pub texel: u32,
    pub fraction: f32,
}

/// `time` in [0, 1) across the shutter.
pub fn motion_key(first_key: u32, segments: u32, time: f32) -> MotionKey {
    let x = time * segments as f32;
    let k = (x as u32).min(segments - 1);
    MotionKey { texel: first_key + TEXELS_PER_KEY * k, fraction: x - k as f32 }
}

fn texel(scene: &SceneData, i: u32) -> [f32; 4] {
    scene.scene.triangle_vertices[i as usize]
}

fn keyed_vector(scene: &SceneData, key: MotionKey, i: u32) -> Vec3 {
    let a = Vec3::from_slice(&texel(scene, key.texel + i)[..3]);
    let b = Vec3::from_slice(&texel(scene, key.texel + TEXELS_PER_KEY + i)[..3]);
    (1.0 - key.fraction) * a + key.fraction * b
}

/// The key at or before `time` of a moving triangle.
fn triangle_key(scene: &SceneData, triangle: u32, time: f32) -> MotionKey {
    let first_key = texel(scene, 3 * triangle)[3].to_bits();
    let segments = texel(scene, 3 * triangle + 1)[3].to_bits();
    motion_key(first_key, segments, time)
}

pub fn is_moving(scene: &SceneData, triangle: u32) -> bool {
    texel(scene, 3 * triangle)[3].to_bits() != 0
}

pub fn still_positions(scene: &SceneData, triangle: u32) -> [Vec3; 3] {
    [0, 1, 2].map(|c| Vec3::from_slice(&texel(scene, 3 * triangle + c)[..3]))
}

/// A moving triangle's corners at `time`.
pub fn moving_positions(scene: &SceneData, triangle: u32, time: f32) -> [Vec3; 3] {
    let key = triangle_key(scene, triangle, time);
    [0, 1, 2].map(|i| keyed_vector(scene, key, i))
}

/// Any triangle's corners at `time`.
pub fn triangle_positions(scene: &SceneData, triangle: u32, time: f32) -> [Vec3; 3] {
    if is_moving(scene, triangle) { moving_positions(scene, triangle, time) } else { still_positions(scene, triangle) }
}

/// The triangle's shading normals at `time`; `normals` are those it has if it stays put.
pub fn triangle_normals(scene: &SceneData, triangle: u32, time: f32, normals: [Vec3; 3]) -> [Vec3; 3] {
    if !is_moving(scene, triangle) {
        return normals;
    }
    let key = triangle_key(scene, triangle, time);
    [3, 4, 5].map(|i| keyed_vector(scene, key, i))
}
