//! Knowing when to stop: which pixels still need samples, judged on the host (in f64) from the
//! film's per-pixel statistics after every pass.
//!
//! `confidence` is sequential sampling (Purgathofer 1986): a pixel has converged once the
//! Student-t confidence interval of its luminance's mean is narrower than the target, relative to
//! the mean, or than an absolute floor for dark pixels. The interval is computed with the upper
//! chi-squared confidence limit of the standard deviation (Lee, Redner and Uselton 1985), so a
//! pixel whose few samples happen to agree is not taken at its word. Unconverged pixels dilate to
//! their eight neighbours: a stopped region cannot hide a lone firefly next to it.

use super::confidence::IntervalTable;
use crate::cpu::color::luminance;
use crate::gpu::layouts::FilmPixel;
use glam::Vec3;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum AdaptiveMode {
    /// Every pixel gets the same number of samples (the baseline).
    #[default]
    Off,
    /// Sequential: a pixel stops once its confidence interval is narrower than the target.
    Confidence,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveSettings {
    pub mode: AdaptiveMode,
    /// The confidence level of the intervals (and of the `error` layer).
    pub confidence: f64,
    /// The interval's half-width a pixel must reach, relative to its mean luminance.
    pub target_error: f64,
    /// The absolute half-width (in luminance) that is close enough whatever the mean: dark pixels
    /// would never reach a relative target.
    pub error_floor: f64,
    /// Samples every pixel takes before it may stop.
    pub min_spp: u32,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        AdaptiveSettings { mode: AdaptiveMode::Off, confidence: 0.95, target_error: 0.02, error_floor: 1e-3, min_spp: 16 }
    }
}

impl AdaptiveSettings {
    pub fn check(&self) -> Result<(), String> {
        if !(self.confidence > 0.0 && self.confidence < 1.0) {
            return Err(format!("--confidence must be between 0 and 1 (exclusive), not {}", self.confidence));
        }
        if !(self.target_error > 0.0 && self.target_error.is_finite()) {
            return Err(format!("--target-error must be above 0, not {}", self.target_error));
        }
        if !(self.error_floor >= 0.0 && self.error_floor.is_finite()) {
            return Err(format!("--error-floor must be 0 or more, not {}", self.error_floor));
        }
        if self.min_spp < 2 {
            return Err(format!("--min-spp must be at least 2 (a variance needs two samples), not {}", self.min_spp));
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
    /// Pixels whose interval meets the target.
    pub converged: usize,
    /// The largest guarded half-width over what that pixel may have (1: at the target; above:
    /// short of it), over the unconverged pixels.
    pub worst: f64,
}

impl AdaptiveSettings {
    /// Whether a pixel's estimate meets the target, and how far its guarded half-width is from
    /// what it may be (below 1: met).
    fn judge(&self, pixel: &FilmPixel, table: &mut IntervalTable) -> f64 {
        if pixel.sample_count < self.min_spp {
            return f64::INFINITY;
        }
        match pixel_estimate(pixel, table) {
            None => f64::INFINITY,
            Some(e) => {
                let allowed = (self.target_error * e.mean.abs()).max(self.error_floor);
                if e.guarded_half_width == 0.0 { 0.0 } else { e.guarded_half_width / allowed }
            }
        }
    }

    /// The pixels that need more samples: the unconverged ones and their neighbours, except those
    /// that have taken `max_spp` already.
    pub fn decide(&self, film: &[FilmPixel], width: u32, height: u32, max_spp: u32, table: &mut IntervalTable) -> Decision {
        let (w, h) = (width as usize, height as usize);
        let ratios: Vec<f64> = film.iter().map(|p| self.judge(p, table)).collect();
        let unconverged: Vec<bool> = ratios.iter().map(|&r| r > 1.0).collect();
        let converged = unconverged.iter().filter(|&&u| !u).count();
        let worst = ratios.iter().copied().filter(|&r| r > 1.0).fold(0.0, f64::max);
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
}

/// The optional EXR layers of per-pixel statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StatisticsLayer {
    /// `variance.R`, `.G`, `.B`: the variance of the pixel's mean, s^2 / n, per channel.
    Variance,
    /// `spp`: the samples the pixel's mean holds.
    Spp,
    /// `error`: the confidence interval's half-width relative to the mean luminance.
    Error,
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
