//! glTF's metallic-roughness BSDF on the CPU twin: sampling against its density, energy, and
//! reciprocity.

use crate::common::bsdf::*;
use glam::Vec3;
use strata::cpu::bsdf::{Bsdf, bsdf_f, bsdf_pdf, sample_bsdf};

fn cpu(m: &Bsdf, wo: Vec3, inputs: &[[f32; 3]]) -> Vec<[[f32; 4]; 2]> {
    inputs
        .iter()
        .map(|&[u_lobe, u0, u1]| {
            let wi = sample_bsdf(m, Vec3::Z, wo, u_lobe, [u0, u1]);
            let (pdf, f) = (bsdf_pdf(m, Vec3::Z, wo, wi), bsdf_f(m, Vec3::Z, wo, wi));
            [wi.extend(pdf).to_array(), f.extend(0.0).to_array()]
        })
        .collect()
}

#[test]
fn sampling_follows_the_pdf_for_every_lobe_mix() {
    check_sampling_follows_the_pdf(&cpu);
}

#[test]
fn a_white_material_reflects_at_most_what_it_receives() {
    for (roughness, degrees, metal, plastic) in check_white_furnace(&cpu) {
        eprintln!("roughness {roughness}, {degrees} degrees: white metal {metal:.4}, white plastic {plastic:.4}");
    }
}

#[test]
fn the_bsdf_is_reciprocal() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(5);
    let mut direction = || {
        let z: f32 = rng.random::<f32>() * 0.98 + 0.01;
        let phi: f32 = rng.random::<f32>() * std::f32::consts::TAU;
        let s = (1.0 - z * z).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    };
    for i in 0..10_000 {
        let transmission = (i % 3) as f32 / 2.0;
        // Thin walls, and solids entered (eta 1.5) and left (1 / 1.5).
        let eta = [0.0, 0.0, 1.5, 1.0 / 1.5][i % 4];
        let m = Bsdf { base_color: Vec3::new(0.9, 0.4, 0.1), metallic: (i % 5) as f32 / 4.0, roughness: 0.1 + (i % 7) as f32 / 7.0, specular: 1.0, f0: 0.04, transmission, eta };
        let (a, b) = (direction(), direction());
        let (ab, ba) = (bsdf_f(&m, Vec3::Z, a, b), bsdf_f(&m, Vec3::Z, b, a));
        assert!((ab - ba).abs().max_element() <= 1e-5 * ab.max_element().max(1.0), "{m:?}: f({a}, {b}) = {ab}, f({b}, {a}) = {ba}");
        // Through the surface: from a in front to b' behind, and back, each seen from its own
        // side. A thin wall is symmetric; a solid's BTDF, which carries radiance, satisfies
        // f(a, b) / eta_a^2 = f(b, a) / eta_b^2 (Walter et al. 2007, after Veach 1997): with the
        // index 1 on a's side, f(a, b) eta^2 = f(b, a).
        let b_behind = Vec3::new(b.x, b.y, -b.z);
        let other_side = Bsdf { eta: if eta > 0.0 { 1.0 / eta } else { 0.0 }, ..m };
        let (through, back) = (bsdf_f(&m, Vec3::Z, a, b_behind), bsdf_f(&other_side, -Vec3::Z, b_behind, a));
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
    let m = Bsdf { base_color: Vec3::new(0.5, 0.25, 0.75), metallic: 0.0, roughness: 0.4, specular: 0.0, f0: 0.04, transmission: 0.0, eta: 0.0 };
    let (wo, wi) = (Vec3::new(0.6, 0.0, 0.8), Vec3::new(-0.28, 0.96, 0.0).lerp(Vec3::Z, 0.5).normalize());
    assert!((bsdf_f(&m, Vec3::Z, wo, wi) - m.base_color / std::f32::consts::PI).abs().max_element() < 1e-7);
    assert!((bsdf_pdf(&m, Vec3::Z, wo, wi) - wi.z / std::f32::consts::PI).abs() < 1e-7);
}

#[test]
fn the_coat_reflects_what_its_index_of_refraction_says() {
    check_reflectance_follows_the_index_of_refraction(&cpu);
}
