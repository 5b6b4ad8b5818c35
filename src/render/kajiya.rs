//! Kajiya's (1986) adaptive hierarchical sampling, in the pixel's square: a k-d tree per pixel
//! whose leaves are strata. The pixel starts as one leaf of `min_spp` samples; each round splits,
//! at the middle of its longer side, the leaf with the largest share of the estimate's variance,
//! V_j^2 (s_j^2 + V_j s^2) / n_j (volume V_j, luminance variance s_j^2, n_j samples; the
//! pixel's variance s^2 in proportion to the volume is a prior, since two samples that agree on
//! a leaf an edge crosses say nothing), hands its samples to the halves, and places new samples
//! uniformly in any half left with fewer than two. The pixel is the stratified estimate
//! sum_j V_j mean_j.
//!
//! Its variance is not sum_j V_j^2 s_j^2 / n_j: the tree splits the leaves whose samples
//! disagree, so those left hold samples that agree, and the sum falls far below the truth (7
//! times on the edge of tests/cpu/refine.rs). The film's variance (and the error layer) is the
//! plain s^2 / n of all the pixel's samples instead, which stratification only lowers where the
//! allocation follows the volumes: conservative. A pixel stops at its sample cap or by the
//! confidence mode's rule (`adaptive`) on that variance.
//!
//! A sample stays uniform within whichever leaf holds it, so each leaf's mean is unbiased for
//! the tree it ends in; the tree itself follows the samples it weights, which is the small
//! adaptive bias of Kirk and Arvo (1991), measured by the tests.

use super::adaptive::AdaptiveSettings;
use super::confidence::IntervalTable;
use super::refine::{Region, pixel_estimate_film};
use crate::cpu::color::luminance;
use crate::cpu::film::is_accumulable;
use crate::cpu::sampler::{DIM_PIXEL, SampleKey, sample_2d};
use crate::gpu::layouts::{FilmPixel, ListedSample, REGION_UNITS};
use crate::render::sampler_data::SamplerData;
use glam::{DVec3, Vec2, Vec3};

/// What Kajiya's trees hold per sample: its position and radiance.
pub const BYTES_PER_SAMPLE: u64 = size_of::<Sample>() as u64;

#[derive(Clone, Copy, Debug)]
struct Sample {
    position: Vec2,
    value: Vec3,
}

#[derive(Clone, Debug)]
struct Leaf {
    lo: [u32; 2],
    hi: [u32; 2],
    samples: Vec<Sample>,
}

/// A leaf's samples: count, mean, and the sample variance of their luminance.
struct LeafStatistics {
    n: f64,
    mean: DVec3,
    luminance_variance: f64,
}

impl Leaf {
    fn volume(&self) -> f64 {
        Region { pixel: 0, lo: self.lo, hi: self.hi }.area()
    }

    fn statistics(&self) -> LeafStatistics {
        let n = self.samples.len() as f64;
        let mean = self.samples.iter().map(|s| s.value.as_dvec3()).sum::<DVec3>() / n.max(1.0);
        let luminance_mean = self.samples.iter().map(|s| luminance(s.value) as f64).sum::<f64>() / n.max(1.0);
        let mut luminance_variance = 0.0;
        if n > 1.0 {
            luminance_variance = self.samples.iter().map(|s| (luminance(s.value) as f64 - luminance_mean).powi(2)).sum::<f64>() / (n - 1.0);
        }
        LeafStatistics { n, mean, luminance_variance }
    }

    /// The leaf's share of the pixel estimate's variance, with the pixel's variance `prior` in
    /// proportion to the volume; infinite below two samples.
    fn error(&self, prior: f64) -> f64 {
        let s = self.statistics();
        let v = self.volume();
        if s.n < 2.0 { f64::INFINITY } else { v * v * (s.luminance_variance + v * prior) / s.n }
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

#[derive(Clone, Debug, Default)]
struct PixelTree {
    leaves: Vec<Leaf>,
    /// Sample indices used (kept and dropped).
    taken: u32,
    dropped: u32,
    stopped: bool,
    converged: bool,
}

pub struct Kajiya {
    settings: AdaptiveSettings,
    max_spp: u32,
    pixels: Vec<PixelTree>,
    /// The pixel, leaf and position of each sample last listed.
    requested: Vec<(u32, usize, Vec2)>,
    intervals: IntervalTable,
    started: bool,
}

impl Kajiya {
    pub fn new(width: u32, height: u32, settings: AdaptiveSettings, max_spp: u32) -> Kajiya {
        let root = Leaf { lo: [0, 0], hi: [REGION_UNITS; 2], samples: Vec::new() };
        let pixels = vec![PixelTree { leaves: vec![root], ..Default::default() }; (width * height) as usize];
        Kajiya { settings, max_spp, pixels, requested: Vec::new(), intervals: IntervalTable::new(settings.confidence), started: false }
    }

    /// The next round's samples: the first `min_spp` of every pixel, then for each pixel still
    /// sampled, a quarter more than it holds (at least four) placed by splitting.
    pub fn next_samples(&mut self, sampler: &SamplerData, seed: u32) -> Vec<ListedSample> {
        let mut requests: Vec<(u32, usize, u32)> = Vec::new();
        for pixel in 0..self.pixels.len() {
            let first_round = !self.started;
            if !first_round && !self.pixels[pixel].stopped {
                self.judge(pixel);
            }
            let tree = &mut self.pixels[pixel];
            if tree.stopped {
                continue;
            }
            let left = self.max_spp - tree.taken;
            if first_round {
                requests.push((pixel as u32, 0, self.settings.min_spp.min(left)));
            } else {
                let budget = (tree.taken / 4).max(4).min(left);
                let prior = plain_luminance(tree).1;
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
                self.requested.push((pixel, leaf, lo + u * (hi - lo)));
                samples.push(sample);
                tree.taken += 1;
            }
        }
        samples
    }

    /// Stops a pixel at its cap, or once the confidence interval of its samples' plain mean is
    /// within the target (with the chi-squared guard).
    fn judge(&mut self, pixel: usize) {
        let s = self.settings;
        let tree = &self.pixels[pixel];
        if tree.taken >= self.max_spp {
            self.pixels[pixel].stopped = true;
            return;
        }
        let (mean, variance, n) = plain_luminance(tree);
        let Some(factors) = self.intervals.get(n) else { return };
        let half_width = factors.t * factors.sigma_upper * (variance / n as f64).sqrt();
        if n >= s.min_spp && half_width <= (s.target_error * mean.abs()).max(s.error_floor) {
            let tree = &mut self.pixels[pixel];
            (tree.stopped, tree.converged) = (true, true);
        }
    }

    /// Takes the radiance of the samples `next_samples` listed, in its order.
    pub fn absorb(&mut self, values: &[Vec3]) {
        assert_eq!(values.len(), self.requested.len());
        for (&(pixel, leaf, position), &value) in self.requested.iter().zip(values) {
            let tree = &mut self.pixels[pixel as usize];
            if is_accumulable(value) {
                tree.leaves[leaf].samples.push(Sample { position, value });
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

/// The luminance of all a pixel's samples, as if unstratified: mean, sample variance, count.
fn plain_luminance(tree: &PixelTree) -> (f64, f64, u32) {
    let values = || tree.leaves.iter().flat_map(|l| &l.samples).map(|s| luminance(s.value) as f64);
    let n = values().count();
    let mean = values().sum::<f64>() / n.max(1) as f64;
    let variance = if n > 1 { values().map(|y| (y - mean).powi(2)).sum::<f64>() / (n - 1) as f64 } else { 0.0 };
    (mean, variance, n as u32)
}

/// A pixel's stratified estimate, the plain variance of its mean (per channel and of the
/// luminance: conservative, see above) and its sample count.
fn estimate(tree: &PixelTree) -> (DVec3, DVec3, f64, u32) {
    let mut mean = DVec3::ZERO;
    for leaf in &tree.leaves {
        mean += leaf.volume() * leaf.statistics().mean;
    }
    let samples = || tree.leaves.iter().flat_map(|l| &l.samples).map(|s| s.value.as_dvec3());
    let n = samples().count();
    let plain_mean = samples().sum::<DVec3>() / n.max(1) as f64;
    let variance = if n > 1 { samples().map(|x| (x - plain_mean) * (x - plain_mean)).sum::<DVec3>() / ((n - 1) * n) as f64 } else { DVec3::ZERO };
    let luminance_variance = plain_luminance(tree).1 / n.max(1) as f64;
    (mean, variance, luminance_variance, n as u32)
}

/// One pixel's round: leaves short of two samples are topped up, then the leaf of largest
/// error is split (its halves topped up) until `budget` new samples are placed. `place(leaf,
/// count)` asks for samples; a leaf given some is not split again this round.
fn plan_round(tree: &mut PixelTree, budget: u32, prior: f64, mut place: impl FnMut(usize, u32)) {
    let mut spent = 0;
    let mut busy = vec![false; tree.leaves.len()];
    let mut give = |leaf: usize, count: u32, busy: &mut Vec<bool>, spent: &mut u32| {
        let count = count.min(budget - *spent);
        if count > 0 {
            place(leaf, count);
            busy[leaf] = true;
            *spent += count;
        }
    };
    let short = |tree: &PixelTree, leaf: usize| 2u32.saturating_sub(tree.leaves[leaf].samples.len() as u32);
    for leaf in 0..tree.leaves.len() {
        give(leaf, short(tree, leaf), &mut busy, &mut spent);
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
                tree.leaves[worst] = low;
                tree.leaves.push(high);
                busy.push(false);
                let last = tree.leaves.len() - 1;
                give(worst, short(tree, worst), &mut busy, &mut spent);
                give(last, short(tree, last), &mut busy, &mut spent);
            }
            // As small as a leaf gets: more samples instead.
            None => give(worst, 2, &mut busy, &mut spent),
        }
    }
}
