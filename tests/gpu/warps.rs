//! The warps as the WGSL computes them (`shaders/test/sampling_test.wgsl`): every check of
//! `tests/common/warps.rs`, with the CPU twin's samples as the reference.

use crate::common::warps::*;
use crate::context;
use strata::gpu::GpuContext;
use strata::gpu::harness::{KernelData, run_test_kernel};

/// The sampling harness on the GPU.
pub fn gpu_sampling(gpu: &GpuContext) -> impl Fn(&[[u32; 4]], &[u32]) -> Outputs + '_ {
    move |inputs, table| {
        let data = KernelData { distributions: table.to_vec(), ..Default::default() };
        let outputs: Vec<[f32; 4]> = run_test_kernel(gpu, "test/sampling_test.wgsl", "sampling_test", inputs, 2 * inputs.len(), [f32::NAN; 4], &data).unwrap();
        outputs.chunks(2).map(|pair| [pair[0], pair[1]]).collect()
    }
}

#[test]
fn every_warp_matches_the_cpu_and_passes_chi_squared_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_every_warp(&gpu_sampling(&gpu), true, 500);
}

#[test]
fn naive_polar_map_is_not_uniform_on_the_disk_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_naive_polar_map_is_not_uniform(&gpu_sampling(&gpu));
}

#[test]
fn inverses_undo_their_warps_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_inverses_undo_their_warps(&gpu_sampling(&gpu));
}

#[test]
fn exact_edge_inputs_give_finite_in_domain_results_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_exact_edge_inputs(&gpu_sampling(&gpu));
}

#[test]
fn rejection_accepts_pi_over_four_of_its_candidates_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_rejection_accepts_pi_over_four(&gpu_sampling(&gpu));
}

#[test]
fn warps_and_helpers_at_their_singular_points_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_singular_points(&gpu_sampling(&gpu), true);
}
