//! Twin of `shaders/lib/bsdf.wgsl`: the Lambertian BSDF (test harnesses) and glTF's
//! metallic-roughness BSDF.

use super::color::luminance;
use super::sampling::{cosine_hemisphere_pdf, frame_from_normal, frame_to_world, sample_cosine_hemisphere};
use glam::Vec3;
use std::f32::consts::{FRAC_1_PI, PI};

pub fn lambert_f(albedo: Vec3) -> Vec3 {
    albedo * FRAC_1_PI
}

pub fn sample_lambert(normal: Vec3, u: [f32; 2]) -> Vec3 {
    frame_to_world(&frame_from_normal(normal), sample_cosine_hemisphere(u))
}

pub fn lambert_pdf(normal: Vec3, wi: Vec3) -> f32 {
    cosine_hemisphere_pdf(normal.dot(wi).max(0.0))
}

/// The material at a shading point (`Bsdf` in the WGSL).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bsdf {
    pub base_color: Vec3,
    pub metallic: f32,
    pub roughness: f32,
    /// KHR_materials_specular's factor on the dielectric coat (1 in core glTF, 0 for a pure
    /// Lambertian base).
    pub specular: f32,
    /// The coat's reflectance at normal incidence, ((ior - 1) / (ior + 1))^2 (0.04 at glTF's
    /// default ior of 1.5).
    pub f0: f32,
    /// KHR_materials_transmission: the share of the diffuse base a thin wall passes instead.
    pub transmission: f32,
}

/// The reflectance at normal incidence of a dielectric of index `ior` in air.
pub fn f0_of_ior(ior: f32) -> f32 {
    ((ior - 1.0) / (ior + 1.0)).powi(2)
}

pub const MIN_ALPHA: f32 = 1e-3;

pub fn ggx_alpha(roughness: f32) -> f32 {
    (roughness * roughness).max(MIN_ALPHA)
}

pub fn ggx_d(alpha: f32, n_h: f32) -> f32 {
    if n_h <= 0.0 {
        return 0.0;
    }
    let a2 = alpha * alpha;
    let t = n_h * n_h * (a2 - 1.0) + 1.0;
    a2 / (PI * t * t)
}

pub fn ggx_visibility_factor(alpha: f32, n_x: f32) -> f32 {
    let a2 = alpha * alpha;
    1.0 / (n_x + (a2 + (1.0 - a2) * n_x * n_x).sqrt())
}

pub fn ggx_g1(alpha: f32, n_x: f32) -> f32 {
    2.0 * n_x * ggx_visibility_factor(alpha, n_x)
}

fn schlick_weight(v_h: f32) -> f32 {
    let m = (1.0 - v_h).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// The mirror image of a direction through the surface's plane (thin-walled transmission).
pub fn mirror(n: Vec3, w: Vec3) -> Vec3 {
    w - 2.0 * n.dot(w) * n
}

pub fn bsdf_f(m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    let (n_o, n_i) = (n.dot(wo), n.dot(wi));
    if n_o <= 0.0 || n_i == 0.0 {
        return Vec3::ZERO;
    }
    if n_i < 0.0 {
        if m.transmission == 0.0 {
            return Vec3::ZERO;
        }
        let h = (wo + mirror(n, wi)).normalize();
        let alpha = ggx_alpha(m.roughness);
        let lobe = ggx_d(alpha, n.dot(h)) * ggx_visibility_factor(alpha, -n_i) * ggx_visibility_factor(alpha, n_o);
        let f_dielectric = m.specular * (m.f0 + (1.0 - m.f0) * schlick_weight(wo.dot(h)));
        return (1.0 - m.metallic) * (1.0 - f_dielectric) * m.transmission * m.base_color * lobe;
    }
    let h = (wo + wi).normalize();
    let v_h = wo.dot(h);
    let alpha = ggx_alpha(m.roughness);
    let specular = ggx_d(alpha, n.dot(h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    let w = schlick_weight(v_h);
    let f_dielectric = m.specular * (m.f0 + (1.0 - m.f0) * w);
    let dielectric = diffuse_weight(m, n_o, n_i) * (1.0 - m.transmission) * m.base_color * FRAC_1_PI + Vec3::splat(f_dielectric * specular);
    let metal = (m.base_color + (Vec3::ONE - m.base_color) * w) * specular;
    (1.0 - m.metallic) * dielectric + m.metallic * metal
}

/// What the coat lets through to the diffuse base and back out: (1 - F(n.wo)) (1 - F(n.wi)), not
/// glTF's 1 - F(v.h), which gains energy at grazing angles (`shaders/lib/bsdf.wgsl` says why).
pub fn diffuse_weight(m: &Bsdf, n_o: f32, n_i: f32) -> f32 {
    let coat = m.specular * (1.0 - m.f0);
    let f_o = m.specular * m.f0 + coat * schlick_weight(n_o);
    let f_i = m.specular * m.f0 + coat * schlick_weight(n_i);
    (1.0 - f_o) * (1.0 - f_i)
}

pub fn reflects(m: &Bsdf) -> bool {
    m.base_color != Vec3::ZERO || m.metallic > 0.0 || m.specular > 0.0
}

/// How often the specular and transmission lobes are sampled (the diffuse lobe takes the rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeProbabilities {
    pub specular: f32,
    pub transmission: f32,
}

pub fn lobe_probabilities(m: &Bsdf, n_o: f32) -> LobeProbabilities {
    let w = schlick_weight(n_o);
    let f_dielectric = m.specular * (m.f0 + (1.0 - m.f0) * w);
    let specular = (1.0 - m.metallic) * f_dielectric + m.metallic * luminance(m.base_color + (Vec3::ONE - m.base_color) * w);
    let through = (1.0 - m.metallic) * (1.0 - f_dielectric) * luminance(m.base_color);
    let (diffuse, transmission) = (through * (1.0 - m.transmission), through * m.transmission);
    let total = specular + diffuse + transmission;
    if total <= 0.0 {
        return LobeProbabilities { specular: 0.0, transmission: 0.0 };
    }
    LobeProbabilities { specular: specular / total, transmission: transmission / total }
}

/// Heitz, "Sampling the GGX Distribution of Visible Normals" (JCGT 2018), in the shading frame.
pub fn sample_ggx_visible_normal(alpha: f32, wo: Vec3, u: [f32; 2]) -> Vec3 {
    let vh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
    let lensq = vh.x * vh.x + vh.y * vh.y;
    let t1 = if lensq > 0.0 { Vec3::new(-vh.y, vh.x, 0.0) / lensq.sqrt() } else { Vec3::X };
    let t2 = vh.cross(t1);
    let r = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
    let nh = p1 * t1 + p2 * t2 + (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt() * vh;
    Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(0.0)).normalize()
}

pub fn bsdf_pdf(m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let (n_o, n_i) = (n.dot(wo), n.dot(wi));
    if n_o <= 0.0 || n_i == 0.0 {
        return 0.0;
    }
    let p = lobe_probabilities(m, n_o);
    let alpha = ggx_alpha(m.roughness);
    if n_i < 0.0 {
        let h = (wo + mirror(n, wi)).normalize();
        return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) / (4.0 * n_o);
    }
    let h = (wo + wi).normalize();
    let specular = ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) / (4.0 * n_o);
    p.specular * specular + (1.0 - p.specular - p.transmission) * cosine_hemisphere_pdf(n_i)
}

pub fn sample_bsdf(m: &Bsdf, n: Vec3, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Vec3 {
    let frame = frame_from_normal(n);
    let n_o = n.dot(wo);
    if n_o <= 0.0 {
        return Vec3::ZERO;
    }
    let p = lobe_probabilities(m, n_o);
    if u_lobe < p.specular + p.transmission {
        let local_wo = Vec3::new(frame.tangent.dot(wo), frame.bitangent.dot(wo), n_o);
        let h = frame_to_world(&frame, sample_ggx_visible_normal(ggx_alpha(m.roughness), local_wo, u));
        let wi = 2.0 * wo.dot(h) * h - wo;
        if n.dot(wi) <= 0.0 {
            return Vec3::ZERO;
        }
        return if u_lobe >= p.specular { mirror(n, wi) } else { wi };
    }
    frame_to_world(&frame, sample_cosine_hemisphere(u))
}
