//! Every warp on the CPU twin: chi-squared against its own pdf (the naive polar map also against
//! the uniform disk, which it must fail), round trips through its inverse, exact edge inputs,
//! and the numbers the course quotes (rejection's acceptance rate, tiny cones).

use crate::common::chi2::{chi2_survival, corrected_significance};
use crate::common::warps::*;

fn cpu_outputs(warp: Warp, count: usize) -> Vec<[[f32; 4]; 2]> {
    let table = table_for(warp);
    uniform_inputs(warp, count, input_seed(warp)).into_iter().map(|input| cpu_warp(warp, input, &table)).collect()
}

#[test]
fn chi2_survival_matches_tabulated_quantiles() {
    // Critical values from standard chi-squared tables.
    for (x, k, p) in [(3.841_459, 1.0, 0.05), (6.634_897, 1.0, 0.01), (123.225_2, 99.0, 0.05), (148.230_5, 99.0, 0.001), (18.307_04, 10.0, 0.05)] {
        let q = chi2_survival(x, k);
        assert!((q - p).abs() < 1e-4 * p.max(1e-3) * 10.0, "Q({x}, {k}) = {q}, expected {p}");
    }
}

#[test]
fn every_warp_passes_chi_squared_on_the_cpu() {
    let significance = corrected_significance(TESTED.len() as u32 + 1);
    let mut report = String::new();
    for warp in TESTED {
        let outputs: Vec<[f32; 4]> = cpu_outputs(warp, 1_000_000).iter().map(|o| o[0]).collect();
        match chi2_of(warp, &outputs, significance, false) {
            Ok(line) => report.push_str(&format!("{line}\n")),
            Err(e) => panic!("{e}"),
        }
    }
    eprint!("{report}");
}

#[test]
fn naive_polar_map_is_not_uniform_on_the_disk() {
    // The counter-example: r = u crowds the centre. Against the uniform disk it must be rejected,
    // and decisively (p far below any level), while it passes against its own density above.
    let outputs: Vec<[f32; 4]> = cpu_outputs(Warp::DiskPolarNaive, 100_000).iter().map(|o| o[0]).collect();
    let result = chi2_of(Warp::DiskPolarNaive, &outputs, 1e-9, true);
    assert!(result.is_err(), "the naive polar map passed as uniform: {result:?}");
}

#[test]
fn inverses_undo_their_warps() {
    // sample -> invert returns u, away from the seams where the inverse is ambiguous (phi = 0,
    // the centre of a disk).
    for warp in [Warp::DiskPolarNaive, Warp::DiskPolar, Warp::DiskConcentric, Warp::Triangle, Warp::Power(2.5), Warp::PiecewiseConstant, Warp::Sphere, Warp::Hemisphere, Warp::CosineHemisphere, Warp::Cone(0.3), Warp::Cone(1e-3)] {
        let table = table_for(warp);
        let inputs = uniform_inputs(warp, 20_000, 2);
        let mut worst = 0.0f32;
        for input in inputs {
            let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
            if u.iter().any(|&x| !(0.001..0.999).contains(&x)) {
                continue;
            }
            let [_, inverse] = cpu_warp(warp, input, &table);
            let dims = if matches!(warp, Warp::Power(_) | Warp::PiecewiseConstant) { 1 } else { 2 };
            for d in 0..dims {
                worst = worst.max((inverse[d] - u[d]).abs());
            }
        }
        // Transcendental round trips (atan2 after cos and sin, pow after pow) lose a few ulps of
        // the angle; 2e-5 of the unit square is well below any stratum.
        assert!(worst < 2e-5, "{warp:?}: round trip off by {worst}");
    }
}

#[test]
fn exact_edge_inputs_give_finite_in_domain_results() {
    for warp in TESTED {
        let table = table_for(warp);
        for input in edge_inputs(warp) {
            check_edge_result(warp, input, cpu_warp(warp, input, &table));
        }
    }
}

#[test]
fn rejection_accepts_pi_over_four_of_its_candidates() {
    // Candidates per accepted point are geometric with p = pi/4: mean 4/pi, variance (1-p)/p^2.
    let n = 1_000_000;
    let outputs = cpu_outputs(Warp::DiskRejection, n);
    let mean = outputs.iter().map(|o| o[1][2] as f64).sum::<f64>() / n as f64;
    let p = std::f64::consts::FRAC_PI_4;
    let sigma = ((1.0 - p) / (p * p) / n as f64).sqrt();
    eprintln!("rejection: {mean:.4} candidates per point, acceptance rate {:.4} (pi/4 = {p:.4})", 1.0 / mean);
    assert!((mean - 1.0 / p).abs() < 5.0 * sigma, "mean candidates {mean}, expected {} +- {sigma}", 1.0 / p);
}

#[test]
fn tiny_cones_keep_their_precision() {
    // 1 - cos(theta_max) = 1e-12 (theta_max ~ 1.4e-6 rad): the naive form 1 - cos with cos close
    // to 1 would round to 0 in f32. Directions stay inside the cone and unit length.
    let one_minus_cos_max = 1e-12f32;
    let sin_max = (one_minus_cos_max * (2.0 - one_minus_cos_max)).sqrt();
    for input in uniform_inputs(Warp::Cone(one_minus_cos_max), 10_000, 3) {
        let [out, inverse] = cpu_warp(Warp::Cone(one_minus_cos_max), input, &[0, 0]);
        let sin_theta = out[0].hypot(out[1]);
        assert!(sin_theta <= sin_max * (1.0 + 1e-5), "outside the cone: sin theta {sin_theta} > {sin_max}");
        assert!(out[3].is_finite() && out[3] > 0.0);
        let u0 = f32::from_bits(input[1]);
        assert!((inverse[0] - u0).abs() < 1e-3, "the inverse recovers u0 ({} vs {u0})", inverse[0]);
    }
}
