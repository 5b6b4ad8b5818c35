//! Twin of `shaders/lib/bsdf.wgsl`: the Lambertian BSDF (test harnesses) and glTF's
//! metallic-roughness BSDF, in either material model (`MATERIAL_*`), reading the GGX albedo
//! tables (`device_data::albedo_tables`) from the scene's distribution words.

use super::color::luminance;
use super::sampling::{cosine_hemisphere_pdf, frame_from_normal, frame_to_world, sample_cosine_hemisphere};
use crate::device_data::layouts::MATERIAL_GLTF_SPEC;
use super::distribution::{piecewise_2d_conditional, piecewise_constant_pdf, sample_piecewise_constant};
use crate::device_data::albedo_tables::{MIN_ALPHA, COSINE_STEPS, GLASS_COSINE_STEPS, GLASS_IOR_STEPS, GLASS_ROUGHNESS_STEPS, GLASS_TABLE, MULTIPLE_SCATTERING_TABLE, ROUGHNESS_STEPS};
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3, Vec4};
use std::f32::consts::{FRAC_1_PI, PI};

pub fn lambert_f(albedo: Vec3) -> Vec3 {
    albedo * FRAC_1_PI
}

pub fn sample_lambert(normal: Vec3, u: [f32; 2]) -> Vec3 {
    frame_to_world(&frame_from_normal(normal), sample_cosine_hemisphere(u))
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
    /// The coat's reflectance at normal incidence per channel, ((ior - 1) / (ior + 1))^2 (0.04 at
    /// glTF's default ior of 1.5) times KHR_materials_specular's colour, at most 1.
    pub f0: Vec3,
    /// KHR_materials_transmission: the share of the diffuse base that passes through instead.
    pub transmission: f32,
    /// For a solid dielectric (KHR_materials_volume), the index of refraction beyond the surface
    /// over the one on wo's side (the material's ior where the path enters it, 1/ior where it
    /// leaves); 0 for a thin wall, which transmits without bending.
    pub eta: f32,
    /// KHR_materials_clearcoat: a second dielectric GGX lobe over all of the above, its strength
    /// (0: none) and its perceptual roughness.
    pub clearcoat: f32,
    pub clearcoat_roughness: f32,
}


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
/// critical angle inside it (Schlick's, symmetric in the two sides, cannot), untinted: a solid's
/// interface is its index of refraction.
pub fn coat_fresnel(m: &Bsdf, cos: f32) -> Vec3 {
    if m.eta > 0.0 { Vec3::splat(m.specular * fresnel_dielectric(cos, m.eta)) } else { schlick_fresnel(m, cos) }
}

/// Schlick's approximation of the coat's reflectance from f0, times KHR_materials_specular's factor.
pub fn schlick_fresnel(m: &Bsdf, cos: f32) -> Vec3 {
    m.specular * (m.f0 + (Vec3::ONE - m.f0) * schlick_weight(cos))
}

/// The strongest channel: what the lobe choice weighs a coloured coat by (never starving it of
/// samples), and exactly the value of an uncoloured one.
pub fn max_channel(c: Vec3) -> f32 {
    c.x.max(c.y.max(c.z))
}

/// The coat's reflectance at n.wo as the lobe choice estimates it: Schlick's, which stays below 1,
/// so every lobe is sampled wherever it has weight. For a solid it leans on the exact Fresnel as
/// the surface gets smooth (by alpha): a smooth solid does reflect everything past the critical
/// angle, while a rough one's microfacets still transmit there.
pub fn lobe_fresnel(m: &Bsdf, n_o: f32) -> f32 {
    let schlick = max_channel(schlick_fresnel(m, n_o));
    if m.eta > 0.0 {
        let alpha = ggx_alpha(m.roughness);
        return (1.0 - alpha) * coat_fresnel(m, n_o).x.min(1.0 - 1e-3) + alpha * schlick;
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

/// The GGX albedo table's (E, E_w) at `roughness` and mu, interpolated bilinearly (in roughness
/// and in sqrt(mu), as its columns are spaced).
pub fn ggx_albedo(scene: &SceneData, roughness: f32, mu: f32) -> Vec2 {
    let (columns, rows) = ((COSINE_STEPS - 1) as u32, (ROUGHNESS_STEPS - 1) as u32);
    let x = mu.clamp(0.0, 1.0).sqrt() * columns as f32;
    let j = (x as u32).min(columns - 1);
    let y = roughness.clamp(0.0, 1.0) * rows as f32;
    let k = (y as u32).min(rows - 1);
    let (t, s) = (x - j as f32, y - k as f32);
    let row = |k: u32| {
        let texel = albedo_table_texel(scene, k * columns + j);
        Vec2::new(texel.x, texel.y).lerp(Vec2::new(texel.z, texel.w), t)
    };
    row(k).lerp(row(k + 1), s)
}

/// The table's cosine-weighted averages of (E, E_w) at `roughness`.
pub fn ggx_average_albedo(scene: &SceneData, roughness: f32) -> Vec2 {
    let (columns, rows) = ((COSINE_STEPS - 1) as u32, (ROUGHNESS_STEPS - 1) as u32);
    let y = roughness.clamp(0.0, 1.0) * rows as f32;
    let k = (y as u32).min(rows - 1);
    let texel = albedo_table_texel(scene, (rows + 1) * columns + k);
    Vec2::new(texel.x, texel.y).lerp(Vec2::new(texel.z, texel.w), y - k as f32)
}

/// The glass table's (E, E_t) for the interface of a solid of index `ior` seen from `side` (0
/// outside, 1 inside), at `roughness` and mu: trilinear in the index's sqrt(f0), roughness and
/// sqrt(mu), four texels.
pub fn glass_albedo(scene: &SceneData, side: u32, ior: f32, roughness: f32, mu: f32) -> Vec2 {
    let (columns, rows) = ((GLASS_COSINE_STEPS - 1) as u32, (GLASS_ROUGHNESS_STEPS - 1) as u32);
    let x = mu.clamp(0.0, 1.0).sqrt() * columns as f32;
    let j = (x as u32).min(columns - 1);
    let y = roughness.clamp(0.0, 1.0) * rows as f32;
    let k = (y as u32).min(rows - 1);
    let (i, r) = glass_ior_position(ior);
    let (t, s) = (x - j as f32, y - k as f32);
    let row = |i: u32, k: u32| {
        let texel = albedo_table_texel(scene, (GLASS_TABLE / 4) as u32 + ((side * GLASS_IOR_STEPS as u32 + i) * (rows + 1) + k) * columns + j);
        Vec2::new(texel.x, texel.y).lerp(Vec2::new(texel.z, texel.w), t)
    };
    let at = |i: u32| row(i, k).lerp(row(i, k + 1), s);
    at(i).lerp(at(i + 1), r)
}

/// The glass table's cosine-weighted averages of (E, E_t) for `ior` from `side`, at `roughness`.
pub fn glass_average_albedo(scene: &SceneData, side: u32, ior: f32, roughness: f32) -> Vec2 {
    let rows = (GLASS_ROUGHNESS_STEPS - 1) as u32;
    let y = roughness.clamp(0.0, 1.0) * rows as f32;
    let k = (y as u32).min(rows - 1);
    let (i, r) = glass_ior_position(ior);
    let at = |i: u32| {
        let texel = albedo_table_texel(scene, GLASS_AVERAGES_TEXEL + (side * GLASS_IOR_STEPS as u32 + i) * rows + k);
        Vec2::new(texel.x, texel.y).lerp(Vec2::new(texel.z, texel.w), y - k as f32)
    };
    at(i).lerp(at(i + 1), r)
}

/// The average Fresnel reflectance of a smooth interface of index `ior` seen from outside.
pub fn glass_fresnel_average(scene: &SceneData, ior: f32) -> f32 {
    let (i, r) = glass_ior_position(ior);
    let texel = albedo_table_texel(scene, GLASS_AVERAGES_TEXEL + 2 * GLASS_IOR_STEPS as u32 * (GLASS_ROUGHNESS_STEPS - 1) as u32 + i);
    texel.x + (texel.y - texel.x) * r
}

const GLASS_AVERAGES_TEXEL: u32 = (GLASS_TABLE / 4 + 2 * GLASS_IOR_STEPS * GLASS_ROUGHNESS_STEPS * (GLASS_COSINE_STEPS - 1)) as u32;

/// The glass table's index below `ior` and the fraction of the way to the next, in g = sqrt(f0)
/// = (ior - 1) / (ior + 1), spaced 1 / 40 (past ior 3, the last index's entries).
fn glass_ior_position(ior: f32) -> (u32, f32) {
    let z = ((ior - 1.0) / (ior + 1.0) * 40.0).clamp(0.0, (GLASS_IOR_STEPS - 1) as f32);
    let i = (z as u32).min(GLASS_IOR_STEPS as u32 - 2);
    (i, z - i as f32)
}

/// A solid's side of its interface as the glass table has it, 0 outside (eta > 1) and 1 inside,
/// and the solid's index of refraction.
fn glass_side(m: &Bsdf) -> (u32, f32) {
    if m.eta > 1.0 { (0, m.eta) } else { (1, 1.0 / m.eta) }
}

fn albedo_table_texel(scene: &SceneData, texel: u32) -> Vec4 {
    let first = (scene.params.albedo_table + 4 * texel) as usize;
    Vec4::from_array(std::array::from_fn(|c| f32::from_bits(scene.distributions[first + c])))
}

/// The energy-preserving model's terms at wo (Kulla and Conty 2017), which bsdf_f, bsdf_pdf and
/// the lobe choice share.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyTerms {
    /// The single-scattering GGX albedo E(n.wo) (Fresnel 1), and its average.
    pub albedo_o: f32,
    pub average: f32,
    /// The colour of the dielectric coat's multiple scattering (white), and the coat's albedo at
    /// n.wo and its average, single and multiple scattering: s (f0 E + (1 - f0) E_w) + F_ms (1 - E).
    pub coat_scattering: Vec3,
    pub coat_o: Vec3,
    pub coat_average: Vec3,
    /// For a solid's interface (1, 1, 1 and 0 for other surfaces): its albedo at n.wo,
    /// reflection and refraction together, s E + (1 - s) E_t; the averages of that albedo on
    /// wo's side and on the far side; and the share of what it loses that its
    /// multiple-scattering lobe reflects.
    pub glass_o: f32,
    pub glass_average: f32,
    pub glass_far_average: f32,
    pub glass_reflected_share: f32,
}

/// None in glTF's own model.
pub fn energy_terms(scene: &SceneData, m: &Bsdf, n_o: f32) -> Option<EnergyTerms> {
    if scene.params.material_model == MATERIAL_GLTF_SPEC {
        return None;
    }
    let (o, average) = (ggx_albedo(scene, m.roughness, n_o), ggx_average_albedo(scene, m.roughness));
    let coat_scattering = multiple_scattering_colour(coat_fresnel_average(m), average.x);
    let mut terms = EnergyTerms {
        albedo_o: o.x,
        average: average.x,
        coat_scattering,
        coat_o: coat_albedo(m, o, coat_scattering),
        coat_average: coat_albedo(m, average, coat_scattering),
        glass_o: 1.0,
        glass_average: 1.0,
        glass_far_average: 1.0,
        glass_reflected_share: 0.0,
    };
    if refracts(m) {
        let (side, ior) = glass_side(m);
        terms.glass_o = interface_albedo(m, glass_albedo(scene, side, ior, m.roughness, n_o));
        terms.glass_average = interface_albedo(m, glass_average_albedo(scene, side, ior, m.roughness));
        terms.glass_far_average = interface_albedo(m, glass_average_albedo(scene, 1 - side, ior, m.roughness));
        // Kulla and Conty's split of what the interface loses: from outside, the share that
        // reflects is the smooth interface's average Fresnel; from inside, the share that passes
        // out follows from reciprocity, (1 - x_out)(1 - E_out,avg) = ior^2 (1 - x_in)(1 - E_in,avg).
        let f_avg = m.specular * glass_fresnel_average(scene, ior);
        terms.glass_reflected_share = if side == 0 {
            f_avg
        } else {
            1.0 - ((1.0 - f_avg) * (1.0 - terms.glass_far_average) / (ior * ior * (1.0 - terms.glass_average).max(1e-6))).clamp(0.0, 1.0)
        };
    }
    Some(terms)
}

/// A solid interface's albedo from the glass table's (E, E_t) for KHR_materials_specular's
/// factor s on its Fresnel: s E + (1 - s) E_t.
fn interface_albedo(m: &Bsdf, e: Vec2) -> f32 {
    m.specular * e.x + (1.0 - m.specular) * e.y
}

/// A Schlick coat's albedo from the table's (E, E_w): s (f0 E + (1 - f0) E_w), exact for any f0,
/// plus what its multiple-scattering lobe of colour `scattering` returns of the 1 - E lost.
fn coat_albedo(m: &Bsdf, e: Vec2, scattering: Vec3) -> Vec3 {
    m.specular * (m.f0 * e.x + (Vec3::ONE - m.f0) * e.y) + scattering * (1.0 - e.x)
}

/// Kulla and Conty's multiple-scattering lobe without its colour, (1 - E(mu_o)) (1 - E(mu_i)) /
/// (pi (1 - E_avg)), with E_avg the average of the E at mu_i: what single scattering loses,
/// returned with the cosine-weighted shape that integrates, over mu_i, to exactly 1 - E(mu_o).
fn multiple_scattering(albedo_o: f32, albedo_i: f32, average_i: f32) -> f32 {
    (1.0 - albedo_o) * (1.0 - albedo_i) / (PI * (1.0 - average_i).max(1e-6))
}

/// The colour of multiple scattering (Kulla and Conty 2017): each further bounce between
/// microfacets reflects the average Fresnel F_avg, so what single scattering misses returns as
/// F_avg^2 E_avg / (1 - F_avg (1 - E_avg)) of it.
pub fn multiple_scattering_colour(f_avg: Vec3, average: f32) -> Vec3 {
    f_avg * f_avg * average / (Vec3::ONE - f_avg * (1.0 - average))
}

/// Schlick's Fresnel averaged over the hemisphere (cosine-weighted): f0 + (1 - f0) / 21.
pub fn schlick_fresnel_average(f0: Vec3) -> Vec3 {
    f0 + (Vec3::ONE - f0) / 21.0
}

/// The coat's average Fresnel (Schlick's, times KHR_materials_specular's factor): the colour of
/// its own multiple scattering, and the share of a thin wall's that stays on wo's side (the
/// rest passes through, tinted).
fn coat_fresnel_average(m: &Bsdf) -> Vec3 {
    m.specular * schlick_fresnel_average(m.f0)
}

/// Whether the surface scatters light through itself without bending it: a thin wall that
/// transmits (KHR_materials_transmission without a volume).
fn thin_wall(m: &Bsdf) -> bool {
    m.eta == 0.0 && m.transmission > 0.0
}

pub fn base_bsdf_f(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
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
            let single = refraction_half_vector(n, wo, wi, m.eta).map_or(0.0, |(h, denominator)| {
                (1.0 - coat_fresnel(m, wo.dot(h)).x) * ggx_d(alpha, n.dot(h)) * 4.0 * visibility * (wi.dot(h) * wo.dot(h)).abs() / denominator
            });
            // Kulla and Conty's lobe, the share of it that passes through.
            let scattered = energy_terms(scene, m, n_o).map_or(0.0, |t| {
                let (side, ior) = glass_side(m);
                let far_i = interface_albedo(m, glass_albedo(scene, 1 - side, ior, m.roughness, -n_i));
                (1.0 - t.glass_reflected_share) * multiple_scattering(t.glass_o, far_i, t.glass_far_average)
            });
            return through * (single + scattered) / (m.eta * m.eta);
        }
        let h = (wo + mirror(n, wi)).normalize();
        let lobe = ggx_d(alpha, n.dot(h)) * visibility;
        // Kulla and Conty's lobe, the share of it that passes through.
        let energy = if thin_wall(m) { energy_terms(scene, m, n_o) } else { None };
        let scattered = energy.map_or(Vec3::ZERO, |t| (Vec3::ONE - coat_fresnel_average(m)) * multiple_scattering(t.albedo_o, ggx_albedo(scene, m.roughness, -n_i).x, t.average));
        return through * ((Vec3::ONE - coat_fresnel(m, wo.dot(h))) * lobe + scattered);
    }
    let h = (wo + wi).normalize();
    let v_h = wo.dot(h);
    let alpha = ggx_alpha(m.roughness);
    let specular = ggx_d(alpha, n.dot(h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    let w = schlick_weight(v_h);
    let f_dielectric = coat_fresnel(m, v_h);
    let mut metal = (m.base_color + (Vec3::ONE - m.base_color) * w) * specular;
    let mut dielectric = f_dielectric * specular;
    let diffuse = lambert_f((1.0 - m.transmission) * m.base_color);
    match energy_terms(scene, m, n_o) {
        // glTF's appendix B: the coat's Fresnel at the half vector mixes the base and the coat.
        None => dielectric += (Vec3::ONE - f_dielectric) * diffuse,
        Some(t) => {
            let albedo_i = ggx_albedo(scene, m.roughness, n_i);
            dielectric += diffuse_weight(&t, coat_albedo(m, albedo_i, t.coat_scattering)) * diffuse;
            let lost = multiple_scattering(t.albedo_o, albedo_i.x, t.average);
            metal += multiple_scattering_colour(schlick_fresnel_average(m.base_color), t.average) * lost;
            // The coat's own over the base; a thin wall's, split between its sides.
            dielectric += (1.0 - m.transmission) * t.coat_scattering * lost;
            if thin_wall(m) {
                dielectric += m.transmission * coat_fresnel_average(m) * lost;
            }
            if refracts(m) {
                let (side, ior) = glass_side(m);
                let glass_i = interface_albedo(m, glass_albedo(scene, side, ior, m.roughness, n_i));
                dielectric += m.transmission * t.glass_reflected_share * multiple_scattering(t.glass_o, glass_i, t.glass_average);
            }
        }
    }
    (1.0 - m.metallic) * dielectric + m.metallic * metal
}

/// What the coat lets through to the diffuse base and back out, by albedo scaling (Kulla and
/// Conty 2017): (1 - E_coat(mu_o)) (1 - E_coat(mu_i)) / (1 - E_coat_avg), which is reciprocal
/// and returns to a white base exactly the 1 - E_coat(mu_o) that the coat does not reflect.
pub fn diffuse_weight(t: &EnergyTerms, coat_i: Vec3) -> Vec3 {
    (Vec3::ONE - t.coat_o) * (Vec3::ONE - coat_i) / (Vec3::ONE - t.coat_average).max(Vec3::splat(1e-6))
}

pub fn reflects(m: &Bsdf) -> bool {
    m.base_color != Vec3::ZERO || m.metallic > 0.0 || m.specular > 0.0 || m.clearcoat > 0.0
}

/// How often each lobe is sampled: the specular reflection, the transmission through the
/// microfacets, the multiple-scattering lobe on wo's side and (for a thin wall or a solid) behind
/// it; the cosine-weighted diffuse base takes the rest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LobeProbabilities {
    pub specular: f32,
    pub transmission: f32,
    pub multiple_scattering: f32,
    pub multiple_scattering_through: f32,
}

fn diffuse_probability(p: &LobeProbabilities) -> f32 {
    (1.0 - p.specular - p.transmission - p.multiple_scattering - p.multiple_scattering_through).max(0.0)
}

/// Each lobe's weight estimated from wo alone, with the Fresnel term at n.wo.
pub fn lobe_probabilities(m: &Bsdf, n_o: f32, energy: Option<EnergyTerms>) -> LobeProbabilities {
    let w = schlick_weight(n_o);
    let f_dielectric = lobe_fresnel(m, n_o);
    let specular = (1.0 - m.metallic) * f_dielectric + m.metallic * luminance(m.base_color + (Vec3::ONE - m.base_color) * w);
    let through = (1.0 - m.metallic) * (1.0 - f_dielectric) * luminance(m.base_color);
    let (diffuse, transmission) = (through * (1.0 - m.transmission), through * m.transmission);
    let (mut scattered, mut scattered_through) = (0.0, 0.0);
    if let Some(t) = energy {
        let lost = 1.0 - t.albedo_o;
        scattered = m.metallic * luminance(multiple_scattering_colour(schlick_fresnel_average(m.base_color), t.average)) * lost;
        scattered += (1.0 - m.metallic) * (1.0 - m.transmission) * max_channel(t.coat_scattering) * lost;
        // What a thin wall or a solid's interface loses, split between its two sides.
        let (share, wall) = if thin_wall(m) { (max_channel(coat_fresnel_average(m)), lost) } else if refracts(m) { (t.glass_reflected_share, 1.0 - t.glass_o) } else { (0.0, 0.0) };
        let wall = (1.0 - m.metallic) * m.transmission * wall;
        scattered += wall * share;
        scattered_through = wall * (1.0 - share) * luminance(m.base_color);
    }
    let total = specular + diffuse + transmission + scattered + scattered_through;
    if total <= 0.0 {
        return LobeProbabilities { specular: 0.0, transmission: 0.0, multiple_scattering: 0.0, multiple_scattering_through: 0.0 };
    }
    LobeProbabilities { specular: specular / total, transmission: transmission / total, multiple_scattering: scattered / total, multiple_scattering_through: scattered_through / total }
}

/// Kulla and Conty's lobe sampled, about +z: x = sqrt(mu_i) by the albedo table's density for
/// the row nearest `roughness` (it follows the lobe times the cosine; a solid's lobes, on either
/// side, are sampled by it too, close in shape), phi uniformly.
pub fn sample_multiple_scattering(scene: &SceneData, roughness: f32, u: [f32; 2]) -> Vec3 {
    let x = sample_piecewise_constant(&scene.distributions, multiple_scattering_row(scene, roughness), u[0]).x;
    let mu = x * x;
    let sin = (1.0 - mu * mu).max(0.0).sqrt();
    let phi = 2.0 * PI * u[1];
    Vec3::new(sin * phi.cos(), sin * phi.sin(), mu)
}

/// The density of that sample over solid angle at mu_i, p(x) / (4 pi x): d mu = 2 x dx, and phi
/// spreads it over 2 pi.
pub fn multiple_scattering_pdf(scene: &SceneData, roughness: f32, mu: f32) -> f32 {
    let x = mu.max(0.0).sqrt();
    if x == 0.0 {
        return 0.0;
    }
    piecewise_constant_pdf(&scene.distributions, multiple_scattering_row(scene, roughness), x) / (4.0 * PI * x)
}

fn multiple_scattering_row(scene: &SceneData, roughness: f32) -> u32 {
    let k = (roughness.clamp(0.0, 1.0) * (ROUGHNESS_STEPS - 1) as f32).round() as u32;
    piecewise_2d_conditional(&scene.distributions, scene.params.albedo_table + MULTIPLE_SCATTERING_TABLE as u32, k)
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

pub fn base_bsdf_pdf(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let (n_o, n_i) = (n.dot(wo), n.dot(wi));
    if n_o <= 0.0 || n_i == 0.0 {
        return 0.0;
    }
    let p = lobe_probabilities(m, n_o, energy_terms(scene, m, n_o));
    let alpha = ggx_alpha(m.roughness);
    if n_i < 0.0 {
        let scattered = if p.multiple_scattering_through > 0.0 { p.multiple_scattering_through * multiple_scattering_pdf(scene, m.roughness, -n_i) } else { 0.0 };
        if refracts(m) {
            // The visible normals' density times the Jacobian of the refraction, |wi.h| / (wi.h + wo.h / eta)^2.
            let Some((h, denominator)) = refraction_half_vector(n, wo, wi, m.eta) else { return scattered };
            return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) * wo.dot(h) / n_o * wi.dot(h).abs() / denominator + scattered;
        }
        let h = (wo + mirror(n, wi)).normalize();
        return p.transmission * ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) / (4.0 * n_o) + scattered;
    }
    let h = (wo + wi).normalize();
    let specular = ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot(h)) / (4.0 * n_o);
    let scattered = if p.multiple_scattering > 0.0 { p.multiple_scattering * multiple_scattering_pdf(scene, m.roughness, n_i) } else { 0.0 };
    p.specular * specular + scattered + diffuse_probability(&p) * cosine_hemisphere_pdf(n_i)
}

/// A direction by the lobes' mixture: `u_lobe` picks the lobe, `u` places the direction in it.
/// Zero where the specular reflection of a grazing wo would go below the surface.
pub fn sample_base_bsdf(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Vec3 {
    let frame = frame_from_normal(n);
    let n_o = n.dot(wo);
    if n_o <= 0.0 {
        return Vec3::ZERO;
    }
    let p = lobe_probabilities(m, n_o, energy_terms(scene, m, n_o));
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
    let reflected = p.specular + p.transmission + p.multiple_scattering;
    if u_lobe < reflected + p.multiple_scattering_through {
        let wi = frame_to_world(&frame, sample_multiple_scattering(scene, m.roughness, u));
        return if u_lobe >= reflected { mirror(n, wi) } else { wi };
    }
    frame_to_world(&frame, sample_cosine_hemisphere(u))
}

/// KHR_materials_clearcoat: a dielectric of index 1.5 (F0 0.04, Schlick's Fresnel) with its own
/// GGX roughness, over the base material (`base_bsdf_f`). Without a clearcoat the BSDF is the
/// base's, bit for bit.
pub const CLEARCOAT_F0: f32 = 0.04;

pub fn clearcoat_fresnel(cos: f32) -> f32 {
    CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * schlick_weight(cos)
}

/// The clearcoat's single-scattering albedo at mu (from the table's (E, E_w), exact for
/// Schlick's Fresnel), and its average over the hemisphere.
pub fn clearcoat_albedo(scene: &SceneData, m: &Bsdf, mu: f32) -> f32 {
    let e = ggx_albedo(scene, m.clearcoat_roughness, mu);
    m.clearcoat * (CLEARCOAT_F0 * e.x + (1.0 - CLEARCOAT_F0) * e.y)
}

pub fn clearcoat_average_albedo(scene: &SceneData, m: &Bsdf) -> f32 {
    let e = ggx_average_albedo(scene, m.clearcoat_roughness);
    m.clearcoat * (CLEARCOAT_F0 * e.x + (1.0 - CLEARCOAT_F0) * e.y)
}

/// The energy-preserving model's share of light the clearcoat passes to the base and back out,
/// by albedo scaling as the specular coat over the diffuse base: (1 - A(mu_o)) (1 - A(mu_i)) /
/// (1 - A_avg), reciprocal, so a white Lambertian base under it returns exactly the 1 - A(mu_o)
/// its lobe does not reflect.
pub fn clearcoat_albedo_scaling(scene: &SceneData, m: &Bsdf, n_o: f32, n_i: f32) -> f32 {
    (1.0 - clearcoat_albedo(scene, m, n_o)) * (1.0 - clearcoat_albedo(scene, m, n_i)) / (1.0 - clearcoat_average_albedo(scene, m)).max(1e-6)
}

/// What the clearcoat passes to the base's reflection: its albedo scaling, or as glTF writes
/// it, 1 - clearcoat F(v.h).
pub fn under_clearcoat(scene: &SceneData, m: &Bsdf, n_o: f32, n_i: f32, v_h: f32) -> f32 {
    if scene.params.material_model == MATERIAL_GLTF_SPEC {
        return 1.0 - m.clearcoat * clearcoat_fresnel(v_h);
    }
    clearcoat_albedo_scaling(scene, m, n_o, n_i)
}

/// What passes through the clearcoat both ways into what the base transmits (|n.wi| for n_i):
/// its albedo scaling, or as glTF would, its Fresnel at each.
pub fn through_clearcoat(scene: &SceneData, m: &Bsdf, n_o: f32, n_i: f32) -> f32 {
    if scene.params.material_model == MATERIAL_GLTF_SPEC {
        return (1.0 - m.clearcoat * clearcoat_fresnel(n_o)) * (1.0 - m.clearcoat * clearcoat_fresnel(n_i));
    }
    clearcoat_albedo_scaling(scene, m, n_o, n_i)
}

/// How often the clearcoat lobe is sampled: its Fresnel weight at n.wo; the base takes the rest.
pub fn clearcoat_probability(m: &Bsdf, n_o: f32) -> f32 {
    m.clearcoat * clearcoat_fresnel(n_o)
}

pub fn bsdf_f(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    let base = base_bsdf_f(scene, m, n, wo, wi);
    let (n_o, n_i) = (n.dot(wo), n.dot(wi));
    if m.clearcoat == 0.0 || n_o <= 0.0 || n_i == 0.0 {
        return base;
    }
    if n_i < 0.0 {
        return through_clearcoat(scene, m, n_o, -n_i) * base;
    }
    let h = (wo + wi).normalize();
    let v_h = wo.dot(h);
    let alpha = ggx_alpha(m.clearcoat_roughness);
    let coat = m.clearcoat * clearcoat_fresnel(v_h) * ggx_d(alpha, n.dot(h)) * ggx_visibility_factor(alpha, n_i) * ggx_visibility_factor(alpha, n_o);
    Vec3::splat(coat) + under_clearcoat(scene, m, n_o, n_i, v_h) * base
}

/// The clearcoat's lobe by its visible normals, mixed with the base's density.
pub fn bsdf_pdf(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let base = base_bsdf_pdf(scene, m, n, wo, wi);
    let (n_o, n_i) = (n.dot(wo), n.dot(wi));
    if m.clearcoat == 0.0 || n_o <= 0.0 || n_i == 0.0 {
        return base;
    }
    let c = clearcoat_probability(m, n_o);
    let coat = if n_i > 0.0 {
        let alpha = ggx_alpha(m.clearcoat_roughness);
        ggx_g1(alpha, n_o) * ggx_d(alpha, n.dot((wo + wi).normalize())) / (4.0 * n_o)
    } else {
        0.0
    };
    c * coat + (1.0 - c) * base
}

/// `u_lobe` below the clearcoat's probability samples its lobe; the rest, rescaled to [0, 1),
/// the base's lobes.
pub fn sample_bsdf(scene: &SceneData, m: &Bsdf, n: Vec3, wo: Vec3, u_lobe: f32, u: [f32; 2]) -> Vec3 {
    let n_o = n.dot(wo);
    if m.clearcoat == 0.0 || n_o <= 0.0 {
        return sample_base_bsdf(scene, m, n, wo, u_lobe, u);
    }
    let c = clearcoat_probability(m, n_o);
    if u_lobe >= c {
        return sample_base_bsdf(scene, m, n, wo, (u_lobe - c) / (1.0 - c), u);
    }
    let frame = frame_from_normal(n);
    let local_wo = Vec3::new(frame.tangent.dot(wo), frame.bitangent.dot(wo), n_o);
    let h = frame_to_world(&frame, sample_ggx_visible_normal(ggx_alpha(m.clearcoat_roughness), local_wo, u));
    let wi = 2.0 * wo.dot(h) * h - wo;
    if n.dot(wi) > 0.0 { wi } else { Vec3::ZERO }
}
