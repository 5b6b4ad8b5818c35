//! Distributions and their hard cases (docs/hard-cases.md) on the CPU twin: every check of
//! `tests/common/distribution.rs` (the gpu binary runs them on the WGSL), and the host's tables.

use crate::common::distribution::*;
use crate::common::warps::cpu_sampling;

#[test]
fn discrete_sampling_never_returns_a_zero_weight_entry() {
    check_zero_weights_are_never_chosen(&cpu_sampling);
}

#[test]
fn a_million_tiny_weights_keep_their_share() {
    check_a_million_tiny_weights_keep_their_share(&cpu_sampling);
}

#[test]
fn one_entry_and_no_weight_at_all() {
    check_one_entry_and_a_density_of_zeros(&cpu_sampling);
    // All zeros (or nothing, or only NaN and negative weights) is no distribution: an error the
    // caller must handle (a scene whose lights all emit nothing has no lights).
    use strata::device_data::distributions::{alias_table_words, discrete_cdf_words};
    for weights in [&[0.0, 0.0][..], &[], &[f64::NAN, -1.0]] {
        for error in [discrete_cdf_words(weights).unwrap_err(), alias_table_words(weights).unwrap_err()] {
            assert_eq!(error.to_string(), format!("all {} weights are zero, negative or not finite: there is nothing to sample", weights.len()));
        }
    }
}

#[test]
fn every_one_of_the_two_to_the_24_sample_values_selects_exactly_as_the_cdf_says() {
    check_every_sample_value_selects_as_the_cdf_says(&|table, n| {
        let mut counts = vec![0u32; n];
        for k in 0..1u32 << 24 {
            counts[strata::cpu::distribution::sample_discrete(table, 0, k as f32 / 16_777_216.0).index as usize] += 1;
        }
        counts
    });
}

#[test]
fn an_alias_table_of_a_million_entries_keeps_its_probabilities() {
    // 2^20 random weights spanning six orders of magnitude: the probability the table implies for
    // each entry (its own threshold plus what aliases send it, over n) must match its weight.
    use rand::{RngExt, SeedableRng};
    let n = 1usize << 20;
    let mut rng = rand_pcg::Pcg32::seed_from_u64(21);
    let weights: Vec<f64> = (0..n).map(|_| 10f64.powf(rng.random::<f64>() * 6.0 - 3.0)).collect();
    let words = strata::device_data::distributions::alias_table_words(&weights).unwrap();
    let total: f64 = weights.iter().sum();
    let mut implied = vec![0.0f64; n];
    for i in 0..n {
        let (threshold, alias) = (f32::from_bits(words[1 + 3 * i]) as f64, words[2 + 3 * i] as usize);
        assert!((0.0..=1.0).contains(&threshold), "entry {i}: threshold {threshold}");
        implied[i] += threshold / n as f64;
        implied[alias] += (1.0 - threshold) / n as f64;
    }
    let worst = (0..n).map(|i| (implied[i] - weights[i] / total).abs() / (weights[i] / total)).fold(0.0, f64::max);
    // Thresholds are stored in f32 (relative 6e-8 of 1): an entry's probability is off by at
    // most a few of those, relative to 1/n.
    assert!(worst < 1e-4, "worst relative error of an implied probability: {worst:e}");
}

#[test]
fn light_selection_by_cdf_alias_table_and_uniformly_follows_the_closed_form() {
    check_light_selection_follows_the_powers(&|data, us| {
        us.iter()
            .map(|&u| {
                let light = strata::cpu::light::select_light(data, u);
                [light, strata::cpu::light::light_selection_pdf(data, light).to_bits()]
            })
            .collect()
    });
}
