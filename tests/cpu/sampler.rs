//! The samplers' defining properties, on the CPU twin (bit-identical to the WGSL, see the gpu
//! test binary): permutations are permutations, jittered strata hold one sample each, Sobol'
//! prefixes are (0,m,2)-nets, Poisson points keep their distance, every sampler is uniform, and
//! the structured ones converge faster than independent sampling.

use strata::render::settings::{AdaptiveSettingsFile, FilmSettings, Settings};
use strata::cpu::sampler::{SampleKey, permute_element, sample_1d, sample_2d};
use strata::device_data::sampler_data::{SamplerData, SamplerKind, toroidal_distance};

const ALL: [SamplerKind; 4] = [SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol];

fn key(pixel: u32, index: u32) -> SampleKey {
    SampleKey { pixel, index, seed: 42 }
}

#[test]
fn permute_element_is_a_permutation() {
    for n in [1u32, 2, 3, 7, 16, 100, 1000, 4097] {
        for seed in [0u32, 1, 0x1234_5678, u32::MAX] {
            let mut seen = vec![false; n as usize];
            for i in 0..n {
                let p = permute_element(i, n, seed);
                assert!(p < n && !seen[p as usize], "n {n} seed {seed}: {i} -> {p} repeats or is out of range");
                seen[p as usize] = true;
            }
        }
    }
}

#[test]
fn jittered_strata_hold_exactly_one_sample_each() {
    for spp in [1u32, 4, 16, 64, 256] {
        let (sampler, _) = SamplerData::new(SamplerKind::Stratified, spp, 1);
        let n = (spp as f64).sqrt() as usize;
        for pixel in [0u32, 5, 99] {
            for dimension in [0u32, 3, 9] {
                let mut cells = vec![0u32; n * n];
                let mut strata = vec![0u32; spp as usize];
                for index in 0..spp {
                    let [x, y] = sample_2d(&sampler, key(pixel, index), dimension);
                    cells[(y * n as f32) as usize * n + (x * n as f32) as usize] += 1;
                    strata[(sample_1d(&sampler, key(pixel, index), dimension) * spp as f32) as usize] += 1;
                }
                assert!(cells.iter().all(|&c| c == 1), "{spp} spp, pixel {pixel}, dimension {dimension}: 2D strata {cells:?}");
                assert!(strata.iter().all(|&c| c == 1), "{spp} spp, pixel {pixel}, dimension {dimension}: 1D strata {strata:?}");
            }
        }
    }
}

#[test]
fn jittered_strata_order_differs_between_dimensions() {
    // pbrt-v4's padding: the stratum of sample i is permuted independently per dimension, so
    // dimension 0 and dimension 2 of the same sample are not in the same stratum every time.
    let (sampler, _) = SamplerData::new(SamplerKind::Stratified, 64, 1);
    let stratum = |index: u32, dimension: u32| (sample_1d(&sampler, key(3, index), dimension) * 64.0) as u32;
    let same = (0..64).filter(|&i| stratum(i, 0) == stratum(i, 2)).count();
    assert!(same < 8, "{same} of 64 samples share their stratum across dimensions");
}

#[test]
fn sobol_prefixes_are_zero_m_two_nets() {
    // The first 2^m samples of every pixel and 2D pair: each elementary interval of area 2^-m
    // (2^a by 2^b cells, a + b = m) holds exactly one point.
    let (sampler, _) = SamplerData::new(SamplerKind::Sobol, 1, 1);
    for pixel in [0u32, 1, 1234] {
        for dimension in [0u32, 5, 8] {
            let points: Vec<[f32; 2]> = (0..1024).map(|i| sample_2d(&sampler, key(pixel, i), dimension)).collect();
            for m in 0..=10u32 {
                let count = 1usize << m;
                for a in 0..=m {
                    let (cols, rows) = (1usize << a, 1usize << (m - a));
                    let mut cells = vec![0u32; cols * rows];
                    for p in &points[..count] {
                        cells[(p[1] * rows as f32) as usize * cols + (p[0] * cols as f32) as usize] += 1;
                    }
                    assert!(cells.iter().all(|&c| c == 1), "pixel {pixel}, dimension {dimension}: {count} points in {cols}x{rows} cells");
                }
            }
        }
    }
}

#[test]
fn poisson_points_keep_their_minimum_distance() {
    for spp in [16u32, 64, 256, 1024] {
        let (sampler, note) = SamplerData::new(SamplerKind::Poisson, spp, 7);
        let m = sampler.pattern.len();
        assert!(m >= spp as usize, "the pattern has at least spp points ({m})");
        // A maximal Poisson-disk set of m points has a radius near sqrt(0.7 / m): well above a
        // random set's nearest-neighbour distances.
        assert!(sampler.min_distance > 0.6 / (m as f32).sqrt(), "{spp}: minimum distance {} for {m} points", sampler.min_distance);
        assert!(note.unwrap().contains(&format!("{:.4}", sampler.min_distance)), "the note names the distance");
        // A pixel's first m samples are the pattern shifted on the torus: the distance holds.
        for pixel in [0u32, 17] {
            let points: Vec<[f32; 2]> = (0..m as u32).map(|i| sample_2d(&sampler, key(pixel, i), 0)).collect();
            for i in 0..m {
                for j in 0..i {
                    let d = toroidal_distance(points[i], points[j]);
                    assert!(d >= sampler.min_distance * (1.0 - 1e-5), "{spp}: points {i} and {j} are {d} apart");
                }
            }
        }
    }
}

#[test]
fn mitchells_two_levels_keep_a_sparse_poisson_set_first() {
    // The contrast mode's sampler: a pixel's first 16 samples are a Poisson-disk set of their
    // own, near sqrt(0.7 / 16) apart, and the 256 with them one of the smaller distance; the
    // first level is never moved by the second.
    let (sampler, note) = SamplerData::two_level_poisson(16, 256, 7);
    let (first, m) = (sampler.first_level as usize, sampler.pattern.len());
    assert!(first >= 16 && m >= 256, "{first} and {m} points");
    assert!(sampler.first_level_distance > 0.6 / (first as f32).sqrt(), "first level: {}", sampler.first_level_distance);
    assert!(sampler.min_distance > 0.6 / (m as f32).sqrt() && sampler.first_level_distance > 2.0 * sampler.min_distance);
    assert!(note.contains(&format!("{:.4}", sampler.first_level_distance)) && note.contains(&format!("{:.4}", sampler.min_distance)), "{note}");
    for pixel in [0u32, 17] {
        let points: Vec<[f32; 2]> = (0..m as u32).map(|i| sample_2d(&sampler, key(pixel, i), 0)).collect();
        for i in 0..m {
            for j in 0..i {
                let d = toroidal_distance(points[i], points[j]);
                let bound = if i < first { sampler.first_level_distance } else { sampler.min_distance };
                assert!(d >= bound * (1.0 - 1e-5), "points {i} and {j} are {d} apart");
            }
        }
    }
    let job = |sampler: Option<SamplerKind>| {
        let overrides = Settings { film: FilmSettings { width: Some(16), height: Some(16), sampler, ..Default::default() }, adaptive: AdaptiveSettingsFile { mode: Some(strata::render::adaptive::AdaptiveMode::Contrast), ..Default::default() }, ..Default::default() };
        strata::render::job::Job::prepare(None, &overrides).unwrap()
    };
    let contrast = job(None);
    assert_eq!((contrast.data.choices().sampler.kind, contrast.data.choices().sampler.first_level >= 16), (SamplerKind::Poisson, true), "the contrast mode's default");
    let chosen = job(Some(SamplerKind::Sobol));
    assert_eq!(chosen.data.choices().sampler.kind, SamplerKind::Sobol);
    assert!(chosen.notes.iter().any(|n| n.contains("Mitchell's first level is Poisson-disk")), "{:?}", chosen.notes);
}

/// Chi-squared with 99 degrees of freedom exceeds 154.8 with probability 0.0003 (the 0.001 level
/// corrected for the 4 samplers tested, Bonferroni).
const CHI2_99_CRITICAL: f64 = 154.8;

#[test]
fn every_sampler_is_uniform_by_chi_squared() {
    // 100 cells per histogram, 1000 pixels of 100 samples: 10^5 values per test.
    for kind in ALL {
        let (sampler, _) = SamplerData::new(kind, 100, 3);
        let mut cells_2d = vec![0u32; 100];
        let mut cells_1d = vec![0u32; 100];
        for pixel in 0..1000 {
            for index in 0..100 {
                let [x, y] = sample_2d(&sampler, key(pixel, index), 5);
                cells_2d[(y * 10.0) as usize * 10 + (x * 10.0) as usize] += 1;
                cells_1d[(sample_1d(&sampler, key(pixel, index), 12) * 100.0) as usize] += 1;
            }
        }
        for (what, cells) in [("2D", &cells_2d), ("1D", &cells_1d)] {
            let chi2: f64 = cells.iter().map(|&c| (c as f64 - 1000.0).powi(2) / 1000.0).sum();
            assert!(chi2 < CHI2_99_CRITICAL, "{kind:?} {what}: chi-squared {chi2:.1}");
        }
    }
}

/// RMSE over `pixels` independent estimates of the integral of `f` over [0,1)^2 with `n` samples.
fn rmse(kind: SamplerKind, n: u32, f: &dyn Fn(f64, f64) -> f64, exact: f64) -> f64 {
    let pixels = 256;
    let (sampler, _) = SamplerData::new(kind, n, 9);
    let mut sum = 0.0;
    for pixel in 0..pixels {
        let estimate: f64 = (0..n)
            .map(|i| {
                let [x, y] = sample_2d(&sampler, key(pixel, i), 0);
                f(x as f64, y as f64)
            })
            .sum::<f64>()
            / n as f64;
        sum += (estimate - exact).powi(2);
    }
    (sum / pixels as f64).sqrt()
}

/// Least-squares slope of log RMSE against log n.
fn slope(points: &[(f64, f64)]) -> f64 {
    let logs: Vec<(f64, f64)> = points.iter().map(|&(n, e)| (n.ln(), e.ln())).collect();
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / logs.len() as f64, logs.iter().map(|p| p.1).sum::<f64>() / logs.len() as f64);
    logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / logs.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>()
}

#[test]
fn structured_samplers_converge_faster_than_independent() {
    // Theory for 2D: independent RMSE ~ n^-0.5 for any integrand; jittered ~ n^-1 for smooth and
    // n^-0.75 for an edge; Owen-scrambled Sobol' ~ n^-1.5 smooth (n^-0.75 with an edge). Bounds
    // leave room for the noise of 256 estimates per point (a slope error of about 0.02).
    let smooth = |x: f64, y: f64| (-(x * x + y * y)).exp();
    let erf1 = 0.842_700_792_949_714_9_f64; // erf(1)
    let smooth_exact = (std::f64::consts::PI.sqrt() / 2.0 * erf1).powi(2);
    let edge = |x: f64, y: f64| if x + y < 0.8 { 1.0 } else { 0.0 };
    let edge_exact = 0.32;
    let counts = [16u32, 64, 256, 1024];
    let mut report = String::new();
    for (kind, smooth_bounds, edge_bounds) in [
        (SamplerKind::Independent, (-0.62, -0.38), (-0.62, -0.38)),
        (SamplerKind::Stratified, (-1.2, -0.85), (-0.9, -0.62)),
        (SamplerKind::Sobol, (-1.8, -1.2), (-0.95, -0.62)),
    ] {
        for (name, f, exact, (lo, hi)) in [("smooth", &smooth as &dyn Fn(f64, f64) -> f64, smooth_exact, smooth_bounds), ("edge", &edge, edge_exact, edge_bounds)] {
            let points: Vec<(f64, f64)> = counts.iter().map(|&n| (n as f64, rmse(kind, n, f, exact))).collect();
            let s = slope(&points);
            report.push_str(&format!("{kind:?} {name}: slope {s:.3}\n"));
            assert!(s > lo && s < hi, "{kind:?} {name}: slope {s:.3} outside ({lo}, {hi}); RMSE {points:?}");
        }
    }
    eprint!("{report}");
}

#[test]
fn periodograms_show_white_and_blue_noise() {
    // For independent uniform points the expected periodogram at every non-zero integer
    // frequency is exactly 1; jittered and Poisson-disk sets remove power at low frequencies.
    use strata::lab::pictures::periodogram;
    let half = 8i64;
    let side = (2 * half + 1) as usize;
    let ring_mean = |p: &[f64], lo: f64, hi: f64| {
        let values: Vec<f64> = (0..side * side)
            .filter_map(|i| {
                let (fx, fy) = ((i % side) as f64 - half as f64, (i / side) as f64 - half as f64);
                let r = fx.hypot(fy);
                (r >= lo && r <= hi && r > 0.0).then_some(p[i])
            })
            .collect();
        values.iter().sum::<f64>() / values.len() as f64
    };
    let white = periodogram(SamplerKind::Independent, 256, 64, 1, half);
    let all = ring_mean(&white, 0.0, 100.0);
    assert!((all - 1.0).abs() < 0.05, "independent: mean power {all} (expected 1)");
    for kind in [SamplerKind::Stratified, SamplerKind::Poisson] {
        let p = periodogram(kind, 256, 64, 1, half);
        let low = ring_mean(&p, 0.0, 3.0);
        assert!(low < 0.3, "{kind:?}: power {low} below frequency 3 (white noise has 1)");
    }
}
