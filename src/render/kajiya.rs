//! Kajiya's (1986) adaptive hierarchical sampling, in the pixel's square: a k-d tree per pixel
//! whose leaves are strata. The pixel starts as one leaf of `min_spp` samples; each round splits,
//! at the middle of its longer side, the leaf with the largest share of the estimate's variance,
//! V_j^2 (s_j^2 + V_j s^2) / n_j (volume V_j, luminance variance s_j^2, n_j samples; the
//! pixel's variance s^2 in proportion to the volume is a prior, since two samples that agree on
//! a leaf an edge crosses say nothing), hands its samples to the halves, and places new samples
//! uniformly in the halves until each holds enough. The pixel is the stratified estimate
//! sum_j V_j mean_j.
//!
//! Two sets of samples. Splits that follow the samples they then weight bias the estimate (Kirk
//! and Arvo 1991), and with a path tracer's heavy tails badly: a bright sample gets its leaf split
//! and its weight halved (the Cornell box came out 8% dark). So samples come in pairs, and as
//! `--unbiased` does for the other modes, those of even index decide (the leaves' variances, the
//! splits, when the pixel stops) and those of odd index, which no decision saw, make the estimate:
//! given the tree, each sits uniformly in its leaf, so each leaf's mean is unbiased, and so is the
//! pixel. A leaf holds at least two deciding samples and one estimating one.
//!
//! The film's variance (and the error layer) is the plain s^2 / n of the estimating samples, not
//! sum_j V_j^2 s_j^2 / n_j: that sum, from two or three samples a leaf, is far below the truth
//! where the leaves are many. The plain one is conservative where stratification helps. A pixel
//! stops at its sample cap or by the confidence mode's rule (`adaptive`) on the plain mean of its
//! deciding samples.

use super::adaptive::AdaptiveSettings;
use super::confidence::IntervalTable;
use super::refine::{Region, pixel_estimate_film};
use crate::cpu::color::luminance;
use crate::cpu::film::is_accumulable;
use crate::cpu::sampler::{DIM_PIXEL, SampleKey, sample_2d};
use crate::gpu::layouts::{FilmPixel, ListedSample, REGION_UNITS};
use crate::render::sampler_data::SamplerData;
use glam::{DVec3, Vec2, Vec3};

/// What Kajiya's trees hold per sample: its position, radiance and set.
pub const BYTES_PER_SAMPLE: u64 = size_of::<Sample>() as u64;

#[derive(Clone, Copy, Debug)]
struct Sample {
    position: Vec2,
    value: Vec3,
    /// Of even index: the decisions see it, the estimate does not.
    decides: bool,
}

#[derive(Clone, Debug)]
struct Leaf {
    lo: [u32; 2],
    hi: [u32; 2],
    samples: Vec<Sample>,
}

impl Leaf {
    fn volume(&self) -> f64 {
        Region { pixel: 0, lo: self.lo, hi: self.hi }.area()
    }

    fn set(&self, decides: bool) -> impl Iterator<Item = &Sample> + Clone {
        self.samples.iter().filter(move |s| s.decides == decides)
    }

    /// The leaf's share of the pixel estimate's variance, from its deciding samples, with the
    /// pixel's variance `prior` in proportion to the volume; infinite below two samples.
    fn error(&self, prior: f64) -> f64 {
        let (_, variance, n) = luminance_statistics(self.set(true));
        let v = self.volume();
        if n < 2 { f64::INFINITY } else { v * v * (variance + v * prior) / n as f64 }
    }

    /// Pairs of samples (one of each set) the leaf still needs: two deciding, one estimating.
    fn pairs_short(&self) -> u32 {
        let count = |decides| self.set(decides).count() as u32;
        2u32.saturating_sub(count(true)).max(1u32.saturating_sub(count(false)))
    }

    /// Split at the middle of the longer side (x on a tie); none once a side is one unit.
    fn split(&self) -> Option<(Leaf, Leaf)> {
        let size = [self.hi[0] - self.lo[0], self.hi[1] - self.lo[1]];
        let axis = (size[1] > size[0]) as usize;
        if size[axis] < 2 {
            return None;
        }
        let middle = self.lo[axis] + size[axis] / 2;
        let (mut low, mut high) = (Leaf { hi: self.hi, ..self.clone() }, Leaf { lo: self.lo, ..self.clone() });
        low.hi[axis] = middle;
        high.lo[axis] = middle;
        let boundary = middle as f32 / REGION_UNITS as f32;
        (low.samples, high.samples) = self.samples.iter().partition(|s| s.position[axis] < boundary);
        Some((low, high))
    }
}

/// Mean, sample variance and count of the samples' luminance.
fn luminance_statistics<'a>(samples: impl Iterator<Item = &'a Sample> + Clone) -> (f64, f64, u32) {
    let n = samples.clone().count();
    let mean = samples.clone().map(|s| luminance(s.value) as f64).sum::<f64>() / n.max(1) as f64;
    let variance = if n > 1 { samples.map(|s| (luminance(s.value) as f64 - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
    (mean, variance, n as u32)
}

#[derive(Clone, Debug, Default)]
struct PixelTree {
    leaves: Vec<Leaf>,
    /// Sample indices used (kept and dropped): always even between rounds.
    taken: u32,
    dropped: u32,
    stopped: bool,
    converged: bool,
}

impl PixelTree {
    fn all(&self, decides: bool) -> impl Iterator<Item = &Sample> + Clone {
        self.leaves.iter().flat_map(|l| &l.samples).filter(move |s| s.decides == decides)
    }
}

pub struct Kajiya {
    settings: AdaptiveSettings,
    max_spp: u32,
    pixels: Vec<PixelTree>,
    /// The pixel, leaf, position and set of each sample last listed.
    requested: Vec<(u32, usize, Vec2, bool)>,
    intervals: IntervalTable,
    started: bool,
}

impl Kajiya {
    pub fn new(width: u32, height: u32, settings: AdaptiveSettings, max_spp: u32) -> Kajiya {
        let root = Leaf { lo: [0, 0], hi: [REGION_UNITS; 2], samples: Vec::new() };
        let pixels = vec![PixelTree { leaves: vec![root], ..Default::default() }; (width * height) as usize];
        Kajiya { settings, max_spp, pixels, requested: Vec::new(), intervals: IntervalTable::new(settings.confidence), started: false }
    }

    /// The next round's samples, in pairs: the first `min_spp` of every pixel, then for each
    /// pixel still sampled, a quarter more than it holds (at least four) placed by splitting.
    pub fn next_samples(&mut self, sampler: &SamplerData, seed: u32) -> Vec<ListedSample> {
        let mut requests: Vec<(u32, usize, u32)> = Vec::new();
        for pixel in 0..self.pixels.len() {
            let first_round = !self.started;
            if !first_round && !self.pixels[pixel].stopped {
                self.judge(pixel);
            }
            let tree = &mut self.pixels[pixel];
            // Whole pairs only.
            let left = (self.max_spp - tree.taken) & !1;
            if tree.stopped || left == 0 {
                tree.stopped = true;
                continue;
            }
            if first_round {
                requests.push((pixel as u32, 0, self.settings.min_spp.next_multiple_of(2).min(left)));
            } else {
                let budget = (tree.taken / 4).max(4).next_multiple_of(2).min(left);
                let prior = luminance_statistics(tree.all(true)).1;
                plan_round(tree, budget, prior, |leaf, count| requests.push((pixel as u32, leaf, count)));
            }
        }
        self.started = true;
        self.requested.clear();
        let mut samples = Vec::new();
        for (pixel, leaf, count) in requests {
            let tree = &mut self.pixels[pixel as usize];
            for _ in 0..count {
                let l = &tree.leaves[leaf];
                let sample = ListedSample::new(pixel, tree.taken, l.lo, l.hi);
                let (lo, hi) = sample.region();
                let u = Vec2::from(sample_2d(sampler, SampleKey { pixel, index: tree.taken, seed }, DIM_PIXEL));
                self.requested.push((pixel, leaf, lo + u * (hi - lo), tree.taken % 2 == 0));
                samples.push(sample);
                tree.taken += 1;
            }
        }
        samples
    }

    /// Stops a pixel at its cap, or once the confidence interval of its deciding samples' plain
    /// mean is within the target (with the chi-squared guard).
    fn judge(&mut self, pixel: usize) {
        let s = self.settings;
        let tree = &self.pixels[pixel];
        if tree.taken >= self.max_spp {
            self.pixels[pixel].stopped = true;
            return;
        }
        let (mean, variance, n) = luminance_statistics(tree.all(true));
        let Some(factors) = self.intervals.get(n) else { return };
        let half_width = factors.t * factors.sigma_upper * (variance / n as f64).sqrt();
        if 2 * n >= s.min_spp && half_width <= (s.target_error * mean.abs()).max(s.error_floor) {
            let tree = &mut self.pixels[pixel];
            (tree.stopped, tree.converged) = (true, true);
        }
    }

    /// Takes the radiance of the samples `next_samples` listed, in its order.
    pub fn absorb(&mut self, values: &[Vec3]) {
        assert_eq!(values.len(), self.requested.len());
        for (&(pixel, leaf, position, decides), &value) in self.requested.iter().zip(values) {
            let tree = &mut self.pixels[pixel as usize];
            if is_accumulable(value) {
                tree.leaves[leaf].samples.push(Sample { position, value, decides });
            } else {
                tree.dropped += 1;
            }
        }
    }

    pub fn film(&self) -> Vec<FilmPixel> {
        self.pixels
            .iter()
            .map(|tree| {
                let (mean, variance, luminance_variance, n) = estimate(tree);
                pixel_estimate_film(mean, variance, luminance_variance, n, tree.dropped)
            })
            .collect()
    }

    pub fn regions(&self) -> Vec<Region> {
        let mut out = Vec::new();
        for (pixel, tree) in self.pixels.iter().enumerate() {
            out.extend(tree.leaves.iter().map(|l| Region { pixel: pixel as u32, lo: l.lo, hi: l.hi }));
        }
        out
    }

    pub fn converged(&self) -> usize {
        self.pixels.iter().filter(|t| t.converged).count()
    }
}

/// A pixel's stratified estimate from its estimating samples, the plain variance of their mean
/// (per channel and of the luminance: conservative, see above), and the samples it took. A leaf
/// without an estimating sample (all dropped: NaN, infinite) counts at their plain mean.
fn estimate(tree: &PixelTree) -> (DVec3, DVec3, f64, u32) {
    let values = || tree.all(false).map(|s| s.value.as_dvec3());
    let n = values().count();
    let plain_mean = values().sum::<DVec3>() / n.max(1) as f64;
    let mut mean = DVec3::ZERO;
    for leaf in &tree.leaves {
        let (sum, count) = leaf.set(false).fold((DVec3::ZERO, 0), |(sum, count), s| (sum + s.value.as_dvec3(), count + 1));
        mean += leaf.volume() * if count == 0 { plain_mean } else { sum / count as f64 };
    }
    let variance = if n > 1 { values().map(|x| (x - plain_mean) * (x - plain_mean)).sum::<DVec3>() / ((n - 1) * n) as f64 } else { DVec3::ZERO };
    let luminance_variance = luminance_statistics(tree.all(false)).1 / n.max(1) as f64;
    let taken = tree.leaves.iter().map(|l| l.samples.len() as u32).sum();
    (mean, variance, luminance_variance, taken)
}

/// One pixel's round: leaves short of samples are topped up, then the leaf of largest error is
/// split (its halves topped up) until `budget` new samples are placed, in pairs. `place(leaf,
/// count)` asks for samples; a leaf given some is not split again this round.
fn plan_round(tree: &mut PixelTree, budget: u32, prior: f64, mut place: impl FnMut(usize, u32)) {
    let mut spent = 0;
    let mut busy = vec![false; tree.leaves.len()];
    let mut give = |leaf: usize, pairs: u32, busy: &mut Vec<bool>, spent: &mut u32| {
        let count = (2 * pairs).min(budget - *spent);
        if count > 0 {
            place(leaf, count);
            busy[leaf] = true;
            *spent += count;
        }
    };
    for leaf in 0..tree.leaves.len() {
        give(leaf, tree.leaves[leaf].pairs_short(), &mut busy, &mut spent);
    }
    // Each split without new samples leaves halves of fewer samples: bounded, but guarded.
    for _ in 0..4 * budget + 64 {
        if spent >= budget {
            break;
        }
        let candidates = (0..tree.leaves.len()).filter(|&j| !busy[j]);
        let Some(worst) = candidates.max_by(|&a, &b| tree.leaves[a].error(prior).total_cmp(&tree.leaves[b].error(prior))) else { break };
        match tree.leaves[worst].split() {
            Some((low, high)) => {
                // A half short of samples at the end would be poorly known: split only where
                // both can be filled, else the rest of the budget goes to the leaf as it is.
                if 2 * (low.pairs_short() + high.pairs_short()) > budget - spent {
                    give(worst, budget, &mut busy, &mut spent);
                    break;
                }
                tree.leaves[worst] = low;
                tree.leaves.push(high);
                busy.push(false);
                let last = tree.leaves.len() - 1;
                give(worst, tree.leaves[worst].pairs_short(), &mut busy, &mut spent);
                give(last, tree.leaves[last].pairs_short(), &mut busy, &mut spent);
            }
            // As small as a leaf gets: more samples instead.
            None => give(worst, 1, &mut busy, &mut spent),
        }
    }
}
