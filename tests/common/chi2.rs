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

/// P(X > x) for X chi-squared with k degrees of freedom.
pub fn chi2_survival(x: f64, k: f64) -> f64 {
    strata::render::confidence::chi_squared_survival(x, k)
}
