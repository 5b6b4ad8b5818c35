//! Pearson's chi-squared goodness-of-fit test, done as Mitsuba's chi2 harness does it: expected
//! counts from the density integrated over each cell, cells with fewer than 5 expected samples
//! pooled, and a significance level corrected for the number of tests run.

/// Significance of each test: 1% overall, Sidak-corrected for `tests` tests.
pub fn corrected_significance(tests: u32) -> f64 {
    1.0 - (1.0 - 0.01f64).powf(1.0 / tests as f64)
}

/// Returns a one-line report; Err when the hypothesis is rejected at `significance`.
pub fn chi2_test(name: &str, observed: &[f64], probabilities: &[f64], significance: f64) -> Result<String, String> {
    let n: f64 = observed.iter().sum();
    let total_probability: f64 = probabilities.iter().sum();
    // Pool cells expecting fewer than 5 samples into one.
    let (mut pooled_observed, mut pooled_expected) = (0.0, 0.0);
    let mut cells = Vec::new();
    for (&o, &p) in observed.iter().zip(probabilities) {
        let e = p / total_probability * n;
        if e < 5.0 {
            if o > 0.0 && e == 0.0 {
                return Err(format!("{name}: {o} samples fell where the density is 0"));
            }
            pooled_observed += o;
            pooled_expected += e;
        } else {
            cells.push((o, e));
        }
    }
    if pooled_expected > 0.0 {
        cells.push((pooled_observed, pooled_expected));
    }
    let statistic: f64 = cells.iter().map(|(o, e)| (o - e).powi(2) / e).sum();
    let dof = cells.len() as f64 - 1.0;
    let p = chi2_survival(statistic, dof);
    let report = format!("{name}: chi2 {statistic:.1} with {dof} degrees of freedom, p = {p:.4} (level {significance:.5})");
    if (total_probability - 1.0).abs() > 1e-3 {
        return Err(format!("{report}: the density integrates to {total_probability}, not 1"));
    }
    if p < significance { Err(report) } else { Ok(report) }
}

/// P(X > x) for X chi-squared with k degrees of freedom: the regularized upper incomplete gamma
/// function Q(k/2, x/2), by its series below a + 1 and its continued fraction above (the usual
/// split, each converging fast on its side).
pub fn chi2_survival(x: f64, k: f64) -> f64 {
    let (a, x) = (k / 2.0, x / 2.0);
    if x <= 0.0 {
        return 1.0;
    }
    let log_prefix = -x + a * x.ln() - ln_gamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum) = (1.0 / a, 1.0 / a);
        for n in 1..10_000 {
            term *= x / (a + n as f64);
            sum += term;
            if term.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * log_prefix.exp()
    } else {
        // Modified Lentz evaluation of the continued fraction for Q.
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < 1e-15 {
                break;
            }
        }
        h * log_prefix.exp()
    }
}

/// ln Gamma(x) for x > 0 by Lanczos' approximation (g = 7, nine coefficients).
fn ln_gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Gamma(x) Gamma(1 - x) = pi / sin(pi x).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut sum = C[0];
    for (i, &c) in C.iter().enumerate().skip(1) {
        sum += c / (x + i as f64);
    }
    let t = x + G + 0.5;
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + sum.ln()
}
