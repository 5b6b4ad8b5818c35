//! Knowing when to stop: which pixels still need samples, judged on the host (in f64) from the
//! film's per-pixel statistics after every pass.
//!
//! `confidence` is sequential sampling (Purgathofer 1986): a pixel has converged once the
//! Student-t confidence interval of its luminance's mean is narrower than the target, relative to
//! the mean, or than an absolute floor for dark pixels. The interval is computed with the upper
//! chi-squared confidence limit of the standard deviation (Lee, Redner and Uselton 1985), so a
//! pixel whose few samples happen to agree is not taken at its word. Unconverged pixels dilate to
//! their eight neighbours: a stopped region cannot hide a lone firefly next to it.
//!
//! `contrast` is Mitchell's (1987) two levels: after the first samples, pixels whose 3 x 3
//! neighbourhood's contrast (Imax - Imin) / (Imax + Imin) exceeds a per-channel threshold in any
//! channel are sampled on to the maximum, in one decision; the rest stop. `halves` is Blender
//! Cycles' estimate from two half buffers: the error sum_c |A_c - I_c| / (1e-4 + sqrt(sum_c I_c))
//! of the even half A against the whole I, below the target.
//!
//! `rmse` spends the samples where they lower the image's mean squared error most. A fixed
//! number N of samples gives the least sum of pixel variances sigma_p^2 / n_p when n_p is in
//! proportion to sigma_p (Neyman's allocation for stratified sampling, 1934); reaching an image
//! MSE of M takes n_p = sigma_p sum_q sigma_q / (P M) over P pixels. Equal-error rules (the
//! confidence mode's n_p in proportion to sigma_p^2) give no lower MSE than uniform sampling for
//! the samples they take; this one does, wherever pixels differ in noise.
//!
//! Deciding on the samples one averages biases the image (Kirk and Arvo 1991). `unbiased`
//! decides on the samples of even index and outputs the others, which the decision never saw.

use super::confidence::IntervalTable;
use crate::cpu::color::luminance;
use crate::device_data::layouts::FilmPixel;
use glam::Vec3;

crate::choices! {
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum AdaptiveMode {
        /// Every pixel gets the same number of samples (the baseline).
        #[default]
        Off = "off",
        /// Sequential: a pixel stops once its confidence interval is narrower than the target.
        Confidence = "confidence",
        /// Mitchell's two levels: where the neighbourhood's contrast exceeds a threshold, sample on.
        Contrast = "contrast",
        /// Blender Cycles' half-buffer error below the target.
        Halves = "halves",
        /// Neyman allocation: samples in proportion to each pixel's standard deviation, until the
        /// image's RMSE is the target times its mean luminance.
        Rmse = "rmse",
        /// Whitted's recursion: each pixel's corners, its square split in four where they differ
        /// (deterministic in the pixel position, and biased).
        Whitted = "whitted",
        /// Kajiya's split nodes: a k-d tree of strata per pixel, the leaf of largest variance split.
        Kajiya = "kajiya",
    }
}

impl AdaptiveMode {
    /// Refined in the pixel's square by the host (`refine`), not judged pixel by pixel.
    pub fn refines(self) -> bool {
        matches!(self, AdaptiveMode::Whitted | AdaptiveMode::Kajiya)
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveSettings {
    pub mode: AdaptiveMode,
    /// The confidence level of the intervals (and of the `error` layer).
    pub confidence: f64,
    /// What must be reached: a pixel's interval half-width relative to its mean luminance
    /// (confidence), the image's RMSE relative to its mean luminance (rmse), Cycles' error
    /// (halves).
    pub target_error: f64,
    /// The absolute half-width (in luminance) that is close enough whatever the mean: dark pixels
    /// would never reach a relative target.
    pub error_floor: f64,
    /// Samples every pixel takes before it may stop.
    pub min_spp: u32,
    /// Decide on the samples of even index, output the others.
    pub unbiased: bool,
    /// The contrast and whitted modes' thresholds, red, green, blue.
    pub contrast: [f64; 3],
    /// The most times whitted splits a pixel's square in four.
    pub split_depth: u32,
}

/// Mitchell's thresholds (1987), set by eye for the eye's sensitivity to each channel.
pub const MITCHELL_CONTRAST: [f64; 3] = [0.4, 0.3, 0.6];

impl Default for AdaptiveSettings {
    fn default() -> Self {
        AdaptiveSettings { mode: AdaptiveMode::Off, confidence: 0.95, target_error: 0.02, error_floor: 1e-3, min_spp: 16, unbiased: false, contrast: MITCHELL_CONTRAST, split_depth: 3 }
    }
}

impl AdaptiveSettings {
    pub fn check(&self) -> Result<(), super::RenderError> {
        let invalid = |message: String| Err(super::RenderError::Settings(message));
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return invalid(format!("--confidence (adaptive.confidence) must be between 0 and 1 (exclusive), not {}", self.confidence));
        }
        if !(self.target_error > 0.0 && self.target_error.is_finite()) {
            return invalid(format!("--target-error (adaptive.target_error) must be above 0, not {}", self.target_error));
        }
        if !(self.error_floor >= 0.0 && self.error_floor.is_finite()) {
            return invalid(format!("--error-floor (adaptive.error_floor) must be 0 or more, not {}", self.error_floor));
        }
        if self.min_spp < 2 && !(self.mode == AdaptiveMode::Whitted && self.min_spp == 1) {
            return invalid(format!("--min-spp must be at least 2 (a variance needs two samples; whitted's corners: 1), not {}", self.min_spp));
        }
        if self.unbiased && self.min_spp < 4 {
            return invalid(format!("--unbiased decides on half the samples: --min-spp must be at least 4, not {}", self.min_spp));
        }
        if self.unbiased && self.mode == AdaptiveMode::Halves {
            return invalid("the halves mode judges each pixel by both halves of its samples: --unbiased does not apply".into());
        }
        if self.unbiased && self.mode == AdaptiveMode::Whitted {
            return invalid("--unbiased does not apply to the whitted mode, whose samples are fixed points".into());
        }
        if self.split_depth > super::whitted::MAX_SPLIT_DEPTH {
            return invalid(format!("--split-depth must be at most {}, not {}", super::whitted::MAX_SPLIT_DEPTH, self.split_depth));
        }
        if !self.contrast.iter().all(|&c| c > 0.0 && c < 1.0) {
            return invalid(format!("--contrast thresholds must be between 0 and 1 (exclusive), not {:?}", self.contrast));
        }
        Ok(())
    }
}

/// A pixel's luminance estimate: mean, the half-width of its Student-t interval at the
/// settings' confidence, and that half-width widened by the chi-squared guard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelEstimate {
    pub mean: f64,
    pub half_width: f64,
    pub guarded_half_width: f64,
}

pub fn pixel_estimate(pixel: &FilmPixel, table: &mut IntervalTable) -> Option<PixelEstimate> {
    let factors = table.get(pixel.sample_count)?;
    let n = pixel.sample_count as f64;
    let standard_error = (pixel.luminance_m2.max(0.0) as f64 / (n - 1.0) / n).sqrt();
    let half_width = factors.t * standard_error;
    Some(PixelEstimate { mean: luminance(Vec3::from(pixel.mean)) as f64, half_width, guarded_half_width: half_width * factors.sigma_upper })
}

/// The `error` layer: the interval's half-width relative to the mean luminance (0 for a pixel
/// known exactly, infinite where the mean is 0 but not its interval, NaN below two samples).
pub fn relative_error(pixel: &FilmPixel, table: &mut IntervalTable) -> f64 {
    match pixel_estimate(pixel, table) {
        None => f64::NAN,
        Some(e) if e.half_width == 0.0 => 0.0,
        Some(e) => e.half_width / e.mean.abs(),
    }
}

/// What the controller decided after a pass.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Decision {
    /// Pixels (row-major indices) that take more samples.
    pub active: Vec<u32>,
    /// Pixels that meet their mode's criterion.
    pub converged: usize,
    /// The worst unconverged pixel's measure over what it may be (1: at the target; above: short
    /// of it; 0 when every pixel has converged).
    pub worst: f64,
}

/// One half of a pixel's samples as a pixel of its own: those of even index, or the others (the
/// whole less the even half, Chan's merge run backwards in f64).
pub fn half(pixel: &FilmPixel, even: bool) -> FilmPixel {
    if even {
        return FilmPixel { mean: pixel.even_mean, sample_count: pixel.even_count, m2: pixel.even_m2, luminance_m2: pixel.even_luminance_m2, ..Default::default() };
    }
    let (n, na) = (pixel.sample_count as f64, pixel.even_count as f64);
    let nb = n - na;
    if nb <= 0.0 {
        return FilmPixel::default();
    }
    let channel = |whole: [f32; 3], part: [f32; 3], m2: [f32; 3], part_m2: [f32; 3]| {
        let mut mean = [0.0f32; 3];
        let mut rest = [0.0f32; 3];
        for c in 0..3 {
            let mb = (n * whole[c] as f64 - na * part[c] as f64) / nb;
            let delta = mb - part[c] as f64;
            mean[c] = mb as f32;
            rest[c] = (m2[c] as f64 - part_m2[c] as f64 - delta * delta * na * nb / n).max(0.0) as f32;
        }
        (mean, rest)
    };
    let (mean, m2) = channel(pixel.mean, pixel.even_mean, pixel.m2, pixel.even_m2);
    let delta_y = luminance(Vec3::from(mean)) as f64 - luminance(Vec3::from(pixel.even_mean)) as f64;
    let luminance_m2 = (pixel.luminance_m2 as f64 - pixel.even_luminance_m2 as f64 - delta_y * delta_y * na * nb / n).max(0.0) as f32;
    FilmPixel { mean, sample_count: nb as u32, m2, luminance_m2, ..Default::default() }
}

/// Decides pass by pass which pixels take more samples.
pub struct Controller {
    pub settings: AdaptiveSettings,
    intervals: IntervalTable,
    /// The contrast mode's second level, fixed at its one decision.
    second_level: Option<Vec<bool>>,
}

impl Controller {
    pub fn new(settings: AdaptiveSettings) -> Controller {
        Controller { settings, intervals: IntervalTable::new(settings.confidence), second_level: None }
    }

    /// The pixels (of the whole film, each pixel's statistics of all its samples) that need more
    /// samples: the unconverged ones and their neighbours, but none that has taken `max_spp`.
    pub fn decide(&mut self, film: &[FilmPixel], width: u32, height: u32, max_spp: u32) -> Decision {
        let judged: std::borrow::Cow<[FilmPixel]> = if self.settings.unbiased { film.iter().map(|p| half(p, true)).collect() } else { film.into() };
        let ratios = match self.settings.mode {
            // The refining modes decide in `refine`, not here.
            AdaptiveMode::Off | AdaptiveMode::Whitted | AdaptiveMode::Kajiya => vec![0.0; film.len()],
            AdaptiveMode::Confidence => judged.iter().map(|p| self.confidence_ratio(p)).collect(),
            AdaptiveMode::Halves => film.iter().map(|p| halves_error(p) / self.settings.target_error).collect(),
            AdaptiveMode::Rmse => self.neyman_ratios(&judged),
            AdaptiveMode::Contrast => {
                let ratios = contrast_ratios(&judged, width as usize, height as usize, self.settings.contrast);
                // Mitchell's two levels: the one test after the first samples decides for good.
                let failed = self.second_level.get_or_insert_with(|| ratios.iter().map(|&r| r > 1.0).collect());
                ratios.iter().zip(failed.iter()).map(|(&r, &f)| if f { r.max(1.0 + f64::EPSILON) } else { r.min(1.0) }).collect()
            }
        };
        let unconverged: Vec<bool> = ratios.iter().map(|&r| r > 1.0).collect();
        let converged = unconverged.iter().filter(|&&u| !u).count();
        let worst = ratios.iter().copied().filter(|&r| r > 1.0).fold(0.0, f64::max);
        let (w, h) = (width as usize, height as usize);
        let mut active = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if film[i].sample_count + film[i].dropped >= max_spp {
                    continue;
                }
                let near = (y.saturating_sub(1)..(y + 2).min(h)).any(|ny| (x.saturating_sub(1)..(x + 2).min(w)).any(|nx| unconverged[ny * w + nx]));
                if near {
                    active.push(i as u32);
                }
            }
        }
        Decision { active, converged, worst }
    }

    /// The samples a judged pixel must hold before it may stop: the even half holds half of them.
    fn judged_minimum(&self) -> u32 {
        if self.settings.unbiased { self.settings.min_spp / 2 } else { self.settings.min_spp }
    }

    /// Each pixel's Neyman sample count over the samples it holds (at most 1: converged), its
    /// standard deviation the chi-squared guard's upper limit.
    fn neyman_ratios(&mut self, film: &[FilmPixel]) -> Vec<f64> {
        let (s, minimum) = (self.settings, self.judged_minimum());
        let sigma: Vec<Option<f64>> = film
            .iter()
            .map(|p| {
                let factors = self.intervals.get(p.sample_count)?;
                Some((p.luminance_m2.max(0.0) as f64 / (p.sample_count - 1) as f64).sqrt() * factors.sigma_upper)
            })
            .collect();
        let pixels = film.len() as f64;
        let mean_luminance = film.iter().map(|p| luminance(Vec3::from(p.mean)) as f64).sum::<f64>() / pixels;
        let target_mse = (s.target_error * mean_luminance.abs()).max(s.error_floor).powi(2);
        let sum_sigma: f64 = sigma.iter().flatten().sum();
        film.iter()
            .zip(&sigma)
            .map(|(p, sigma)| match sigma {
                Some(sigma) if p.sample_count >= minimum => sigma * sum_sigma / (pixels * target_mse) / p.sample_count as f64,
                _ => f64::INFINITY,
            })
            .collect()
    }

    /// The guarded half-width over what the pixel may have (at most 1: converged).
    fn confidence_ratio(&mut self, pixel: &FilmPixel) -> f64 {
        let s = self.settings;
        if pixel.sample_count < self.judged_minimum() {
            return f64::INFINITY;
        }
        match pixel_estimate(pixel, &mut self.intervals) {
            None => f64::INFINITY,
            Some(e) if e.guarded_half_width == 0.0 => 0.0,
            Some(e) => e.guarded_half_width / (s.target_error * e.mean.abs()).max(s.error_floor),
        }
    }
}

/// Blender Cycles' adaptive-sampling error of a pixel: the even half A against the whole I,
/// sum_c |A_c - I_c| / (1e-4 + sqrt(sum_c I_c)).
pub fn halves_error(pixel: &FilmPixel) -> f64 {
    let difference: f64 = (0..3).map(|c| (pixel.even_mean[c] as f64 - pixel.mean[c] as f64).abs()).sum();
    let total: f64 = pixel.mean.iter().map(|&c| c as f64).sum();
    difference / (1e-4 + total.max(0.0).sqrt())
}

/// Each pixel's largest contrast over its 3 x 3 neighbourhood, per channel over that channel's
/// threshold.
fn contrast_ratios(film: &[FilmPixel], w: usize, h: usize, thresholds: [f64; 3]) -> Vec<f64> {
    let mut out = vec![0.0; film.len()];
    for y in 0..h {
        for x in 0..w {
            let mut ratio = 0.0f64;
            for (c, threshold) in thresholds.iter().enumerate() {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for ny in y.saturating_sub(1)..(y + 2).min(h) {
                    for nx in x.saturating_sub(1)..(x + 2).min(w) {
                        let v = film[ny * w + nx].mean[c] as f64;
                        (lo, hi) = (lo.min(v), hi.max(v));
                    }
                }
                let contrast = if hi + lo > 0.0 { (hi - lo) / (hi + lo) } else { 0.0 };
                ratio = ratio.max(contrast / threshold);
            }
            out[y * w + x] = ratio;
        }
    }
    out
}

crate::choices! {
    /// The optional EXR layers of per-pixel statistics.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum StatisticsLayer {
        /// `variance.R`, `.G`, `.B`: the variance of the pixel's mean, s^2 / n, per channel.
        Variance = "variance",
        /// `spp`: the samples the pixel's mean holds.
        Spp = "spp",
        /// `error`: the confidence interval's half-width relative to the mean luminance.
        Error = "error",
    }
}

pub fn statistics_layers(film: &[FilmPixel], confidence: f64, layers: &[StatisticsLayer]) -> Vec<crate::image::Channel> {
    use crate::image::Channel;
    let mut table = IntervalTable::new(confidence);
    let mut out = Vec::new();
    for layer in layers {
        match layer {
            StatisticsLayer::Variance => {
                for (c, name) in ["R", "G", "B"].iter().enumerate() {
                    let values = film.iter().map(|p| if p.sample_count < 2 { 0.0 } else { p.m2[c] / (p.sample_count - 1) as f32 / p.sample_count as f32 }).collect();
                    out.push(Channel { name: format!("variance.{name}"), values });
                }
            }
            StatisticsLayer::Spp => out.push(Channel { name: "spp".into(), values: film.iter().map(|p| p.sample_count as f32).collect() }),
            StatisticsLayer::Error => out.push(Channel { name: "error".into(), values: film.iter().map(|p| relative_error(p, &mut table) as f32).collect() }),
        }
    }
    out
}
