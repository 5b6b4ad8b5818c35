//! The checks of glTF's metallic-roughness BSDF, written once against a sampler of it, so the cpu
//! binary runs them on the CPU twin and the gpu binary on the WGSL (`shaders/test/bsdf_test.wgsl`).

use super::chi2::{chi2_test, corrected_significance};
use super::warps::{Binning, cell_probabilities};
use glam::Vec3;
use strata::cpu::bsdf::{Bsdf, bsdf_f, bsdf_pdf};
use strata::device_data::scene_data::SceneData;
use strata::device_data::scene_data::MaterialModel;

/// One BSDF sample per input (u_lobe, u0, u1) for the material `m` about the normal +z and the
/// outgoing direction `wo`, in the material model and with the albedo table of `scene`: (wi,
/// pdf) and (f, 0) as the sampler computes them; wi is zero where the sample is lost below the
/// surface.
pub type BsdfSampler<'a> = &'a dyn Fn(&SceneData, &Bsdf, Vec3, &[[f32; 3]]) -> Vec<[[f32; 4]; 2]>;

pub const MODELS: [MaterialModel; 2] = [MaterialModel::EnergyPreserving, MaterialModel::GltfSpec];

/// What the BSDF reads beside its material, the GGX albedo table and the material model, in a
/// scene with a metal (so that the GPU compiles its microfacet code).
pub fn bsdf_scene(model: MaterialModel) -> SceneData {
    let mut scene = strata::scene::load_default(None).unwrap().scene;
    scene.materials[0].metallic = 1.0;
    let mut data = SceneData::new(&scene, 4, 4);
    data.choose(|c| c.material_model = model);
    data
}

/// The materials and directions tested: a diffuse-heavy plastic, half-metal, full metal, a
/// plastic that transmits half and all of its base through a thin wall, and solid glass entered
/// (eta 1.5) and left (1 / 1.5, with total internal reflection past 42 degrees); then a plastic,
/// a metal and a thin wall under a clearcoat (KHR_materials_clearcoat, its roughness 0.3 and
/// 0.5, as sharp as the binning resolves), and a plastic and a thin wall whose coat is tinted
/// (KHR_materials_specular's colour, F0 per channel); at three roughnesses and three angles of
/// incidence (normal, 45 degrees, grazing at 80).
pub fn cases() -> Vec<(String, Bsdf, Vec3)> {
    let mut out = Vec::new();
    let plain = [(0.0, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0), (0.0, 1.0, 1.5), (0.0, 1.0, 1.0 / 1.5)].map(|(m, t, e)| (m, t, e, 0.0, 0.0));
    let coated = [(0.0, 0.0, 0.0, 1.0, 0.3), (1.0, 0.0, 0.0, 0.5, 0.5), (0.0, 1.0, 0.0, 1.0, 0.3)];
    let grey = Vec3::splat(0.04);
    let mut materials: Vec<_> = plain.into_iter().chain(coated).map(|(m, t, e, c, r)| (m, t, e, c, r, grey)).collect();
    // KHR_materials_specular's colour on a plastic and on a thin wall: F0 per channel.
    let tinted = Vec3::new(0.04, 0.02, 0.01);
    materials.extend([(0.0, 0.0, 0.0, 0.0, 0.0, tinted), (0.0, 1.0, 0.0, 0.0, 0.0, tinted)]);
    for (metallic, transmission, eta, clearcoat, clearcoat_roughness, f0) in materials {
        for roughness in [0.3, 0.6, 1.0] {
            for degrees in [0.0f32, 45.0, 80.0] {
                let t = degrees.to_radians();
                let bsdf = Bsdf { base_color: Vec3::new(0.8, 0.5, 0.2), metallic, roughness, specular: 1.0, f0, transmission, eta, clearcoat, clearcoat_roughness };
                let coat = if clearcoat > 0.0 { format!(", clearcoat {clearcoat} of roughness {clearcoat_roughness}") } else { String::new() };
                let tint = if f0 != grey { format!(", F0 {f0}") } else { String::new() };
                let name = format!("metallic {metallic}, transmission {transmission}, eta {eta}{coat}{tint}, roughness {roughness}, wo at {degrees} degrees");
                out.push((name, bsdf, Vec3::new(t.sin(), 0.0, t.cos())));
            }
        }
    }
    out
}

pub fn uniform_inputs(count: usize, seed: u64) -> Vec<[f32; 3]> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(seed);
    (0..count).map(|_| [rng.random(), rng.random(), rng.random()]).collect()
}

/// Sampled directions binned over the sphere in (theta, phi), against each cell's probability
/// from `bsdf_pdf` (the CPU twin's), plus a cell for the samples lost (a specular reflection
/// below the surface), expected with the probability the pdf leaves over the sphere: the
/// density must be the sampler's and integrate to what it keeps. Each sample's own pdf must
/// agree with it.
pub fn check_sampling_follows_the_pdf(sample: BsdfSampler) {
    let cases = cases();
    let significance = corrected_significance((MODELS.len() * cases.len()) as u32);
    for model in MODELS {
        let scene = bsdf_scene(model);
        check_sampling_in(&scene, sample, &cases, significance);
    }
}

fn check_sampling_in(scene: &SceneData, sample: BsdfSampler, cases: &[(String, Bsdf, Vec3)], significance: f64) {
    let model = scene.params.material_model;
    for (k, (name, m, wo)) in cases.iter().enumerate() {
        let name = &format!("model {model}, {name}");
        let outputs = sample(scene, m, *wo, &uniform_inputs(200_000, 7000 + k as u64));
        let (m, wo) = (*m, *wo);
        // Cells even in the polar angle, not in its cosine: a lobe refracted straight into glass
        // is a third as wide as the microfacets' spread (an eighth of a cosine cell at
        // roughness 0.3), which the cells' quadrature could not resolve in cos theta.
        let binning = Binning {
            nx: 32,
            ny: 32,
            a_range: (0.0, std::f64::consts::PI),
            b_range: (0.0, std::f64::consts::TAU),
            cell_of: |s| {
                let w = Vec3::new(s[0], s[1], s[2]);
                ((w.length() - 1.0).abs() < 1e-4).then(|| ((w.z.clamp(-1.0, 1.0) as f64).acos(), (w.y.atan2(w.x) as f64).rem_euclid(std::f64::consts::TAU)))
            },
            density: Box::new(move |theta: f64, phi: f64| {
                let (s, z) = theta.sin_cos();
                let wi = Vec3::new((s * phi.cos()) as f32, (s * phi.sin()) as f32, z as f32);
                bsdf_pdf(scene, &m, Vec3::Z, wo, wi) as f64 * s
            }),
        };
        let mut probabilities = cell_probabilities(&binning);
        let kept: f64 = probabilities.iter().sum();
        assert!(kept <= 1.0 + 1e-3, "{name}: the pdf integrates to {kept} over the sphere");
        probabilities.push((1.0 - kept).max(0.0));
        let mut counts = vec![0.0; probabilities.len()];
        for [s, _] in &outputs {
            let wi = Vec3::new(s[0], s[1], s[2]);
            if wi == Vec3::ZERO {
                *counts.last_mut().unwrap() += 1.0;
                continue;
            }
            let pdf = bsdf_pdf(scene, &m, Vec3::Z, wo, wi);
            assert!((s[3] - pdf).abs() <= 1e-3 * pdf.max(1.0), "{name}: a sample's pdf {} against {pdf} for {wi}", s[3]);
            let (theta, phi) = (binning.cell_of)(s).unwrap_or_else(|| panic!("{name}: {wi} is not a unit vector"));
            let i = ((theta / std::f64::consts::PI * 32.0) as usize).min(31);
            let j = ((phi / std::f64::consts::TAU * 32.0) as usize).min(31);
            counts[j * 32 + i] += 1.0;
        }
        chi2_test(name, &counts, &probabilities, significance).unwrap_or_else(|e| panic!("{e}"));
    }
}

/// The white furnace, E[f cos / pdf] over wi at a fixed wo: what a white metal, plastic (the coat
/// over the diffuse base), thin glass, half-transmitting plastic or solid glass (entered, left,
/// index-matched) returns of what it receives, at roughness 0 to 1 and wo from 0 to 89 degrees.
/// - Energy-preserving: 1 for all but solid glass, up to the albedo table's interpolation, which
///   the expected value includes (1 + E - E_table at wo for the multiple-scattering lobes, the
///   coat's own for the base: what the table misses of the single scattering, which the lobes
///   then fail to top up), from a fresh f64 quadrature; and the table must be within 3e-3 of it
///   (it is within 5e-4 but at grazing angles on nearly smooth surfaces: 2.1e-3 at 89 degrees and
///   roughness 0.05).
///   The same for solid glass, entered and left, against its own table (`glass_albedo`), which
///   must be within 1e-2 of the quadrature (interpolating between indices of refraction, it
///   is furthest at grazing angles from inside). An index-matched solid scatters once: at most
///   1, and 1 when smooth.
/// - glTF's: a white metal loses what single-scattering GGX loses, at most 1.
///
/// What a solid transmits is weighed by eta^2, undoing the compression of radiance into the
/// denser side (energy, not radiance, is conserved). Each estimate must agree with the integral
/// of f |cos| (where the lobes are broad enough to integrate on a grid), which it estimates only if
/// every direction where f > 0 can be sampled. Returns rows of (model, roughness, degrees, albedos
/// of the metal, plastic and thin glass).
pub fn check_white_furnace(sample: BsdfSampler) -> Vec<(MaterialModel, f32, f32, [f64; 3])> {
    use strata::device_data::albedo_tables::ggx_albedo as quadrature;
    let mut table = Vec::new();
    for model in MODELS {
        let scene = bsdf_scene(model);
        // On the table's rows and between them.
        for roughness in [0.0f32, 0.05, 0.25, 0.3, 0.5, 0.75, 1.0] {
            for degrees in [0.0f32, 45.0, 80.0, 89.0] {
                let t = degrees.to_radians();
                let wo = Vec3::new(t.sin(), 0.0, t.cos());
                // The single-scattering albedos (E, E_w) at wo afresh, and as the table has them.
                let alpha = strata::cpu::bsdf::ggx_alpha(roughness) as f64;
                let exact = quadrature(alpha, wo.z as f64);
                let tabulated = strata::cpu::bsdf::ggx_albedo(&scene, roughness, wo.z);
                let missed = [exact[0] - tabulated.x as f64, exact[1] - tabulated.y as f64];
                assert!(missed[0].abs() < 3e-3 && missed[1].abs() < 3e-3, "roughness {roughness}, {degrees} degrees: the albedo table has {tabulated}, the quadrature {exact:?}");
                let albedo_of = |metallic: f32, transmission: f32, eta: f32| {
                    let m = Bsdf { base_color: Vec3::ONE, metallic, roughness, specular: 1.0, f0: Vec3::splat(0.04), transmission, eta, clearcoat: 0.0, clearcoat_roughness: 0.0 };
                    let name = format!("{model:?}: metallic {metallic}, transmission {transmission}, eta {eta}, roughness {roughness}, {degrees} degrees");
                    let outputs = sample(&scene, &m, wo, &uniform_inputs(100_000, 9000 + (roughness * 8.0) as u64 + degrees as u64));
                    let energy = |below: bool| if below && eta > 0.0 { (eta * eta) as f64 } else { 1.0 };
                    let weights: Vec<f64> = outputs
                        .iter()
                        .map(|[s, f]| if s[3] > 0.0 { f[1] as f64 * s[2].abs() as f64 / s[3] as f64 * energy(s[2] < 0.0) } else { 0.0 })
                        .collect();
                    let n = weights.len() as f64;
                    let mean = weights.iter().sum::<f64>() / n;
                    let variance = weights.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (n - 1.0);
                    let error = (variance / n).sqrt();
                    // What the energy-preserving model returns: 1 plus what its tables miss.
                    let expected = if model == MaterialModel::GltfSpec || eta == 1.0 {
                        None
                    } else if eta == 0.0 {
                        // The coat's share of what the table misses goes to the base, the rest
                        // to the multiple-scattering lobe.
                        let coat = ((1.0 - metallic) * (1.0 - transmission)) as f64;
                        Some(1.0 + coat * (0.04 * missed[0] + 0.96 * missed[1]) + (1.0 - coat) * missed[0])
                    } else {
                        let exact = strata::device_data::albedo_tables::glass_albedo(alpha, wo.z as f64, eta as f64)[0].min(1.0);
                        let (side, ior) = if eta > 1.0 { (0, eta) } else { (1, 1.0 / eta) };
                        let tabulated = strata::cpu::bsdf::glass_albedo(&scene, side, ior, roughness, wo.z).x as f64;
                        assert!((exact - tabulated).abs() < 1e-2, "{name}: the glass table has {tabulated}, the quadrature {exact}");
                        Some(1.0 + exact - tabulated)
                    };
                    // Never above 1 (or above what the tables' misses add) by more than the
                    // statistical bound; glTF's appendix weighting of a plastic's base is known to.
                    let ceiling = expected.unwrap_or(1.0).max(1.0);
                    assert!(mean <= ceiling + 5.0 * error + 1e-6 || model == MaterialModel::GltfSpec && metallic == 0.0 && eta == 0.0, "{name}: albedo {mean} +- {error} exceeds {ceiling}");
                    if let Some(expected) = expected {
                        assert!((mean - expected).abs() < 5.0 * error + 1e-5, "{name}: albedo {mean} +- {error}, not {expected}");
                    }
                    if roughness >= 0.5 && model == MaterialModel::EnergyPreserving {
                        // The lobes from roughness 0.5 up are broad enough for the grid.
                        let integral = integral_of_f_cos(&scene, &m, wo, &energy);
                        assert!((mean - integral).abs() < 5.0 * error + 2e-3, "{name}: the samples estimate {mean} +- {error}, the integral of f cos is {integral}");
                    }
                    mean
                };
                let albedo = |metallic: f32, transmission: f32| albedo_of(metallic, transmission, 0.0);
                let (metal, plastic, glass) = (albedo(1.0, 0.0), albedo(0.0, 0.0), albedo(0.0, 1.0));
                albedo(0.0, 0.5);
                let (entered, left) = (albedo_of(0.0, 1.0, 1.5), albedo_of(0.0, 1.0, 1.0 / 1.5));
                // Index-matched (eta 1): an interface that neither reflects nor bends.
                let matched = albedo_of(0.0, 1.0, 1.0);
                if roughness == 0.0 && degrees < 85.0 {
                    assert!((metal - 1.0).abs() < 2e-3, "{model:?}: a smooth white metal at {degrees} degrees reflects {metal}");
                    assert!((glass - 1.0).abs() < 2e-3, "{model:?}: a smooth white thin glass at {degrees} degrees reflects and transmits {glass}");
                    assert!((entered - 1.0).abs() < 2e-3 && (left - 1.0).abs() < 2e-3, "{model:?}: smooth solid glass at {degrees} degrees returns {entered} entered, {left} left");
                    assert!((matched - 1.0).abs() < 2e-3, "{model:?}: a smooth index-matched solid at {degrees} degrees passes {matched}");
                }
                eprintln!("{model:?}, roughness {roughness}, {degrees} degrees: metal {metal:.4}, plastic {plastic:.4}, thin glass {glass:.4}, solid glass entered {entered:.4}, left {left:.4}");
                table.push((model, roughness, degrees, [metal, plastic, glass]));
            }
        }
    }
    table
}

/// The integral of f |cos| (green) over the sphere, each direction below the surface weighed by
/// `below(true)`: midpoints, 2000 in theta by 200 in phi, which lobes from roughness 0.3 up are
/// broad enough for, even at grazing incidence (where 48 in phi were 2% short).
fn integral_of_f_cos(scene: &SceneData, m: &Bsdf, wo: Vec3, below: &dyn Fn(bool) -> f64) -> f64 {
    let (nt, np) = (2000, 200);
    let mut integral = 0.0;
    for i in 0..nt {
        let theta = std::f64::consts::PI * (i as f64 + 0.5) / nt as f64;
        for j in 0..np {
            let phi = std::f64::consts::TAU * (j as f64 + 0.5) / np as f64;
            let wi = Vec3::new((theta.sin() * phi.cos()) as f32, (theta.sin() * phi.sin()) as f32, theta.cos() as f32);
            integral += bsdf_f(scene, m, Vec3::Z, wo, wi).y as f64 * theta.cos().abs() * below(wi.z < 0.0) * theta.sin();
        }
    }
    integral * std::f64::consts::PI / nt as f64 * std::f64::consts::TAU / np as f64
}

/// KHR_materials_ior: a smooth black dielectric seen head-on reflects its coat's F0 =
/// ((ior - 1) / (ior + 1))^2 (water, glass, diamond).
pub fn check_reflectance_follows_the_index_of_refraction(sample: BsdfSampler) {
    use strata::device_data::scene_data::f0_of_ior;
    for ior in [1.33f32, 1.5, 2.42] {
        let f0 = f0_of_ior(ior);
        let m = Bsdf { base_color: Vec3::ZERO, metallic: 0.0, roughness: 0.0, specular: 1.0, f0: Vec3::splat(f0), transmission: 0.0, eta: 0.0, clearcoat: 0.0, clearcoat_roughness: 0.0 };
        let outputs = sample(&bsdf_scene(MaterialModel::EnergyPreserving), &m, Vec3::Z, &uniform_inputs(20_000, 31));
        let albedo = outputs.iter().map(|[s, f]| if s[3] > 0.0 { f[0] as f64 * s[2] as f64 / s[3] as f64 } else { 0.0 }).sum::<f64>() / outputs.len() as f64;
        assert!((albedo - f0 as f64).abs() < 1e-3 * f0 as f64, "ior {ior}: reflects {albedo}, F0 is {f0}");
    }
}

/// A white furnace for KHR_materials_clearcoat in the energy-preserving model: over a white
/// Lambertian base, the clearcoat's lobe reflects its single-scattering albedo A(mu_o) and the
/// base returns what it lets through, 1 - A(mu_o), so the whole returns 1 plus what the albedo
/// table misses of A (against the quadrature afresh), at clearcoat strengths 0.5 and 1, four
/// roughnesses and three angles; under glTF's own layering, 1 - clearcoat F(v.h) over the base,
/// the samples estimate the integral of f cos. The estimate is f cos / pdf over 100000 samples,
/// within 5 standard errors.
pub fn check_clearcoat_furnace(sample: BsdfSampler) {
    use strata::device_data::albedo_tables::ggx_albedo as quadrature;
    for model in MODELS {
        let scene = bsdf_scene(model);
        for clearcoat in [0.5f32, 1.0] {
            for clearcoat_roughness in [0.1f32, 0.3, 0.6, 1.0] {
                for degrees in [0.0f32, 45.0, 80.0] {
                    let t = degrees.to_radians();
                    let wo = Vec3::new(t.sin(), 0.0, t.cos());
                    let m = Bsdf { base_color: Vec3::ONE, metallic: 0.0, roughness: 0.5, specular: 0.0, f0: Vec3::splat(0.04), transmission: 0.0, eta: 0.0, clearcoat, clearcoat_roughness };
                    let outputs = sample(&scene, &m, wo, &uniform_inputs(100_000, 7000 + (clearcoat_roughness * 10.0) as u64 + degrees as u64));
                    let weights: Vec<f64> = outputs.iter().map(|[s, f]| if s[3] > 0.0 { f[1] as f64 * s[2].abs() as f64 / s[3] as f64 } else { 0.0 }).collect();
                    let n = weights.len() as f64;
                    let mean = weights.iter().sum::<f64>() / n;
                    let error = (weights.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
                    let name = format!("{model:?}: clearcoat {clearcoat} of roughness {clearcoat_roughness} over white, {degrees} degrees");
                    if model == MaterialModel::EnergyPreserving {
                        let exact = quadrature(strata::cpu::bsdf::ggx_alpha(clearcoat_roughness) as f64, wo.z as f64);
                        let tabulated = strata::cpu::bsdf::ggx_albedo(&scene, clearcoat_roughness, wo.z);
                        let missed = 0.04 * (exact[0] - tabulated.x as f64) + 0.96 * (exact[1] - tabulated.y as f64);
                        let expected = 1.0 + clearcoat as f64 * missed;
                        assert!((mean - expected).abs() < 5.0 * error + 1e-3, "{name}: albedo {mean} +- {error}, not {expected}");
                    } else if clearcoat_roughness >= 0.3 {
                        // glTF's layering may return a little more than 1 (where the coat's
                        // Fresnel is high its lobe outweighs the base it removes): the samples
                        // must estimate the integral of f cos.
                        let integral = integral_of_f_cos(&scene, &m, wo, &|_| 1.0);
                        assert!((mean - integral).abs() < 5.0 * error + 2e-3, "{name}: the samples estimate {mean} +- {error}, the integral of f cos is {integral}");
                    }
                }
            }
        }
    }
}

/// KHR_materials_specular's colour in a white furnace: a white Lambertian base under a coat whose
/// F0 differs per channel (0.04, 0.02 and 0.01) returns, in each channel, 1 plus what the albedo
/// table misses of that channel's coat, s (f0 E + (1 - f0) E_w), in the energy-preserving model
/// (the coat's albedo scales the base channel by channel); at three roughnesses and three angles.
pub fn check_tinted_coat_furnace(sample: BsdfSampler) {
    use strata::device_data::albedo_tables::ggx_albedo as quadrature;
    let scene = bsdf_scene(MaterialModel::EnergyPreserving);
    let f0 = Vec3::new(0.04, 0.02, 0.01);
    for roughness in [0.25f32, 0.5, 1.0] {
        for degrees in [0.0f32, 45.0, 80.0] {
            let t = degrees.to_radians();
            let wo = Vec3::new(t.sin(), 0.0, t.cos());
            let m = Bsdf { base_color: Vec3::ONE, metallic: 0.0, roughness, specular: 1.0, f0, transmission: 0.0, eta: 0.0, clearcoat: 0.0, clearcoat_roughness: 0.0 };
            let outputs = sample(&scene, &m, wo, &uniform_inputs(100_000, 5000 + (roughness * 8.0) as u64 + degrees as u64));
            let exact = quadrature(strata::cpu::bsdf::ggx_alpha(roughness) as f64, wo.z as f64);
            let tabulated = strata::cpu::bsdf::ggx_albedo(&scene, roughness, wo.z);
            let missed = [exact[0] - tabulated.x as f64, exact[1] - tabulated.y as f64];
            for c in 0..3 {
                let weights: Vec<f64> = outputs.iter().map(|[s, f]| if s[3] > 0.0 { f[c] as f64 * s[2].abs() as f64 / s[3] as f64 } else { 0.0 }).collect();
                let n = weights.len() as f64;
                let mean = weights.iter().sum::<f64>() / n;
                let error = (weights.iter().map(|w| (w - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
                let expected = 1.0 + f0[c] as f64 * missed[0] + (1.0 - f0[c] as f64) * missed[1];
                assert!((mean - expected).abs() < 5.0 * error + 1e-5, "F0 {f0}, roughness {roughness}, {degrees} degrees, channel {c}: albedo {mean} +- {error}, not {expected}");
            }
        }
    }
}
