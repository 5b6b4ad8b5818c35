//! Distributions and their hard cases (docs/hard-cases.md), on the CPU twin; the GPU counts every one
//! of the 2^24 sample values in the gpu binary.

#[test]
fn discrete_sampling_never_returns_a_zero_weight_entry() {
    // Zero weights at both ends and inside; u from 0 to the largest float below 1.
    use strata::cpu::distribution::{sample_alias, sample_discrete};
    use strata::device_data::distributions::{alias_table_words, discrete_cdf_words};
    let weights = [0.0, 0.0, 1.0, 0.0, 2.0, 0.0, 3.0, 0.0, 0.0];
    let cdf = discrete_cdf_words(&weights).unwrap();
    let alias = alias_table_words(&weights).unwrap();
    let last = 1.0 - 2f32.powi(-24);
    let mut us: Vec<f32> = (0..=10_000).map(|i| i as f32 / 10_000.0 * last).collect();
    us.extend([0.0, last, 1.0 / 6.0, 0.5]);
    for &u in &us {
        let d = sample_discrete(&cdf, 0, u);
        assert!(weights[d.index as usize] > 0.0 && d.probability > 0.0, "cdf: u {u} chose {d:?}");
        for &v in &[0.0, 0.5, last] {
            let a = sample_alias(&alias, 0, [u, v]);
            assert!(weights[a.index as usize] > 0.0 && a.probability > 0.0, "alias: u ({u}, {v}) chose {a:?}");
        }
    }
    assert!(discrete_cdf_words(&[0.0, 0.0]).is_err() && alias_table_words(&[]).is_err(), "no weight, no distribution");
}

#[test]
fn a_million_tiny_weights_keep_their_share() {
    // One weight of 1, then 10^6 weights of 1e-10: 1e-4 of the mass. Summed in f32 the running
    // total stays at 1 and the tiny weights vanish; summed in f64 their share survives (stored in
    // f32, it lands on the pieces where the CDF steps by an ulp, but its total is kept).
    use strata::cpu::distribution::sample_piecewise_constant;
    use strata::device_data::distributions::piecewise_constant_words;
    let mut values = vec![1.0f64];
    values.extend(std::iter::repeat_n(1e-10, 1_000_000));
    let table = piecewise_constant_words(&values);
    let expected = 1e-4 / (1.0 + 1e-4);
    let cdf_after_first = f32::from_bits(table[2 + values.len() + 1]);
    assert!(((1.0 - cdf_after_first as f64) - expected).abs() < 1e-3 * expected, "mass left after the first piece {}, expected {expected}", 1.0 - cdf_after_first);
    // Sampling lands there at that rate, spread over the tiny pieces (not piled on the last one,
    // as an f32 running sum would leave it): 10^6 stratified u, 100 in the tiny part, 50 of them
    // in its first half.
    let pieces: Vec<u32> = (0..1_000_000).map(|i| sample_piecewise_constant(&table, 0, (i as f32 + 0.5) / 1e6).piece).collect();
    let tiny = pieces.iter().filter(|&&p| p > 0).count();
    let first_half = pieces.iter().filter(|&&p| p > 0 && p <= 500_000).count();
    assert!((tiny as f64 - 1e6 * expected).abs() <= 2.0, "{tiny} samples in the tiny part, expected {:.1}", 1e6 * expected);
    assert!((first_half as f64 - 0.5e6 * expected).abs() <= 3.0, "{first_half} samples in the first half of the tiny part, expected {:.1}", 0.5e6 * expected);
    // The discrete CDF (light selection) of the same weights chooses a tiny one at the same rate.
    let cdf = strata::device_data::distributions::discrete_cdf_words(&values).unwrap();
    let chosen = (0..1_000_000).filter(|&i| strata::cpu::distribution::sample_discrete(&cdf, 0, (i as f32 + 0.5) / 1e6).index > 0).count();
    assert!((chosen as f64 - 1e6 * expected).abs() <= 2.0, "{chosen} tiny entries chosen, expected {:.1}", 1e6 * expected);
}

#[test]
fn one_entry_and_no_weight_at_all() {
    use strata::cpu::distribution::{sample_alias, sample_discrete};
    use strata::device_data::distributions::{alias_table_words, discrete_cdf_words, piecewise_constant_words};
    let (cdf, alias) = (discrete_cdf_words(&[3.0]).unwrap(), alias_table_words(&[3.0]).unwrap());
    for u in [0.0, 0.5, 1.0 - 2f32.powi(-24)] {
        assert_eq!(sample_discrete(&cdf, 0, u).index, 0);
        assert_eq!(sample_discrete(&cdf, 0, u).probability, 1.0);
        assert_eq!(sample_alias(&alias, 0, [u, u]).index, 0);
    }
    // All zeros (or nothing, or only NaN and negative weights) is no distribution: an error the
    // caller must handle (a scene whose lights all emit nothing has no lights).
    for weights in [&[0.0, 0.0][..], &[], &[f64::NAN, -1.0]] {
        for error in [discrete_cdf_words(weights).unwrap_err(), alias_table_words(weights).unwrap_err()] {
            assert_eq!(error.to_string(), format!("all {} weights are zero, negative or not finite: there is nothing to sample", weights.len()));
        }
    }
    // A piecewise-constant density of zeros is the uniform density.
    let uniform = piecewise_constant_words(&[0.0; 4]);
    let s = strata::cpu::distribution::sample_piecewise_constant(&uniform, 0, 0.6);
    assert_eq!((s.x, s.pdf), (0.6, 1.0));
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
