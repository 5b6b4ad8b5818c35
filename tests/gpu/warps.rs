//! Every warp as the WGSL computes it: the same samples as the CPU twin (bit for bit where they
//! come from comparisons and table lookups; within 16 ulps where the shader compiler may
//! reassociate arithmetic or cos, sin, atan2 and pow round differently), inverses that undo the
//! GPU's own samples, and chi-squared on the GPU's samples.

use crate::common::chi2::corrected_significance;
use crate::common::warps::*;
use crate::context;
use strata::gpu::harness::{KernelData, run_test_kernel};

/// Warps whose results come from comparisons, table lookups and single operations on exact
/// values, so no compiler freedom changes a bit (measured bit-identical on lavapipe). The
/// triangle warp is not among them: lavapipe rewrites 1 - b0 - b1 with b0 = 1 - s as s - b1.
fn exact(warp: Warp) -> bool {
    matches!(warp, Warp::DiskRejection | Warp::PiecewiseConstant | Warp::Discrete | Warp::Alias)
}

fn has_inverse(warp: Warp) -> bool {
    !matches!(warp, Warp::DiskRejection | Warp::Discrete | Warp::Alias)
}

#[test]
fn every_warp_matches_the_cpu_and_passes_chi_squared_on_the_gpu() {
    let Some(gpu) = context() else { return };
    let significance = corrected_significance(TESTED.len() as u32);
    let mut report = String::new();
    for warp in TESTED {
        let table = table_for(warp);
        let inputs = uniform_inputs(warp, 1_000_000, input_seed(warp) + 500);
        let data = KernelData { distributions: table.clone(), ..Default::default() };
        let outputs: Vec<[f32; 4]> =
            run_test_kernel(&gpu, "test/sampling_test.wgsl", "sampling_test", &inputs, 2 * inputs.len(), [f32::NAN; 4], &data).unwrap();
        let mut worst = 0.0f32;
        let mut worst_round_trip = 0.0f32;
        for (i, input) in inputs.iter().enumerate() {
            let (sample, inverse) = (outputs[2 * i], outputs[2 * i + 1]);
            let cpu = cpu_warp(warp, *input, &table)[0];
            if exact(warp) {
                assert_eq!(sample.map(f32::to_bits), cpu.map(f32::to_bits), "{warp:?} input {input:x?}: gpu {sample:?} cpu {cpu:?}");
            }
            // Relative to the value's magnitude (at least 1): outputs are O(1), pdfs may be large.
            // The cosine hemisphere's z = sqrt(1 - r^2) (and its pdf z / pi) is ill-conditioned
            // at the rim: an ulp of r^2 moves z by ulp / (2 z), which the comparison allows.
            for k in 0..4 {
                let conditioning = if warp == Warp::CosineHemisphere && k >= 2 { 1.0f32.max(0.5 / cpu[2].max(1e-12)) } else { 1.0 };
                worst = worst.max((sample[k] - cpu[k]).abs() / cpu[k].abs().max(1.0) / conditioning);
            }
            // The GPU's inverse takes its own sample back to u (away from the seams and the
            // singular points where inverses are ill-conditioned, as on the CPU).
            let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
            if has_inverse(warp) && u.iter().all(|x| (0.001..0.999).contains(x)) {
                let dims = if matches!(warp, Warp::Power(_) | Warp::PiecewiseConstant) { 1 } else { 2 };
                for d in 0..dims {
                    worst_round_trip = worst_round_trip.max((inverse[d] - u[d]).abs());
                }
            }
        }
        // The WGSL compiler may reassociate and contract (lavapipe does) and transcendentals
        // round differently: 16 ulps of 1 bound what that does to a warp's output.
        assert!(worst <= 16.0 * f32::EPSILON, "{warp:?}: GPU and CPU samples differ by {worst:e}");
        assert!(worst_round_trip < 2e-5, "{warp:?}: the GPU's round trip is off by {worst_round_trip:e}");
        let samples: Vec<[f32; 4]> = outputs.iter().step_by(2).copied().collect();
        if warp == Warp::DiskPolarNaive {
            assert!(chi2_of(warp, &samples, 1e-9, true).is_err(), "the naive polar map passed as uniform on the GPU");
        }
        match chi2_of(warp, &samples, significance, false) {
            Ok(line) => report.push_str(&format!("{line}; GPU-CPU difference {worst:e}, round trip {worst_round_trip:e}\n")),
            Err(e) => panic!("{e}"),
        }
    }
    eprint!("{report}");
}

#[test]
fn exact_edge_inputs_give_finite_in_domain_results_on_the_gpu() {
    // The CPU twin's edge test, on the WGSL warps: 0, 1/2 and 1 - 2^-24 in each dimension.
    let Some(gpu) = context() else { return };
    for warp in TESTED {
        let table = table_for(warp);
        let inputs = edge_inputs(warp);
        let data = KernelData { distributions: table, ..Default::default() };
        let outputs: Vec<[f32; 4]> =
            run_test_kernel(&gpu, "test/sampling_test.wgsl", "sampling_test", &inputs, 2 * inputs.len(), [f32::NAN; 4], &data).unwrap();
        for (input, pair) in inputs.iter().zip(outputs.chunks(2)) {
            check_edge_result(warp, *input, [pair[0], pair[1]]);
        }
    }
}
