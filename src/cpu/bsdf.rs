//! Twin of `shaders/lib/bsdf.wgsl`: the Lambertian BSDF.

use super::sampling::{cosine_hemisphere_pdf, frame_from_normal, frame_to_world, sample_cosine_hemisphere};
use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

pub fn lambert_f(albedo: Vec3) -> Vec3 {
    albedo * FRAC_1_PI
}

pub fn sample_lambert(normal: Vec3, u: [f32; 2]) -> Vec3 {
    frame_to_world(&frame_from_normal(normal), sample_cosine_hemisphere(u))
}

pub fn lambert_pdf(normal: Vec3, wi: Vec3) -> f32 {
    cosine_hemisphere_pdf(normal.dot(wi).max(0.0))
}
