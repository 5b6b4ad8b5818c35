//! Kajiya's (1986) adaptive hierarchical sampling, in the pixel's square: a k-d tree per pixel
//! whose leaves are strata. The pixel starts as one leaf of `min_spp` samples. Each round places
//! a quarter more samples, a pair at a time, with the leaf of the largest share of the estimate's
//! variance, V^2 sigma^2 / n (volume V, the variance sigma^2 of one sample there, n estimating
//! samples): that leaf is split at the middle of its longer side where it holds SPLIT_AT
//! estimating samples (its samples go to the halves, each topped up to two deciding and one
//! estimating sample), and otherwise takes the pair. sigma^2 is the leaf's sample variance shrunk
//! toward the pixel's with the weight of PRIOR_SAMPLES samples: a few samples that agree on a
//! leaf an edge crosses, or that all missed a firefly, say little. The pixel is the stratified
//! estimate sum_j V_j mean_j.
//!
//! Two sets of samples. Choices that follow the samples they then weight bias the estimate
//! (Kirk and Arvo 1991), and with a path tracer's heavy tails badly: a bright sample gets its
//! leaf split and its weight halved (the Cornell box came out 8% dark). So samples come in pairs:
//! those of even index decide where samples go, and those of odd index, which no such choice saw,
//! make the estimate. Given the tree each sits uniformly in its leaf, so each leaf's mean is
//! unbiased, and so is the pixel.
//!
//! A pixel stops at its cap, or once the confidence interval of the estimate (its variance s^2
//! from all the pixel's samples over the estimating ones) is within the target, with its eight
//! neighbours, as the confidence mode judges and dilates (`adaptive`); with `unbiased` from the
//! deciding samples alone, which no estimate then depends on. The film's variance (and the error
//! layer) is that plain s^2 / n: the leaves' sum V_j^2 s_j^2 / n_j, from a few samples a leaf,
//! falls far below the truth where the leaves are many; the plain one is conservative where
//! stratification helps.

use super::adaptive::AdaptiveSettings;
use super::confidence::{IntervalFactors, IntervalTable};
use rayon::prelude::*;
use super::region::{Region, area, pixel_estimate_film};
use crate::cpu::color::luminance;
use crate::cpu::film::is_accumulable;
use crate::cpu::sampler::{DIM_PIXEL, SampleKey, sample_2d};
use crate::device_data::layouts::{FilmPixel, ListedSample, REGION_UNITS};
use crate::device_data::sampler_data::SamplerData;
use glam::{DVec3, Vec2, Vec3};

/// The weight of the pixel's variance in each leaf's (`Leaf::variance`), in samples.
const PRIOR_SAMPLES: f64 = 2.0;
/// A leaf splits once it holds this many estimating samples (and as many deciding ones).
const SPLIT_AT: usize = 4;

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
        area(self.lo, self.hi)
    }

    fn set(&self, decides: bool) -> impl Iterator<Item = &Sample> + Clone {
        self.samples.iter().filter(move |s| s.decides == decides)
    }

    /// The variance of a sample in the leaf, from its deciding samples shrunk toward the
    /// pixel's `prior` with the weight of PRIOR_SAMPLES samples: a few samples that agree on a
    /// leaf an edge crosses, or that miss a firefly, say little.
    fn variance(&self, prior: f64) -> f64 {
        let (_, variance, n) = luminance_statistics(self.set(true));
        let squares = variance * n.saturating_sub(1) as f64;
        (squares + PRIOR_SAMPLES * prior) / (n.saturating_sub(1) as f64 + PRIOR_SAMPLES)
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
        let boundary = middle as f32 / REGION_UNITS as f32;
        let (low_samples, high_samples) = self.samples.iter().partition(|s| s.position[axis] < boundary);
        let (mut low_hi, mut high_lo) = (self.hi, self.lo);
        (low_hi[axis], high_lo[axis]) = (middle, middle);
        Some((Leaf { lo: self.lo, hi: low_hi, samples: low_samples }, Leaf { lo: high_lo, hi: self.hi, samples: high_samples }))
    }
}

/// A leaf's share of the variance, ordered for the round's queue.
#[derive(Clone, Copy, PartialEq)]
struct Share(f64);

impl Eq for Share {}

impl PartialOrd for Share {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Share {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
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
    /// Whether it met the target at the last judgement (final once it stops: it takes no more
    /// samples).
    meets: bool,
}

impl PixelTree {
    fn all(&self, decides: bool) -> impl Iterator<Item = &Sample> + Clone {
        self.leaves.iter().flat_map(|l| &l.samples).filter(move |s| s.decides == decides)
    }
}

/// A listed sample's pixel, leaf, position in the pixel, and set (deciding or not).
type Requested = (u32, usize, Vec2, bool);

pub struct Kajiya {
    width: usize,
    height: usize,
    settings: AdaptiveSettings,
    max_spp: u32,
    pixels: Vec<PixelTree>,
    /// Each sample last listed.
    requested: Vec<Requested>,
    intervals: IntervalTable,
    started: bool,
}

impl Kajiya {
    pub fn new(width: u32, height: u32, settings: AdaptiveSettings, max_spp: u32) -> Kajiya {
        let root = Leaf { lo: [0, 0], hi: [REGION_UNITS; 2], samples: Vec::new() };
        let pixels = vec![PixelTree { leaves: vec![root], ..Default::default() }; (width * height) as usize];
        Kajiya { width: width as usize, height: height as usize, settings, max_spp, pixels, requested: Vec::new(), intervals: IntervalTable::new(settings.confidence), started: false }
    }

    /// The next round's samples, in pairs: the first `min_spp` of every pixel, then for each
    /// pixel still sampled, a quarter more than it holds (at least four) placed by splitting.
    pub fn next_samples(&mut self, sampler: &SamplerData, seed: u32) -> Vec<ListedSample> {
        let first_round = !self.started;
        if !first_round {
            self.judge();
        }
        self.started = true;
        let first = self.settings.min_spp.next_multiple_of(2);
        let max_spp = self.max_spp;
        // Pixel by pixel, in parallel: each plans its round and lists its samples.
        let planned: Vec<(Vec<ListedSample>, Vec<Requested>)> = self
            .pixels
            .par_iter_mut()
            .enumerate()
            .map(|(pixel, tree)| {
                // Whole pairs only.
                let left = (max_spp - tree.taken) & !1;
                let mut requests: Vec<(usize, u32)> = Vec::new();
                if tree.stopped || left == 0 {
                    tree.stopped = true;
                } else if first_round {
                    requests.push((0, first.min(left)));
                } else {
                    let budget = (tree.taken / 4).max(4).next_multiple_of(2).min(left);
                    let prior = luminance_statistics(tree.all(true)).1;
                    plan_round(tree, budget, prior, |leaf, count| requests.push((leaf, count)));
                }
                let pixel = pixel as u32;
                let (mut samples, mut requested) = (Vec::new(), Vec::new());
                for (leaf, count) in requests {
                    for _ in 0..count {
                        let l = &tree.leaves[leaf];
                        let sample = ListedSample::new(pixel, tree.taken, l.lo, l.hi);
                        let (lo, hi) = sample.region();
                        let u = Vec2::from(sample_2d(sampler, SampleKey { pixel, index: tree.taken, seed }, DIM_PIXEL));
                        requested.push((pixel, leaf, lo + u * (hi - lo), tree.taken % 2 == 0));
                        samples.push(sample);
                        tree.taken += 1;
                    }
                }
                (samples, requested)
            })
            .collect();
        self.requested.clear();
        let mut samples = Vec::new();
        for (s, r) in planned {
            samples.extend(s);
            self.requested.extend(r);
        }
        samples
    }

    /// The most samples a pixel has taken.
    pub fn spp(&self) -> u32 {
        self.pixels.iter().map(|t| t.taken).max().unwrap_or(0)
    }

    /// Stops the pixels at their cap, and those that meet the target with all their eight
    /// neighbours (as the confidence mode dilates: a stopped region cannot hide a pixel whose
    /// first samples all missed a rare bright path beside one that found it).
    fn judge(&mut self) {
        // The interval factors of every count met, then each sampled pixel's test in parallel.
        let sampled = || self.pixels.iter().filter(|t| !t.stopped);
        let counts: std::collections::BTreeSet<u32> = sampled().map(|t| t.leaves.iter().map(|l| l.samples.len() as u32).sum::<u32>()).collect();
        let factors: std::collections::HashMap<u32, Option<IntervalFactors>> = counts.into_iter().flat_map(|n| [n, n / 2, n.div_ceil(2)]).map(|n| (n, self.intervals.get(n))).collect();
        let settings = self.settings;
        self.pixels.par_iter_mut().filter(|t| !t.stopped).for_each(|tree| tree.meets = meets_target(tree, &settings, &factors));
        let meets: Vec<bool> = self.pixels.iter().map(|t| t.meets).collect();
        let (w, h) = (self.width, self.height);
        for (i, tree) in self.pixels.iter_mut().enumerate().filter(|(_, t)| !t.stopped) {
            let (x, y) = (i % w, i / w);
            let settled = (y.saturating_sub(1)..(y + 2).min(h)).all(|ny| (x.saturating_sub(1)..(x + 2).min(w)).all(|nx| meets[ny * w + nx]));
            if tree.taken >= self.max_spp {
                tree.stopped = true;
            } else if settled {
                (tree.stopped, tree.converged) = (true, true);
            }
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

/// Whether the confidence interval of the pixel's estimate (the plain mean of its estimating
/// samples, with the chi-squared guard) is within the target; its variance from all the pixel's
/// samples, as the confidence mode judges, or with `unbiased` from the deciding ones.
fn meets_target(tree: &PixelTree, s: &AdaptiveSettings, factors: &std::collections::HashMap<u32, Option<IntervalFactors>>) -> bool {
    let (mean, variance, n) = if s.unbiased { luminance_statistics(tree.all(true)) } else { luminance_statistics(tree.leaves.iter().flat_map(|l| &l.samples)) };
    let Some(Some(factors)) = factors.get(&n) else { return false };
    let estimating = tree.all(false).count().max(1) as f64;
    let half_width = factors.t * factors.sigma_upper * (variance / estimating).sqrt();
    tree.taken >= s.min_spp && half_width <= (s.target_error * mean.abs()).max(s.error_floor)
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

/// One pixel's round, `budget` new samples in pairs: leaves short of samples are topped up; then,
/// pair by pair, the leaf of the largest share of the estimate's variance, V^2 sigma^2 / n (its
/// estimating samples n, those given this round included), takes the pair, or is split in two
/// where it holds SPLIT_AT estimating samples (its halves topped up). `place(leaf, count)` asks
/// for samples.
fn plan_round(tree: &mut PixelTree, budget: u32, prior: f64, mut place: impl FnMut(usize, u32)) {
    let mut given = vec![0u32; tree.leaves.len()];
    let mut pairs = budget / 2;
    let give = |given: &mut Vec<u32>, pairs: &mut u32, leaf: usize, count: u32| {
        let count = count.min(*pairs);
        given[leaf] += count;
        *pairs -= count;
    };
    for leaf in 0..tree.leaves.len() {
        give(&mut given, &mut pairs, leaf, tree.leaves[leaf].pairs_short());
    }
    // Per leaf: V^2 sigma^2, and the estimating samples it holds.
    let weight = |l: &Leaf| l.volume().powi(2) * l.variance(prior);
    let mut weights: Vec<f64> = tree.leaves.iter().map(weight).collect();
    let mut held: Vec<usize> = tree.leaves.iter().map(|l| l.set(false).count()).collect();
    let share = |weights: &[f64], held: &[usize], given: &[u32], j: usize| weights[j] / (held[j] as f64 + given[j] as f64).max(1.0);
    // The leaves by share, largest first; only the leaf just served (or split) changes.
    let mut queue: std::collections::BinaryHeap<(Share, usize)> = (0..tree.leaves.len()).map(|j| (Share(share(&weights, &held, &given, j)), j)).collect();
    while pairs > 0 {
        let Some((_, worst)) = queue.pop() else { break };
        let ripe = given[worst] == 0 && held[worst] >= SPLIT_AT;
        match tree.leaves[worst].split().filter(|_| ripe) {
            // Both halves must be fillable this round, or the leaf takes the pair as it is.
            Some((low, high)) if low.pairs_short() + high.pairs_short() <= pairs => {
                tree.leaves[worst] = low;
                tree.leaves.push(high);
                let last = tree.leaves.len() - 1;
                given.push(0);
                for j in [worst, last] {
                    let (w, h) = (weight(&tree.leaves[j]), tree.leaves[j].set(false).count());
                    if j == last {
                        weights.push(w);
                        held.push(h);
                    } else {
                        (weights[j], held[j]) = (w, h);
                    }
                    let short = tree.leaves[j].pairs_short();
                    give(&mut given, &mut pairs, j, short);
                    queue.push((Share(share(&weights, &held, &given, j)), j));
                }
            }
            _ => {
                give(&mut given, &mut pairs, worst, 1);
                queue.push((Share(share(&weights, &held, &given, worst)), worst));
            }
        }
    }
    for (leaf, &count) in given.iter().enumerate() {
        if count > 0 {
            place(leaf, 2 * count);
        }
    }
}
