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

#[test]
fn light_selection_by_cdf_alias_table_and_uniformly_follows_the_closed_form_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_light_selection_follows_the_powers(&|data, us| {
        let chosen: Vec<[u32; 2]> = strata::gpu::harness::run_scene_kernel(&gpu, data, "test/light_test.wgsl", "select_light_test", us, us.len(), [u32::MAX; 2]).unwrap();
        // The CPU twin chooses the same light with the same probability, bit for bit.
        for (&u, &[light, bits]) in us.iter().zip(&chosen) {
            let cpu = strata::cpu::light::select_light(data, u);
            assert_eq!([light, bits], [cpu, strata::cpu::light::light_selection_pdf(data, cpu).to_bits()], "u {u}");
        }
        chosen
    });
}
