//! glTF's metallic-roughness BSDF on the CPU twin: sampling against its density, energy, and
//! reciprocity.

use crate::common::bsdf::*;
use glam::Vec3;
use strata::cpu::bsdf::{Bsdf, bsdf_f, bsdf_pdf, sample_bsdf};
use strata::device_data::scene_data::SceneData;
use strata::device_data::scene_data::MaterialModel;

fn cpu(scene: &SceneData, m: &Bsdf, wo: Vec3, inputs: &[[f32; 3]]) -> Vec<[[f32; 4]; 2]> {
    inputs
        .iter()
        .map(|&[u_lobe, u0, u1]| {
            let wi = sample_bsdf(scene, m, Vec3::Z, wo, u_lobe, [u0, u1]);
            let (pdf, f) = (bsdf_pdf(scene, m, Vec3::Z, wo, wi), bsdf_f(scene, m, Vec3::Z, wo, wi));
            [wi.extend(pdf).to_array(), f.extend(0.0).to_array()]
        })
        .collect()
}

#[test]
fn sampling_follows_the_pdf_for_every_lobe_mix() {
    check_sampling_follows_the_pdf(&cpu);
}

#[test]
fn a_white_material_returns_what_it_receives() {
    check_white_furnace(&cpu);
}

#[test]
fn a_tinted_coat_over_white_returns_everything_in_each_channel() {
    check_tinted_coat_furnace(&cpu);
}

#[test]
fn a_clearcoat_over_white_returns_everything_in_a_furnace() {
    check_clearcoat_furnace(&cpu);
}

/// Random directions above the surface, off its plane and normal by at least 0.01 in cos theta.
fn directions_above(seed: u64) -> impl FnMut() -> Vec3 {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(seed);
    move || {
        let z: f32 = rng.random::<f32>() * 0.98 + 0.01;
        let phi: f32 = rng.random::<f32>() * std::f32::consts::TAU;
        let s = (1.0 - z * z).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    }
}

#[test]
fn the_bsdf_is_reciprocal() {
    let mut direction = directions_above(5);
    let scenes = MODELS.map(bsdf_scene);
    for i in 0..10_000 {
        let scene = &scenes[(i / 4) % 2];
        let transmission = (i % 3) as f32 / 2.0;
        // Thin walls, and solids entered (eta 1.5) and left (1 / 1.5).
        let eta = [0.0, 0.0, 1.5, 1.0 / 1.5][i % 4];
        // A clearcoat on two materials in three, of roughness 0.05 to 0.8.
        let (clearcoat, clearcoat_roughness) = ((i % 3) as f32 / 2.0, 0.05 + (i % 4) as f32 / 4.0);
        let m = Bsdf { base_color: Vec3::new(0.9, 0.4, 0.1), metallic: (i % 5) as f32 / 4.0, roughness: 0.1 + (i % 7) as f32 / 7.0, specular: 1.0, f0: Vec3::splat(0.04), transmission, eta, clearcoat, clearcoat_roughness };
        let (a, b) = (direction(), direction());
        let (ab, ba) = (bsdf_f(scene, &m, Vec3::Z, a, b), bsdf_f(scene, &m, Vec3::Z, b, a));
        assert!((ab - ba).abs().max_element() <= 1e-5 * ab.max_element().max(1.0), "{m:?}: f({a}, {b}) = {ab}, f({b}, {a}) = {ba}");
        // Through the surface: from a in front to b' behind, and back, each seen from its own
        // side. A thin wall is symmetric; a solid's BTDF, which carries radiance, satisfies
        // f(a, b) / eta_a^2 = f(b, a) / eta_b^2 (Walter et al. 2007, after Veach 1997): with the
        // index 1 on a's side, f(a, b) eta^2 = f(b, a).
        let b_behind = Vec3::new(b.x, b.y, -b.z);
        let other_side = Bsdf { eta: if eta > 0.0 { 1.0 / eta } else { 0.0 }, ..m };
        let (through, back) = (bsdf_f(scene, &m, Vec3::Z, a, b_behind), bsdf_f(scene, &other_side, -Vec3::Z, b_behind, a));
        let scaled = if eta > 0.0 { through * eta * eta } else { through };
        assert!((scaled - back).abs().max_element() <= 1e-4 * back.max_element().max(1.0), "{m:?}: through {through}, back {back}");
        if eta == 0.0 {
            assert_eq!(through == Vec3::ZERO, transmission == 0.0 || m.metallic == 1.0, "{m:?}");
        }
    }
}

#[test]
fn without_a_specular_coat_it_is_lambertian() {
    // KHR_materials_specular's factor 0 on a dielectric: the base alone, f = albedo / pi,
    // sampled by the cosine.
    let m = Bsdf { base_color: Vec3::new(0.5, 0.25, 0.75), metallic: 0.0, roughness: 0.4, specular: 0.0, f0: Vec3::splat(0.04), transmission: 0.0, eta: 0.0, clearcoat: 0.0, clearcoat_roughness: 0.0 };
    let (wo, wi) = (Vec3::new(0.6, 0.0, 0.8), Vec3::new(-0.28, 0.96, 0.0).lerp(Vec3::Z, 0.5).normalize());
    for scene in MODELS.map(bsdf_scene) {
        assert!((bsdf_f(&scene, &m, Vec3::Z, wo, wi) - m.base_color / std::f32::consts::PI).abs().max_element() < 1e-7);
        assert!((bsdf_pdf(&scene, &m, Vec3::Z, wo, wi) - wi.z / std::f32::consts::PI).abs() < 1e-7);
    }
}

#[test]
fn the_coat_reflects_what_its_index_of_refraction_says() {
    check_reflectance_follows_the_index_of_refraction(&cpu);
}

#[test]
fn the_checked_in_albedo_table_is_what_its_quadrature_computes() {
    // A diagonal of entries, grazing to normal and smooth to rough, recomputed in f64 and printed
    // as the file prints them; and the file parses to the words the scene carries.
    use strata::device_data::albedo_tables::*;
    let rows = parse_table(include_str!("../../src/device_data/albedo_tables.txt"), ROUGHNESS_STEPS, COSINE_STEPS).unwrap();
    for (k, j) in [(0, 0), (0, 1), (3, 5), (8, 2), (16, 16), (24, 60), (64, 0), (64, 64)] {
        let fresh = table_entry(k, j).map(|e| format!("{e:.8}"));
        let stored = rows[k][j].map(|e| format!("{e:.8}"));
        assert_eq!(fresh, stored, "entry ({k}, {j}) at {:?}", table_point(k, j));
    }
    // The glass table's, from both sides, for glTF's default index 1.5 and others.
    let glass = parse_table(include_str!("../../src/device_data/glass_albedo_tables.txt"), 2 * GLASS_IOR_STEPS * GLASS_ROUGHNESS_STEPS, GLASS_COSINE_STEPS).unwrap();
    for (side, i, k, j) in [(0, 8, 0, 0), (1, 8, 0, 16), (0, 8, 32, 32), (1, 8, 16, 3), (0, 0, 10, 10), (1, 20, 32, 1), (1, 4, 5, 32)] {
        let fresh = glass_table_entry(side, i, k, j).map(|e| format!("{e:.8}"));
        let stored = glass[glass_row(side, i, k)][j].map(|e| format!("{e:.8}"));
        assert_eq!(fresh, stored, "glass entry ({side}, {i}, {k}, {j}) at ior {}, {:?}", glass_ior(i), glass_table_point(k, j));
    }
    let scene = bsdf_scene(MaterialModel::EnergyPreserving);
    let first = scene.params.albedo_table as usize;
    assert_eq!(first % 4, 0, "the table starts a texel");
    assert_eq!(&scene.distributions[first..], albedo_table_words());
    assert_eq!(albedo_table_words()[MULTIPLE_SCATTERING_TABLE..][..2], [COSINE_STEPS as u32 - 1, ROUGHNESS_STEPS as u32]);
}

#[test]
fn the_gltf_model_is_the_specifications_appendix() {
    // glTF 2.0, appendix B, written out afresh: mix(fresnel_mix(diffuse, specular), conductor,
    // metallic), with Schlick's Fresnel at the half vector on both and the coat's F0 from the
    // index of refraction; KHR_materials_transmission turns the diffuse base into the thin wall's
    // specular BTDF by its factor.
    use std::f32::consts::PI;
    use strata::cpu::bsdf::{ggx_alpha, ggx_d, ggx_visibility_factor};
    let scene = bsdf_scene(MaterialModel::GltfSpec);
    let mut direction = directions_above(9);
    for i in 0..2000 {
        let m = Bsdf { base_color: Vec3::new(0.9, 0.4, 0.1), metallic: (i % 5) as f32 / 4.0, roughness: 0.1 + (i % 7) as f32 / 7.0, specular: 1.0, f0: Vec3::splat(0.04), transmission: (i % 3) as f32 / 2.0, eta: 0.0, clearcoat: 0.0, clearcoat_roughness: 0.0 };
        let (wo, wi) = (direction(), direction());
        let h = (wo + wi).normalize();
        let alpha = ggx_alpha(m.roughness);
        let specular = ggx_d(alpha, h.z) * ggx_visibility_factor(alpha, wo.z) * ggx_visibility_factor(alpha, wi.z);
        let schlick = |f0: Vec3| f0 + (Vec3::ONE - f0) * (1.0 - wo.dot(h)).powi(5);
        let f = schlick(Vec3::splat(0.04)).x;
        let dielectric = (1.0 - f) * (1.0 - m.transmission) * m.base_color / PI + Vec3::splat(f * specular);
        let expected = (1.0 - m.metallic) * dielectric + m.metallic * schlick(m.base_color) * specular;
        let value = bsdf_f(&scene, &m, Vec3::Z, wo, wi);
        assert!((value - expected).abs().max_element() <= 1e-5 * expected.max_element().max(1.0), "{m:?}: {value} against the appendix's {expected}");
        // Through the wall: the mirrored lobe, weighted by what the coat's Fresnel passes.
        let behind = Vec3::new(wi.x, wi.y, -wi.z);
        let through = bsdf_f(&scene, &m, Vec3::Z, wo, behind);
        let expected = (1.0 - m.metallic) * m.transmission * m.base_color * (1.0 - f) * specular;
        assert!((through - expected).abs().max_element() <= 1e-5 * expected.max_element().max(1.0), "{m:?}: through {through}, the appendix's {expected}");
    }
}

#[test]
fn a_coloured_metal_and_a_coat_return_their_average_fresnel_series() {
    // Averaged over wo (cosine-weighted) as well as wi, a metal's albedo is that of its single
    // scattering, f0 E_avg + (1 - f0) E_w,avg with Schlick's Fresnel (the averages afresh, not
    // from the table: the estimate sees the true single scattering), plus what its
    // multiple-scattering lobe returns, F_ms (1 - E_avg) with F_ms = F_avg^2 E_avg / (1 - F_avg
    // (1 - E_avg)) and F_avg = f0 + (1 - f0) / 21 in closed form. Where single scattering's
    // average is F_avg E_avg (Kulla and Conty's premise), this sum is the geometric series of
    // bounces F_avg E_avg / (1 - F_avg (1 - E_avg)): the test prints how far it is, and for a
    // metal holds it within 0.02. The same for the dielectric coat alone, over a black base (f0
    // 0.04, white), whose single scattering falls short of that premise (0.053 against
    // F_avg E_avg = 0.076 at roughness 0.5: Schlick's weight lies at grazing angles, where E is
    // lowest), so that its series is printed only.
    use strata::cpu::bsdf::{ggx_average_albedo, multiple_scattering_colour, schlick_fresnel_average};
    use strata::cpu::sampling::sample_cosine_hemisphere;
    let scene = bsdf_scene(MaterialModel::EnergyPreserving);
    // Single scattering's averages afresh: 4 times the integral of (E, E_w) x^3 over x = sqrt(mu),
    // by the midpoints of 48 intervals.
    let exact_average = |roughness: f32| {
        let alpha = strata::cpu::bsdf::ggx_alpha(roughness) as f64;
        let n = 48;
        (0..n).fold([0.0f64; 2], |sum, i| {
            let x = (i as f64 + 0.5) / n as f64;
            let e = strata::device_data::albedo_tables::ggx_albedo(alpha, x * x);
            [sum[0] + 4.0 * e[0] * x.powi(3) / n as f64, sum[1] + 4.0 * e[1] * x.powi(3) / n as f64]
        })
    };
    let coloured = Bsdf { base_color: Vec3::new(0.95, 0.64, 0.54), metallic: 1.0, roughness: 0.0, specular: 1.0, f0: Vec3::splat(0.04), transmission: 0.0, eta: 0.0, clearcoat: 0.0, clearcoat_roughness: 0.0 };
    let coat = Bsdf { base_color: Vec3::ZERO, metallic: 0.0, ..coloured };
    for (material, f0) in [(coloured, coloured.base_color), (coat, coat.f0)] {
        for roughness in [0.25f32, 0.5, 1.0] {
            let m = Bsdf { roughness, ..material };
            let (inputs, directions) = (uniform_inputs(400_000, 77), uniform_inputs(400_000, 78));
            // Summed in f64: 400,000 terms near 1 in f32 would lose their low bits.
            let (mut sum, mut squares) = (glam::DVec3::ZERO, glam::DVec3::ZERO);
            for (&[u_lobe, u0, u1], &[v0, v1, _]) in inputs.iter().zip(&directions) {
                let wo = sample_cosine_hemisphere([v0, v1]);
                let wi = sample_bsdf(&scene, &m, Vec3::Z, wo, u_lobe, [u0, u1]);
                let pdf = bsdf_pdf(&scene, &m, Vec3::Z, wo, wi);
                let w = if pdf > 0.0 { (bsdf_f(&scene, &m, Vec3::Z, wo, wi) * wi.z / pdf).as_dvec3() } else { glam::DVec3::ZERO };
                (sum, squares) = (sum + w, squares + w * w);
            }
            let n = inputs.len() as f64;
            let mean = sum / n;
            let error = ((squares / n - mean * mean) / n).max(glam::DVec3::ZERO).map(f64::sqrt).as_vec3();
            let mean = mean.as_vec3();
            let average = ggx_average_albedo(&scene, roughness);
            let [e, e_w] = exact_average(roughness).map(|e| e as f32);
            let single = f0 * e + (Vec3::ONE - f0) * e_w;
            let f_avg = schlick_fresnel_average(f0);
            let expected = single + multiple_scattering_colour(f_avg, average.x) * (1.0 - average.x);
            let series = f_avg * average.x / (Vec3::ONE - f_avg * (1.0 - average.x));
            let name = format!("f0 {f0}, roughness {roughness}");
            eprintln!("{name}: albedo {mean} +- {error}, expected {expected}; the bounces' series {series}");
            assert!((mean - expected).abs().cmple(5.0 * error + Vec3::splat(2e-5)).all(), "{name}: {mean} +- {error}, not {expected}");
            assert!(material.metallic == 0.0 || (expected - series).abs().max_element() < 0.02, "{name}: {expected} strays from the series {series}");
        }
    }
}
