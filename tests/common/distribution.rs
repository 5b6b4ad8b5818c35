//! Distributions (the discrete CDF, the alias table, piecewise-constant densities) and their hard
//! cases (docs/hard-cases.md), sampled on a device through the sampling harness
//! (`tests/common/warps.rs`'s `Sampling`), so the cpu binary runs them on the Rust twin and the
//! gpu binary on the WGSL. The tables are the host's (`device_data::distributions`).

use super::warps::{Sampling, Warp};
use strata::device_data::distributions::{alias_table_words, discrete_cdf_words, piecewise_constant_words};

const LAST: f32 = 1.0 - 1.0 / 16_777_216.0; // 1 - 2^-24, the largest sample value

/// Counts, for a CDF table of n entries, how often each entry is chosen by the 2^24 sample values
/// k 2^-24.
pub type SelectionCounter<'a> = &'a dyn Fn(&[u32], usize) -> Vec<u32>;

/// The entries `warp` (the CDF or the alias table) chooses at `us`, with their probabilities.
fn choose(sampling: Sampling, warp: Warp, table: &[u32], us: &[[f32; 2]]) -> Vec<(usize, f32)> {
    let inputs: Vec<[u32; 4]> = us.iter().map(|&u| warp.input(u, 0)).collect();
    sampling(&inputs, table).iter().map(|[s, _]| (s[0] as usize, s[3])).collect()
}

/// Zero weights at both ends and inside; u from 0 to the largest float below 1: neither the CDF
/// nor the alias table ever chooses an entry of weight zero.
pub fn check_zero_weights_are_never_chosen(sampling: Sampling) {
    let weights = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 3.0, 0.0, 0.0];
    let (cdf, alias) = (discrete_cdf_words(&weights).unwrap(), alias_table_words(&weights).unwrap());
    let mut us: Vec<f32> = (0..=10_000).map(|i| i as f32 / 10_000.0 * LAST).collect();
    us.extend([0.0, LAST, 1.0 / 6.0, 0.5]);
    let pairs: Vec<[f32; 2]> = us.iter().map(|&u| [u, 0.0]).collect();
    for ((index, probability), u) in choose(sampling, Warp::Discrete, &cdf, &pairs).into_iter().zip(&us) {
        assert!(weights[index] > 0.0 && probability > 0.0, "cdf: u {u} chose {index} with probability {probability}");
    }
    let pairs: Vec<[f32; 2]> = us.iter().flat_map(|&u| [0.0, 0.5, LAST].map(|v| [u, v])).collect();
    for ((index, probability), u) in choose(sampling, Warp::Alias, &alias, &pairs).into_iter().zip(&pairs) {
        assert!(weights[index] > 0.0 && probability > 0.0, "alias: u {u:?} chose {index} with probability {probability}");
    }
}

/// One weight of 1, then 10^6 weights of 1e-10: 1e-4 of the mass. Summed in f32 the running total
/// stays at 1 and the tiny weights vanish; summed in f64 their share survives. Sampling lands there
/// at that rate, spread over the tiny pieces (not piled on the last one, as an f32 running sum
/// would leave it): of 10^6 stratified u, 100 in the tiny part, 50 of them in its first half; and
/// the discrete CDF of the same weights (light selection) chooses a tiny one at the same rate.
pub fn check_a_million_tiny_weights_keep_their_share(sampling: Sampling) {
    let mut values = vec![1.0f64];
    values.extend(std::iter::repeat_n(1e-10, 1_000_000));
    let table = piecewise_constant_words(&values);
    let expected = 1e-4 / (1.0 + 1e-4);
    let cdf_after_first = f32::from_bits(table[2 + values.len() + 1]);
    assert!(((1.0 - cdf_after_first as f64) - expected).abs() < 1e-3 * expected, "mass left after the first piece {}, expected {expected}", 1.0 - cdf_after_first);
    let us: Vec<[f32; 2]> = (0..1_000_000).map(|i| [(i as f32 + 0.5) / 1e6, 0.0]).collect();
    let inputs: Vec<[u32; 4]> = us.iter().map(|&u| Warp::PiecewiseConstant.input(u, 0)).collect();
    let pieces: Vec<u32> = sampling(&inputs, &table).iter().map(|[s, _]| s[1] as u32).collect();
    let tiny = pieces.iter().filter(|&&p| p > 0).count();
    let first_half = pieces.iter().filter(|&&p| p > 0 && p <= 500_000).count();
    assert!((tiny as f64 - 1e6 * expected).abs() <= 2.0, "{tiny} samples in the tiny part, expected {:.1}", 1e6 * expected);
    assert!((first_half as f64 - 0.5e6 * expected).abs() <= 3.0, "{first_half} samples in the first half of the tiny part, expected {:.1}", 0.5e6 * expected);
    let cdf = discrete_cdf_words(&values).unwrap();
    let chosen = choose(sampling, Warp::Discrete, &cdf, &us).iter().filter(|(index, _)| *index > 0).count();
    assert!((chosen as f64 - 1e6 * expected).abs() <= 2.0, "{chosen} tiny entries chosen, expected {:.1}", 1e6 * expected);
}

/// One entry is chosen always, with probability 1; a piecewise-constant density of zeros is the
/// uniform density.
pub fn check_one_entry_and_a_density_of_zeros(sampling: Sampling) {
    let (cdf, alias) = (discrete_cdf_words(&[3.0]).unwrap(), alias_table_words(&[3.0]).unwrap());
    let us = [0.0, 0.5, LAST].map(|u| [u, u]);
    assert!(choose(sampling, Warp::Discrete, &cdf, &us).iter().all(|&c| c == (0, 1.0)));
    assert!(choose(sampling, Warp::Alias, &alias, &us).iter().all(|&(index, _)| index == 0));
    let uniform = piecewise_constant_words(&[0.0; 4]);
    let [s, _] = sampling(&[Warp::PiecewiseConstant.input([0.6, 0.0], 0)], &uniform)[0];
    assert_eq!((s[0], s[3]), (0.6, 1.0));
}

/// All representable u = k 2^-24 through the CDF search: entry i must be chosen exactly
/// #{k : cdf[i] <= k 2^-24 < cdf[i+1]} times, which is ceil(2^24 cdf[i+1]) - ceil(2^24 cdf[i])
/// (exact in f64: the CDF values are f32). Zero weights at the start, in runs, at the end.
pub fn check_every_sample_value_selects_as_the_cdf_says(count: SelectionCounter) {
    let weights = [0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1e-6, 2.5, 0.0, 7.0, 1e-3, 0.0, 0.3, 0.0, 0.0];
    let table = discrete_cdf_words(&weights).unwrap();
    let counts = count(&table, weights.len());
    let scale = (1u64 << 24) as f64;
    for i in 0..weights.len() {
        let (lo, hi) = (f32::from_bits(table[1 + i]) as f64, f32::from_bits(table[2 + i]) as f64);
        let expected = (hi * scale).ceil() as u64 - (lo * scale).ceil() as u64;
        assert_eq!(counts[i] as u64, expected, "entry {i} (weight {})", weights[i]);
        if weights[i] == 0.0 {
            assert_eq!(counts[i], 0, "a zero weight was chosen");
        }
    }
    assert_eq!(counts.iter().map(|&c| c as u64).sum::<u64>(), 1 << 24);
}

/// Chooses a light for each uniform as next-event estimation does: (light, its probability bits).
pub type LightChooser<'a> = &'a dyn Fn(&strata::device_data::scene_data::SceneData, &[f32]) -> Vec<[u32; 2]>;

/// Seven emitting squares of one size (two triangles each, so fourteen lights), of radiance 0.5
/// to 16: selection by power chooses each light in proportion to its radiance, through the CDF
/// and through the alias table alike, and uniform selection each alike; chi-squared over 2^16
/// uniforms from a fixed seed, and every probability returned is the closed form's (to f32).
pub fn check_light_selection_follows_the_powers(choose: LightChooser) {
    use super::chi2::{chi2_test, corrected_significance};
    use glam::Vec3;
    use strata::device_data::scene_data::{LightSelection, SceneData};
    use strata::scene::{Camera, Material, Scene};
    let radiances = [1.0f32, 2.0, 4.0, 8.0, 0.5, 16.0, 3.0];
    let triangles = (0..radiances.len()).flat_map(|i| super::effects::quad(Vec3::new(i as f32, 0.0, 0.0), Vec3::X * 0.4, Vec3::Y * 0.4, i as u32)).collect();
    let materials = radiances.iter().map(|&r| Material { base_color: Vec3::ZERO, emission: Vec3::splat(r), ..Default::default() }).collect();
    let scene = Scene {
        environment_map: None,
        name: "seven lights".into(),
        triangles,
        materials,
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("above", Vec3::new(3.0, 0.0, 5.0), Vec3::new(3.0, 0.0, 0.0), Vec3::Y, 1.0),
        environment: Vec3::ZERO,
    };
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let us: Vec<f32> = (0..1 << 16)
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 40) as f32 / 16_777_216.0
        })
        .collect();
    let selections = [LightSelection::Power, LightSelection::PowerCdf, LightSelection::Uniform];
    for selection in selections {
        let mut data = SceneData::new(&scene, 4, 4);
        data.choose(|c| c.light_selection = selection);
        let lights = &data.scene.lights;
        assert_eq!(lights.len(), 2 * radiances.len());
        let total: f64 = lights.iter().map(|l| l.intensity[0] as f64).sum();
        let expected: Vec<f64> = match selection {
            LightSelection::Uniform => vec![1.0 / lights.len() as f64; lights.len()],
            _ => lights.iter().map(|l| l.intensity[0] as f64 / total).collect(),
        };
        let mut counts = vec![0.0; lights.len()];
        for ([light, bits], u) in choose(&data, &us).into_iter().zip(&us) {
            let (light, probability) = (light as usize, f32::from_bits(bits) as f64);
            assert!(light < lights.len(), "{selection:?}: u {u} chose light {light} of {}", lights.len());
            assert!((probability - expected[light]).abs() < 1e-6 * expected[light], "{selection:?}: light {light} has probability {probability}, expected {}", expected[light]);
            counts[light] += 1.0;
        }
        let report = chi2_test(&format!("{selection:?} light selection"), &counts, &expected, corrected_significance(selections.len() as u32));
        assert!(report.is_ok(), "{}", report.unwrap_err());
    }
}
