//! The quantiles behind per-pixel confidence, against published tables, the interval's coverage
//! on samples whose mean is known, and the controller's dilation of unconverged pixels.

use rand::{RngExt, SeedableRng};
use strata::render::confidence::*;

fn close(got: f64, expected: f64, tolerance: f64, what: &str) {
    assert!((got - expected).abs() <= tolerance * expected.abs().max(1e-300), "{what}: {got}, expected {expected}");
}

#[test]
fn student_t_quantiles_match_the_tables() {
    // Two-sided 95% (p = 0.975) and 99% (p = 0.995) critical values, as tabulated (NIST/SEMATECH
    // e-Handbook, table 1.4.2.3.2) to four decimals.
    for (dof, q975, q995) in [(1.0, 12.7062, 63.6567), (2.0, 4.3027, 9.9248), (5.0, 2.5706, 4.0321), (10.0, 2.2281, 3.1693), (30.0, 2.0423, 2.7500), (100.0, 1.9840, 2.6259)] {
        close(student_t_quantile(0.975, dof), q975, 5e-5, &format!("t 0.975 with {dof} dof"));
        close(student_t_quantile(0.995, dof), q995, 5e-5, &format!("t 0.995 with {dof} dof"));
        close(student_t_quantile(0.025, dof), -q975, 5e-5, &format!("t 0.025 with {dof} dof"));
    }
    // Many degrees of freedom: the normal quantile, 1.959964.
    close(student_t_quantile(0.975, 1e7), 1.959_964, 1e-6, "t with 1e7 dof");
    assert_eq!(student_t_cdf(0.0, 3.0), 0.5);
}

#[test]
fn chi_squared_quantiles_match_the_tables() {
    // NIST/SEMATECH table 1.4.2.3.4 (lower and upper critical values), and 2 dof in closed form:
    // P = 1 - exp(-x / 2).
    for (p, dof, x) in [(0.025, 1.0, 0.000_982), (0.025, 10.0, 3.247), (0.975, 10.0, 20.483), (0.025, 100.0, 74.222), (0.975, 100.0, 129.561), (0.05, 30.0, 18.493)] {
        close(chi_squared_quantile(p, dof), x, 1e-3, &format!("chi-squared {p} with {dof} dof"));
    }
    close(chi_squared_quantile(0.95, 2.0), -2.0 * 0.05f64.ln(), 1e-9, "chi-squared 0.95 with 2 dof");
    close(ln_gamma(0.5), std::f64::consts::PI.sqrt().ln(), 1e-14, "ln Gamma(1/2)");
    close(ln_gamma(10.0), 362_880f64.ln(), 1e-14, "ln Gamma(10)");
    close(incomplete_beta(2.0, 3.0, 0.4), 0.5248, 1e-12, "I_0.4(2, 3)");
}

#[test]
fn the_interval_covers_a_known_mean_at_its_confidence() {
    // 4000 trials of n normal samples (Box-Muller from PCG): the Student-t interval holds the true
    // mean in 95% of them, within 3 standard errors of a binomial proportion; the chi-squared
    // limit bounds the true standard deviation from above in 97.5% of them (a one-sided limit).
    let mut rng = rand_pcg::Pcg32::seed_from_u64(11);
    let trials = 4000;
    for n in [4u32, 16, 64] {
        let f = interval_factors(0.95, n).unwrap();
        let (mut covered, mut bounded) = (0, 0);
        for _ in 0..trials {
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random());
                    3.0 + 2.0 * (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
                })
                .collect();
            let mean = x.iter().sum::<f64>() / n as f64;
            let s = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
            covered += ((mean - 3.0).abs() <= f.t * s / (n as f64).sqrt()) as u32;
            bounded += (s * f.sigma_upper >= 2.0) as u32;
        }
        for (what, count, p) in [("mean", covered, 0.95), ("standard deviation", bounded, 0.975)] {
            let rate = count as f64 / trials as f64;
            let error = (p * (1.0 - p) / trials as f64).sqrt();
            assert!((rate - p).abs() < 3.0 * error, "n = {n}: the {what} is covered in {rate} of the trials, expected {p} +- {error:.4}");
        }
    }
}

#[test]
fn a_lone_firefly_keeps_its_converged_neighbours_sampling() {
    // An 8x8 film of 64 samples each, all of one value (converged: zero variance), but for one
    // pixel whose samples disagree (a firefly among them). The controller keeps that pixel and
    // its eight neighbours sampling, and only them: a stopped region cannot hide it. At the
    // corner, its three neighbours; a neighbour that took the most samples stays stopped.
    use strata::device_data::layouts::FilmPixel;
    use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings, Controller};
    let (width, height) = (8u32, 8u32);
    let settings = AdaptiveSettings { mode: AdaptiveMode::Confidence, target_error: 0.05, ..Default::default() };
    let flat = FilmPixel { mean: [0.5; 3], sample_count: 64, ..Default::default() };
    let firefly = FilmPixel { mean: [0.6; 3], m2: [400.0; 3], luminance_m2: 400.0, ..flat };
    let active = |at: (u32, u32), saturated: Option<(u32, u32)>| {
        let mut film = vec![flat; (width * height) as usize];
        film[(at.1 * width + at.0) as usize] = firefly;
        if let Some((x, y)) = saturated {
            film[(y * width + x) as usize].sample_count = 4096;
        }
        let decision = Controller::new(settings).decide(&film, width, height, 4096);
        assert_eq!(decision.converged, film.len() - 1);
        decision.active.iter().map(|&i| (i % width, i / width)).collect::<Vec<_>>()
    };
    let around = |x: u32, y: u32| (y.saturating_sub(1)..=(y + 1).min(height - 1)).flat_map(move |ny| (x.saturating_sub(1)..=(x + 1).min(width - 1)).map(move |nx| (nx, ny))).collect::<Vec<_>>();
    assert_eq!(active((3, 4), None), around(3, 4));
    assert_eq!(active((3, 4), None).len(), 9);
    assert_eq!(active((0, 0), None), [(0, 0), (1, 0), (0, 1), (1, 1)]);
    let without: Vec<_> = around(3, 4).into_iter().filter(|&p| p != (4, 5)).collect();
    assert_eq!(active((3, 4), Some((4, 5))), without);
}
