//! The warp helpers at their singular points, as the WGSL computes them: the power heuristic with
//! extreme densities, the area-to-solid-angle conversion at grazing and coincident points, and
//! orthonormal frames near the negative pole (the CPU twin's cases in tests/cpu/hard_warps.rs,
//! whose exact answers the GPU must give too).

use crate::common::warps::*;
use crate::context;
use glam::Vec3;
use strata::cpu::sampling::{area_to_solid_angle_pdf, power_heuristic};
use strata::gpu::harness::{KernelData, run_test_kernel};

/// Equal, or both NaN, or within 2 ulps where the shader compiler may contract (never for the
/// exact answers 0, 0.5 and 1 the CPU test asserts: those must match bit for bit).
fn agrees(gpu: f32, cpu: f32) -> bool {
    gpu.to_bits() == cpu.to_bits() || (gpu.is_nan() && cpu.is_nan()) || (![0.0, 0.5, 1.0].contains(&cpu) && (gpu - cpu).abs() <= 2.0 * f32::EPSILON * cpu.abs())
}

#[test]
fn singular_points_of_the_warp_helpers_on_the_gpu() {
    let Some(gpu) = context() else { return };
    let run = |inputs: &[[u32; 4]]| -> Vec<[f32; 4]> {
        run_test_kernel(&gpu, "test/sampling_test.wgsl", "sampling_test", inputs, 2 * inputs.len(), [f32::NAN; 4], &KernelData::default()).unwrap()
    };
    let pairs: Vec<[u32; 4]> = EXTREME_PDF_PAIRS.iter().map(|&(a, b)| [100, a.to_bits(), b.to_bits(), 0]).collect();
    for (&(a, b), out) in EXTREME_PDF_PAIRS.iter().zip(run(&pairs).iter().step_by(2)) {
        let cpu = power_heuristic(a, b);
        assert!(agrees(out[0], cpu), "power heuristic of ({a}, {b}): GPU {}, CPU {cpu}", out[0]);
    }
    let conversions: Vec<[u32; 4]> = SINGULAR_AREA_CONVERSIONS.iter().map(|&(p, d2, c)| [101, p.to_bits(), d2.to_bits(), c.to_bits()]).collect();
    for (&(p, d2, c), out) in SINGULAR_AREA_CONVERSIONS.iter().zip(run(&conversions).iter().step_by(2)) {
        let cpu = area_to_solid_angle_pdf(p, d2, c);
        assert!(agrees(out[0], cpu), "area to solid angle of ({p}, {d2}, {c}): GPU {}, CPU {cpu}", out[0]);
    }
    let normals = hard_normals();
    let frames: Vec<[u32; 4]> = normals.iter().map(|n| [102, n.x.to_bits(), n.y.to_bits(), n.z.to_bits()]).collect();
    for (n, out) in normals.iter().zip(run(&frames).chunks(2)) {
        check_frame(*n, Vec3::from_slice(&out[0][..3]), Vec3::from_slice(&out[1][..3]));
    }
}
