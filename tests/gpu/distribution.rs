//! Distributions and their hard cases (docs/hard-cases.md) on the GPU: every check of
//! `tests/common/distribution.rs`, through the WGSL sampling harness.

use crate::common::distribution::*;
use crate::context;
use crate::warps::gpu_sampling;
use strata::gpu::harness::{KernelData, run_test_kernel};

#[test]
fn discrete_sampling_never_returns_a_zero_weight_entry_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_zero_weights_are_never_chosen(&gpu_sampling(&gpu));
}

#[test]
fn a_million_tiny_weights_keep_their_share_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_a_million_tiny_weights_keep_their_share(&gpu_sampling(&gpu));
}

#[test]
fn one_entry_and_a_density_of_zeros_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_one_entry_and_a_density_of_zeros(&gpu_sampling(&gpu));
}

#[test]
fn every_one_of_the_two_to_the_24_sample_values_selects_exactly_as_the_cdf_says() {
    let Some(gpu) = context() else { return };
    check_every_sample_value_selects_as_the_cdf_says(&|table, n| {
        let data = KernelData { distributions: table.to_vec(), threads: Some(1 << 24), ..Default::default() };
        run_test_kernel(&gpu, "test/distribution_test.wgsl", "count_discrete_selections", &[0u32], n, 0u32, &data).unwrap()
    });
}
