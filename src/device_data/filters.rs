//! Reconstruction filters, sampled by filter importance sampling (pbrt-v4's approach): each
//! camera ray's offset from the pixel centre is drawn in proportion to |f| and its sample weighs
//! sign(f) times the filter's integral of |f| over its integral, so the running mean of weighted
//! samples converges to the filtered image with no splatting and no float atomics. Filters are
//! separable, f(x, y) = f(x) f(y). Box and tent are sampled exactly; the others from a
//! piecewise-constant table of |f| (`shaders/lib/filter.wgsl`, twin `cpu::filter`).


crate::choices! {
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum FilterKind {
        /// Constant over [-r, r] (default r = 0.5: the pixel itself).
        #[default]
        Box = "box",
        /// 1 - |x| / r (default r = 1).
        Tent = "tent",
        /// exp(-x^2 / (2 sigma^2)) minus its value at r, sigma = r / 3 (default r = 1.5).
        Gaussian = "gaussian",
        /// Mitchell and Netravali (1988) with B = C = 1/3, negative lobes included (default r = 2).
        Mitchell = "mitchell",
        /// sinc(x) sinc(x / r), Lanczos' windowed sinc (default r = 3).
        Lanczos = "lanczos",
    }
}

/// `FILTER` in `shaders/lib/filter.wgsl`.
pub const FILTER_BOX: u32 = 0;
pub const FILTER_TENT: u32 = 1;
pub const FILTER_TABULATED: u32 = 2;

/// Pieces of a tabulated filter's table over [-r, r].
pub const FILTER_TABLE_PIECES: usize = 256;

impl FilterKind {
    pub fn default_radius(self) -> f32 {
        match self {
            FilterKind::Box => 0.5,
            FilterKind::Tent => 1.0,
            FilterKind::Gaussian => 1.5,
            FilterKind::Mitchell => 2.0,
            FilterKind::Lanczos => 3.0,
        }
    }

    /// The sampling code the shader specializes on.
    pub fn code(self) -> u32 {
        match self {
            FilterKind::Box => FILTER_BOX,
            FilterKind::Tent => FILTER_TENT,
            _ => FILTER_TABULATED,
        }
    }

    /// The 1D profile at x (pixels from the centre) for radius r; zero outside [-r, r].
    pub fn evaluate(self, x: f64, radius: f64) -> f64 {
        let a = x.abs();
        if a > radius {
            return 0.0;
        }
        match self {
            FilterKind::Box => 1.0,
            FilterKind::Tent => 1.0 - a / radius,
            FilterKind::Gaussian => {
                let sigma = radius / 3.0;
                let g = |x: f64| (-x * x / (2.0 * sigma * sigma)).exp();
                g(a) - g(radius)
            }
            FilterKind::Mitchell => {
                let (b, c) = (1.0 / 3.0, 1.0 / 3.0);
                let t = 2.0 * a / radius;
                if t < 1.0 {
                    ((12.0 - 9.0 * b - 6.0 * c) * t * t * t + (-18.0 + 12.0 * b + 6.0 * c) * t * t + (6.0 - 2.0 * b)) / 6.0
                } else {
                    ((-b - 6.0 * c) * t * t * t + (6.0 * b + 30.0 * c) * t * t + (-12.0 * b - 48.0 * c) * t + (8.0 * b + 24.0 * c)) / 6.0
                }
            }
            FilterKind::Lanczos => {
                let sinc = |x: f64| if x.abs() < 1e-12 { 1.0 } else { (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x) };
                sinc(a) * sinc(a / radius)
            }
        }
    }

    /// Integral of the 1D profile over [-r, r] (Simpson's rule on 4096 intervals).
    pub fn integral(self, radius: f64) -> f64 {
        simpson(|x| self.evaluate(x, radius), -radius, radius)
    }

    pub fn absolute_integral(self, radius: f64) -> f64 {
        simpson(|x| self.evaluate(x, radius).abs(), -radius, radius)
    }
}

fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let n = 4096;
    let h = (b - a) / n as f64;
    let mut sum = f(a) + f(b);
    for i in 1..n {
        sum += f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    sum * h / 3.0
}

/// The table a tabulated filter is sampled from, appended to the distribution tables: radius,
/// the weight of a positive sample (the integral of |f| over the integral of f, both of the
/// tabulated profile), a piecewise-constant table of |f| over [-r, r], then the sign of each piece.
pub fn filter_table_words(kind: FilterKind, radius: f32) -> Vec<u32> {
    let r = radius as f64;
    let n = FILTER_TABLE_PIECES;
    // Each piece holds the profile's mean over it (midpoint rule on 16 points).
    let values: Vec<f64> = (0..n)
        .map(|i| {
            let (x0, x1) = (-r + 2.0 * r * i as f64 / n as f64, -r + 2.0 * r * (i + 1) as f64 / n as f64);
            (0..16).map(|k| kind.evaluate(x0 + (x1 - x0) * (k as f64 + 0.5) / 16.0, r)).sum::<f64>() / 16.0
        })
        .collect();
    let (absolute, signed): (f64, f64) = (values.iter().map(|v| v.abs()).sum(), values.iter().sum());
    let weight = absolute / signed;
    let mut words = vec![radius.to_bits(), (weight as f32).to_bits()];
    words.extend(super::distributions::piecewise_constant_words(&values));
    words.extend(values.iter().map(|v| (if *v < 0.0 { -1.0f32 } else { 1.0 }).to_bits()));
    words
}
