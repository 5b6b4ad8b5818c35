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
    /// KHR_materials_transmission: the share of the diffuse base that passes through instead.
    pub transmission: f32,
    /// For a solid dielectric (KHR_materials_volume), the index of refraction beyond the surface
    /// over the one on wo's side (the material's ior where the path enters it, 1/ior where it
    /// leaves); 0 for a thin wall, which transmits without bending.
    pub eta: f32,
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

/// The Fresnel reflectance of unpolarized light at a smooth dielectric interface, for a
/// direction at `cos_i` to the normal on the near side and `eta` the far side's index over the
/// near side's; 1 under total internal reflection.
pub fn fresnel_dielectric(cos_i: f32, eta: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (parallel * parallel + perpendicular * perpendicular)
}

/// The dielectric coat's reflectance at `cos` to the microfacet (or surface) normal, times
/// KHR_materials_specular's factor: Schlick's approximation from f0, as glTF writes it, or for a
/// solid dielectric the exact Fresnel of its interface, which reflects everything past the
/// critical angle inside it (Schlick's, symmetric in the two sides, cannot).
pub fn coat_fresnel(m: &Bsdf, cos: f32) -> f32 {
    if m.eta > 0.0 { m.specular * fresnel_dielectric(cos, m.eta) } else { schlick_fresnel(m, cos) }
}

/// Schlick's approximation of the coat's reflectance from f0, times KHR_materials_specular's factor.
pub fn schlick_fresnel(m: &Bsdf, cos: f32) -> f32 {
    m.specular * (m.f0 + (1.0 - m.f0) * schlick_weight(cos))
}

/// The coat's reflectance at n.wo as the lobe choice estimates it: Schlick's, which stays below 1,
/// so every lobe is sampled wherever it has weight. For a solid it leans on the exact Fresnel as
/// the surface gets smooth (by alpha): a smooth solid does reflect everything past the critical
/// angle, while a rough one's microfacets still transmit there.
pub fn lobe_fresnel(m: &Bsdf, n_o: f32) -> f32 {
    let schlick = schlick_fresnel(m, n_o);
    if m.eta > 0.0 {
        let alpha = ggx_alpha(m.roughness);
        return (1.0 - alpha) * coat_fresnel(m, n_o).min(1.0 - 1e-3) + alpha * schlick;
    }
    schlick
}

/// Whether light crossing the surface bends: into or out of a solid, unless the indices on its
/// two sides match (eta 1, where Walter et al.'s half vector wo + eta wi vanishes for the straight
/// path; such an interface is left to the thin wall's lobe, which passes light straight on).
pub fn refracts(m: &Bsdf) -> bool {
    m.eta > 0.0 && m.eta != 1.0
}

/// wo refracted through the microfacet of normal h (on wo's side) into the far side, whose index
/// over the near side's is `eta`; None under total internal reflection.
pub fn refract(wo: Vec3, h: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = wo.dot(h);
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wo / eta + (cos_i / eta - cos_t) * h)
}

/// The microfacet normal that refracts wi into wo (Walter et al., "Microfacet Models for
/// Refraction through Rough Surfaces", EGSR 2007), on wo's side of n, and the denominator of the
/// Jacobian of the refraction, (wi.h + wo.h / eta)^2; None where either direction meets the
/// microfacet from behind.
pub fn refraction_half_vector(n: Vec3, wo: Vec3, wi: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    let mut h = (wi * eta + wo).normalize();
    if h.dot(n) < 0.0 {
        h = -h;
    }
    let (o_h, i_h) = (wo.dot(h), wi.dot(h));
    if !(o_h > 0.0 && i_h < 0.0) {
        return None;
    }
    let denominator = i_h + o_h / eta;
    Some((h, denominator * denominator))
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
        let alpha = ggx_alpha(m.roughness);
        let visibility = ggx_visibility_factor(alpha, -n_i) * ggx_visibility_factor(alpha, n_o);
        let through = (1.0 - m.metallic) * m.transmission * m.base_color;
        if refracts(m) {
            // Walter et al.'s BTDF with the separable Smith term (D G1 G1 = 4 D V V n.wo |n.wi|),
            // divided by eta^2: radiance is compressed into the denser side (Veach 1997, 5.2).
            let Some((h, denominator)) = refraction_half_vector(n, wo, wi, m.eta) else { return Vec3::ZERO };
            let lobe = ggx_d(alpha, n.dot(h)) * 4.0 * visibility * (wi.dot(h) * wo.dot(h)).abs() / denominator;
            return through * (1.0 - coat_fresnel(m, wo.dot(h))) * lobe / (m.eta * m.eta);
        }
        let h = (wo + mirror(n, wi)).normalize();
        let lobe = ggx_d(alpha, n.dot(h)) * visibility;
        return through * (1.0 - coat_fresnel(m, wo.dot(h))) * lobe;
    }
    let h = (wo + wi).normalize();
    let v_h = wo.dot(h);
    let alpha = ggx_alpha(m.roughness);
    let specular = ggx_d(alpha, n.dot(h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    let w = schlick_weight(v_h);
    let f_dielectric = coat_fresnel(m, v_h);
    let dielectric = diffuse_weight(m, n_o, n_i) * (1.0 - m.transmission) * m.base_color * FRAC_1_PI + Vec3::splat(f_dielectric * specular);
    let metal = (m.base_color + (Vec3::ONE - m.base_color) * w) * specular;
    (1.0 - m.metallic) * dielectric + m.metallic * metal
}

/// What the coat lets through to the diffuse base and back out: (1 - F(n.wo)) (1 - F(n.wi)), not
/// glTF's 1 - F(v.h), which gains energy at grazing angles (`shaders/lib/bsdf.wgsl` says why).
pub fn diffuse_weight(m: &Bsdf, n_o: f32, n_i: f32) -> f32 {
    (1.0 - coat_fresnel(m, n_o)) * (1.0 - coat_fresnel(m, n_i))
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
    let f_dielectric = lobe_fresnel(m, n_o);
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
        if refracts(m) {
            // The visible normals' density times the Jacobian of the refraction, |wi.h| / (wi.h + wo.h / eta)^2.
            let Some((h, denominator)) = refraction_half_vector(n, wo, wi, m.eta) else { return 0.0 };
            return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) * wo.dot(h) / n_o * wi.dot(h).abs() / denominator;
        }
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
        if u_lobe >= p.specular && refracts(m) {
            return match refract(wo, h, m.eta) {
                Some(wi) if n.dot(wi) < 0.0 => wi,
                _ => Vec3::ZERO,
            };
        }
        let wi = 2.0 * wo.dot(h) * h - wo;
        if n.dot(wi) <= 0.0 {
            return Vec3::ZERO;
        }
        return if u_lobe >= p.specular { mirror(n, wi) } else { wi };
    }
    frame_to_world(&frame, sample_cosine_hemisphere(u))
}
