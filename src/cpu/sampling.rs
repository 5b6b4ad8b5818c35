//! Twin of `shaders/lib/sampling.wgsl`: warps as pbrt's triplets (sample_X, X_pdf, invert_X), MIS
//! weights and the shading frame.

use super::rng::{ONE_MINUS_EPSILON, pcg4d, u32_to_unit_float};
use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI, TAU};

const INV_TWO_PI: f32 = 0.5 * FRAC_1_PI;
const INV_FOUR_PI: f32 = 0.25 * FRAC_1_PI;

/// Angle of (x, y) in [0, 1) turns.
pub fn turns(p: Vec2) -> f32 {
    let a = p.y.atan2(p.x) * INV_TWO_PI;
    if a < 0.0 { a + 1.0 } else { a }
}

// --- The unit disk ---

pub fn sample_disk_polar_naive(u: [f32; 2]) -> Vec2 {
    let theta = TAU * u[1];
    u[0] * Vec2::new(theta.cos(), theta.sin())
}

pub fn disk_polar_naive_pdf(p: Vec2) -> f32 {
    let r = p.length();
    if r > 0.0 && r < 1.0 { INV_TWO_PI / r } else { 0.0 }
}

pub fn invert_disk_polar_naive(p: Vec2) -> [f32; 2] {
    [p.length(), turns(p)]
}

pub fn sample_disk_polar(u: [f32; 2]) -> Vec2 {
    let theta = TAU * u[1];
    u[0].sqrt() * Vec2::new(theta.cos(), theta.sin())
}

pub fn invert_disk_polar(p: Vec2) -> [f32; 2] {
    [p.dot(p), turns(p)]
}

pub fn uniform_disk_pdf(p: Vec2) -> f32 {
    if p.dot(p) <= 1.000_001 { FRAC_1_PI } else { 0.0 }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiskRejection {
    pub point: Vec2,
    pub candidates: u32,
}

pub fn sample_disk_rejection(u: [f32; 2], seed: u32) -> DiskRejection {
    let mut candidate = Vec2::new(2.0 * u[0] - 1.0, 2.0 * u[1] - 1.0);
    for attempt in 1..64u32 {
        if candidate.dot(candidate) < 1.0 {
            return DiskRejection { point: candidate, candidates: attempt };
        }
        let h = pcg4d([seed, attempt, 0x5eed, 0]);
        candidate = Vec2::new(2.0 * u32_to_unit_float(h[0]) - 1.0, 2.0 * u32_to_unit_float(h[1]) - 1.0);
    }
    DiskRejection { point: Vec2::ZERO, candidates: 64 }
}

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

pub fn invert_concentric_disk(p: Vec2) -> [f32; 2] {
    if p.x == 0.0 && p.y == 0.0 {
        return [0.5, 0.5];
    }
    let r = p.length();
    let mut theta = p.y.atan2(p.x);
    if theta < -FRAC_PI_4 {
        theta += TAU;
    }
    let offset = if theta < FRAC_PI_4 {
        Vec2::new(r, r * theta / FRAC_PI_4)
    } else if theta < 3.0 * FRAC_PI_4 {
        Vec2::new(r * (FRAC_PI_2 - theta) / FRAC_PI_4, r)
    } else if theta < 5.0 * FRAC_PI_4 {
        Vec2::new(-r, -r * (theta - PI) / FRAC_PI_4)
    } else {
        Vec2::new(-r * (3.0 * FRAC_PI_2 - theta) / FRAC_PI_4, -r)
    };
    let u = (0.5 * (offset + Vec2::ONE)).clamp(Vec2::ZERO, Vec2::splat(ONE_MINUS_EPSILON));
    [u.x, u.y]
}

// --- Directions ---

pub fn sample_uniform_sphere(u: [f32; 2]) -> Vec3 {
    let z = 1.0 - 2.0 * u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u[1];
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_sphere_pdf() -> f32 {
    INV_FOUR_PI
}

pub fn invert_uniform_sphere(w: Vec3) -> [f32; 2] {
    [0.5 * (1.0 - w.z), turns(w.truncate())]
}

pub fn sample_uniform_hemisphere(u: [f32; 2]) -> Vec3 {
    let z = u[0];
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = TAU * u[1];
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_hemisphere_pdf(w: Vec3) -> f32 {
    if w.z >= 0.0 { INV_TWO_PI } else { 0.0 }
}

pub fn invert_uniform_hemisphere(w: Vec3) -> [f32; 2] {
    [w.z, turns(w.truncate())]
}

pub fn sample_uniform_cone(u: [f32; 2], one_minus_cos_max: f32) -> Vec3 {
    let one_minus_cos = u[0] * one_minus_cos_max;
    let cos_theta = 1.0 - one_minus_cos;
    let sin_theta = (one_minus_cos * (2.0 - one_minus_cos)).max(0.0).sqrt();
    let phi = TAU * u[1];
    Vec3::new(sin_theta * phi.cos(), sin_theta * phi.sin(), cos_theta)
}

pub fn uniform_cone_pdf(one_minus_cos_max: f32) -> f32 {
    INV_TWO_PI / one_minus_cos_max
}

pub fn invert_uniform_cone(w: Vec3, one_minus_cos_max: f32) -> [f32; 2] {
    let one_minus_cos = w.truncate().dot(w.truncate()) / (1.0 + w.z);
    [one_minus_cos / one_minus_cos_max, turns(w.truncate())]
}

/// Malley's method.
pub fn sample_cosine_hemisphere(u: [f32; 2]) -> Vec3 {
    let d = sample_concentric_disk(u);
    let z = (1.0 - d.x * d.x - d.y * d.y).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta.max(0.0) * FRAC_1_PI
}

pub fn invert_cosine_hemisphere(w: Vec3) -> [f32; 2] {
    invert_concentric_disk(w.truncate())
}

// --- Triangles ---

pub fn sample_uniform_triangle(u: [f32; 2]) -> Vec3 {
    let s = u[0].sqrt();
    let b0 = 1.0 - s;
    let b1 = u[1] * s;
    Vec3::new(b0, b1, 1.0 - b0 - b1)
}

pub fn uniform_triangle_pdf(b: Vec3) -> f32 {
    if b.cmpge(Vec3::ZERO).all() { 2.0 } else { 0.0 }
}

pub fn invert_uniform_triangle(b: Vec3) -> [f32; 2] {
    let s = 1.0 - b.x;
    [s * s, if s > 0.0 { b.y / s } else { 0.0 }]
}

// --- Power functions ---

pub fn sample_power(u: f32, n: f32) -> f32 {
    u.powf(1.0 / (n + 1.0))
}

pub fn power_pdf(x: f32, n: f32) -> f32 {
    if (0.0..=1.0).contains(&x) { (n + 1.0) * x.powf(n) } else { 0.0 }
}

pub fn invert_power(x: f32, n: f32) -> f32 {
    x.powf(n + 1.0)
}

// --- Area to solid angle ---

pub fn area_to_solid_angle_pdf(pdf_area: f32, distance_squared: f32, cos_surface: f32) -> f32 {
    let c = cos_surface.abs();
    if c < 1e-7 || distance_squared <= 0.0 {
        return 0.0;
    }
    let pdf = pdf_area * distance_squared / c;
    if pdf.to_bits() & 0x7f80_0000 == 0x7f80_0000 { 0.0 } else { pdf }
}

/// Veach's power heuristic from the ratio of the pdfs (no overflow for huge pdfs).
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN pdfs take the zero-weight branches
pub fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    if !(pdf_a > 0.0) {
        return 0.0;
    }
    if !(pdf_b > 0.0) {
        return 1.0;
    }
    if pdf_a == pdf_b {
        return 0.5;
    }
    if pdf_a > pdf_b {
        let r = pdf_b / pdf_a;
        return 1.0 / (1.0 + r * r);
    }
    let r = pdf_a / pdf_b;
    let r2 = r * r;
    r2 / (1.0 + r2)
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
