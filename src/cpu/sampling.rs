//! Twin of `shaders/lib/sampling.wgsl`: warps, MIS weights and the shading frame.

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4};

/// Shirley and Chiu's concentric map (1997).
pub fn sample_concentric_disk(u: [f32; 2]) -> Vec2 {
    let offset = Vec2::new(2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    if offset.x == 0.0 && offset.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if offset.x.abs() > offset.y.abs() {
        (offset.x, FRAC_PI_4 * (offset.y / offset.x))
    } else {
        (offset.y, FRAC_PI_2 - FRAC_PI_4 * (offset.x / offset.y))
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// Malley's method.
pub fn sample_cosine_hemisphere(u: [f32; 2]) -> Vec3 {
    let d = sample_concentric_disk(u);
    let z = (1.0 - d.x * d.x - d.y * d.y).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta * FRAC_1_PI
}

pub fn sample_uniform_triangle(u: [f32; 2]) -> Vec3 {
    let s = u[0].sqrt();
    let b0 = 1.0 - s;
    let b1 = u[1] * s;
    Vec3::new(b0, b1, 1.0 - b0 - b1)
}

pub fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    let a = pdf_a * pdf_a;
    let b = pdf_b * pdf_b;
    if a + b == 0.0 { 0.0 } else { a / (a + b) }
}

#[derive(Clone, Copy, Debug)]
pub struct Frame {
    pub tangent: Vec3,
    pub bitangent: Vec3,
    pub normal: Vec3,
}

/// Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017).
pub fn frame_from_normal(n: Vec3) -> Frame {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    Frame {
        tangent: Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        bitangent: Vec3::new(b, sign + n.y * n.y * a, -n.y),
        normal: n,
    }
}

pub fn frame_to_world(f: &Frame, v: Vec3) -> Vec3 {
    f.tangent * v.x + f.bitangent * v.y + f.normal * v.z
}
