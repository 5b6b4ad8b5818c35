//! Confidence intervals for a pixel's mean: Student's t for the mean (Purgathofer 1986), the
//! chi-squared distribution for its variance (Lee, Redner and Uselton 1985), in f64 on the host.
//!
//! The quantiles invert the exact distribution functions (the regularized incomplete beta and
//! gamma functions, by continued fractions and series) by bisection, so they hold at every
//! sample count, not just where an asymptotic expansion does.

/// ln Gamma(x) for x > 0 (Lanczos' approximation with g = 7 and nine coefficients, as tabulated
/// by Godfrey; relative error below 1e-15).
pub fn ln_gamma(x: f64) -> f64 {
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

/// Evaluates the continued fraction 1 / (1 + d1 / (1 + d2 / ...)) whose k-th coefficient
/// `coefficient(k)` gives (k from 1), by the modified Lentz method.
fn continued_fraction(coefficient: impl Fn(u32) -> f64) -> f64 {
    const TINY: f64 = 1e-300;
    let guard = |x: f64| if x.abs() < TINY { TINY } else { x };
    let mut c = 1.0;
    let mut d = 1.0 / guard(1.0 + coefficient(1));
    let mut f = d;
    for k in 2..10_000 {
        let a = coefficient(k);
        d = 1.0 / guard(1.0 + a * d);
        c = guard(1.0 + a / c);
        let delta = c * d;
        f *= delta;
        if (delta - 1.0).abs() < 1e-15 {
            break;
        }
    }
    f
}

/// The regularized incomplete beta function I_x(a, b), by its continued fraction (Abramowitz and
/// Stegun 26.5.8), on the side of x where it converges fast.
pub fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    if x > (a + 1.0) / (a + b + 2.0) {
        return 1.0 - incomplete_beta(b, a, 1.0 - x);
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp() / a;
    let fraction = continued_fraction(|k| {
        let m = (k / 2) as f64;
        if k % 2 == 0 {
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m))
        } else {
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0))
        }
    });
    front * fraction
}

/// The regularized lower incomplete gamma function P(a, x).
pub fn incomplete_gamma(a: f64, x: f64) -> f64 {
    1.0 - upper_incomplete_gamma(a, x)
}

/// The regularized upper incomplete gamma function Q(a, x) = 1 - P(a, x): the series of P below
/// a + 1, the continued fraction of Q above (Abramowitz and Stegun 6.5.29 and 6.5.31), so that
/// small tail probabilities keep their precision.
pub fn upper_incomplete_gamma(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let front = (a * x.ln() - x - ln_gamma(a)).exp();
    if x < a + 1.0 {
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        while term.abs() > sum.abs() * 1e-16 {
            n += 1.0;
            term *= x / n;
            sum += term;
        }
        return 1.0 - front * sum;
    }
    // Q(a, x) = front / (x + 1 - a - 1 (1 - a) / (x + 3 - a - ...)), as a fraction of the form
    // above: b_k = x + 2k + 1 - a, a_k = -k (k - a), normalized term by term.
    let b = |k: u32| x + 2.0 * k as f64 + 1.0 - a;
    let fraction = continued_fraction(|k| -(k as f64) * (k as f64 - a) / (b(k - 1) * b(k)));
    front / b(0) * fraction
}

/// Student's t distribution function with `dof` degrees of freedom.
pub fn student_t_cdf(t: f64, dof: f64) -> f64 {
    let tail = 0.5 * incomplete_beta(0.5 * dof, 0.5, dof / (dof + t * t));
    if t >= 0.0 { 1.0 - tail } else { tail }
}

/// The chi-squared distribution function with `dof` degrees of freedom.
pub fn chi_squared_cdf(x: f64, dof: f64) -> f64 {
    incomplete_gamma(0.5 * dof, 0.5 * x)
}

/// P(X > x) for X chi-squared with `dof` degrees of freedom (precise in the far tail).
pub fn chi_squared_survival(x: f64, dof: f64) -> f64 {
    upper_incomplete_gamma(0.5 * dof, 0.5 * x)
}

/// The x where an increasing `cdf` reaches p, by bisection between `lo` and `hi` (widened until
/// they bracket it).
fn invert(cdf: impl Fn(f64) -> f64, p: f64, mut lo: f64, mut hi: f64) -> f64 {
    while cdf(hi) < p {
        (lo, hi) = (hi, 2.0 * hi);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if cdf(mid) < p { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

/// The p-quantile of Student's t with `dof` degrees of freedom (p in (0, 1)).
pub fn student_t_quantile(p: f64, dof: f64) -> f64 {
    if p < 0.5 {
        return -student_t_quantile(1.0 - p, dof);
    }
    invert(|t| student_t_cdf(t, dof), p, 0.0, 8.0)
}

/// The p-quantile of the chi-squared distribution with `dof` degrees of freedom.
pub fn chi_squared_quantile(p: f64, dof: f64) -> f64 {
    invert(|x| chi_squared_cdf(x, dof), p, 0.0, dof + 10.0)
}

/// The factors that turn a pixel's sample standard deviation s over n samples into the
/// half-width of its mean's confidence interval at `confidence`: t_{(1+c)/2, n-1} s / sqrt(n) by
/// Student's t, and, as the guard against variance that rare bright paths have not shown yet,
/// with s replaced by the upper confidence limit of the standard deviation,
/// s sqrt((n - 1) / chi^2_{(1-c)/2, n-1}).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntervalFactors {
    pub t: f64,
    pub sigma_upper: f64,
}

pub fn interval_factors(confidence: f64, samples: u32) -> Option<IntervalFactors> {
    if samples < 2 {
        return None;
    }
    let dof = (samples - 1) as f64;
    let t = student_t_quantile(0.5 * (1.0 + confidence), dof);
    let sigma_upper = (dof / chi_squared_quantile(0.5 * (1.0 - confidence), dof)).sqrt();
    Some(IntervalFactors { t, sigma_upper })
}

/// Interval factors by sample count, computed once per count a render meets.
#[derive(Debug, Default)]
pub struct IntervalTable {
    confidence: f64,
    factors: std::collections::HashMap<u32, Option<IntervalFactors>>,
}

impl IntervalTable {
    pub fn new(confidence: f64) -> IntervalTable {
        IntervalTable { confidence, factors: Default::default() }
    }

    pub fn get(&mut self, samples: u32) -> Option<IntervalFactors> {
        let confidence = self.confidence;
        *self.factors.entry(samples).or_insert_with(|| interval_factors(confidence, samples))
    }
}
