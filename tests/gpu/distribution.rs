//! Distributions and their hard cases (docs/hard-cases.md), on the GPU.

use crate::context;
use strata::gpu::harness::{KernelData, run_test_kernel};
use strata::device_data::distributions::discrete_cdf_words;

#[test]
fn every_one_of_the_two_to_the_24_sample_values_selects_exactly_as_the_cdf_says() {
    // All representable u = k 2^-24 through the WGSL CDF search: entry i must be chosen exactly
    // #{k : cdf[i] <= k 2^-24 < cdf[i+1]} times, which is ceil(2^24 cdf[i+1]) - ceil(2^24 cdf[i])
    // (exact in f64: the CDF values are f32). Zero weights at the start, in runs, at the end.
    let Some(gpu) = context() else { return };
    let weights = [0.0, 0.0, 1.0, 3.0, 0.0, 0.0, 0.0, 1e-6, 2.5, 0.0, 7.0, 1e-3, 0.0, 0.3, 0.0, 0.0];
    let table = discrete_cdf_words(&weights).unwrap();
    let data = KernelData { distributions: table.clone(), threads: Some(1 << 24), ..Default::default() };
    let counts: Vec<u32> =
        run_test_kernel(&gpu, "test/distribution_test.wgsl", "count_discrete_selections", &[0u32], weights.len(), 0u32, &data).unwrap();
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
