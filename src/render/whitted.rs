//! Whitted's (1980) adaptive recursion: sample the corners of every pixel (shared with its
//! neighbours); where the corners of a square differ by more than a threshold, split it into four
//! and sample the new corners, down to a maximum depth. A pixel is the area-weighted average of
//! its squares, each the mean of its four corners. The positions are fixed, so the scheme is
//! deterministic in the pixel position and biased: a feature that falls between the corners is
//! never seen.
//!
//! Corners lie on a lattice of 1/2^depth of a pixel, evaluated once each (a hash map of what is
//! known); a corner is estimated from `samples_per_point` paths through that exact point, its
//! other dimensions (lens, time, lights, bounces) sampled as usual. Two corners differ where their
//! contrast (max - min) / (max + min) exceeds the threshold of any channel (Mitchell's measure, so
//! the thresholds are the contrast mode's).

use super::region::{Region, pixel_estimate_film};
use crate::cpu::film::is_accumulable;
use crate::device_data::layouts::{FilmPixel, ListedSample, REGION_UNITS};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;

/// The deepest split: the lattice must stay within a ListedSample's region units.
pub const MAX_SPLIT_DEPTH: u32 = 8;

/// A square of the recursion: its lower corner and side on the lattice, and its depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Square {
    pub pixel: u32,
    pub corner: [u32; 2],
    pub side: u32,
    pub depth: u32,
}

impl Square {
    fn corners(&self) -> [[u32; 2]; 4] {
        let ([x, y], s) = (self.corner, self.side);
        [[x, y], [x + s, y], [x, y + s], [x + s, y + s]]
    }

    fn split(&self) -> [Square; 4] {
        let ([x, y], s) = (self.corner, self.side / 2);
        [[x, y], [x + s, y], [x, y + s], [x + s, y + s]].map(|corner| Square { corner, side: s, depth: self.depth + 1, ..*self })
    }
}

/// What a corner's paths found.
#[derive(Clone, Copy, Debug, Default)]
struct Point {
    mean: DVec3,
    /// The variance of `mean` per channel, and of its luminance.
    variance: DVec3,
    luminance_variance: f64,
    samples: u32,
    dropped: u32,
}

pub struct Whitted {
    width: u32,
    height: u32,
    depth: u32,
    samples_per_point: u32,
    thresholds: [f64; 3],
    points: HashMap<[u32; 2], Point>,
    /// Squares whose corners are known, still to be tested.
    pending: Vec<Square>,
    leaves: Vec<Square>,
    /// The corners the last samples were for, `samples_per_point` samples each.
    requested: Vec<[u32; 2]>,
    started: bool,
    /// Why the recursion stopped short of its depth: a round the host's memory could not hold.
    pub stopped_short: Option<String>,
}

impl Whitted {
    pub fn new(width: u32, height: u32, depth: u32, samples_per_point: u32, thresholds: [f64; 3]) -> Whitted {
        assert!(depth <= MAX_SPLIT_DEPTH && samples_per_point > 0);
        let side = 1 << depth;
        let pending = (0..width * height).map(|pixel| Square { pixel, corner: [pixel % width * side, pixel / width * side], side, depth: 0 }).collect();
        Whitted { width, height, depth, samples_per_point, thresholds, points: HashMap::new(), pending, leaves: Vec::new(), requested: Vec::new(), started: false, stopped_short: None }
    }

    /// Tests the squares whose corners came back, splits those that fail, and lists the samples
    /// of the corners not yet known, each once; empty when the recursion is over. A round past
    /// the first whose corners need more than `memory_left` bytes (`host_memory`) is not taken:
    /// the squares so far are the leaves, and `stopped_short` says why.
    pub fn next_samples(&mut self, memory_left: Option<u64>) -> Vec<ListedSample> {
        let first_round = !self.started;
        // The squares split last: the leaves, if their children's round is not taken.
        let mut split = Vec::new();
        loop {
            if self.started {
                let mut children = Vec::new();
                split.clear();
                for square in std::mem::take(&mut self.pending) {
                    if square.depth < self.depth && self.differs(&square) {
                        children.extend(square.split());
                        split.push(square);
                    } else {
                        self.leaves.push(square);
                    }
                }
                self.pending = children;
            }
            self.started = true;
            let mut seen = std::collections::HashSet::new();
            self.requested = self.pending.iter().flat_map(|s| s.corners()).filter(|c| !self.points.contains_key(c) && seen.insert(*c)).collect();
            if !self.requested.is_empty() || self.pending.is_empty() {
                break;
            }
        }
        let needed = crate::render::host_memory::whitted_round_bytes(self.requested.len() as u64, self.samples_per_point);
        if let Some(left) = memory_left.filter(|&left| !first_round && needed > left) {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            self.stopped_short = Some(format!(
                "the whitted mode stopped splitting at depth {} of {}: its next {} corners need about {:.1} GiB of host memory, and {:.1} GiB is left; the image holds the squares so far (lower --split-depth, --min-spp or the image size)",
                split.first().map_or(0, |s| s.depth),
                self.depth,
                self.requested.len(),
                gib(needed),
                gib(left)
            ));
            self.leaves.append(&mut split);
            self.pending.clear();
            self.requested.clear();
        }
        self.requested.iter().flat_map(|&corner| (0..self.samples_per_point).map(move |k| (corner, k))).map(|(corner, k)| self.sample(corner, k)).collect()
    }

    /// Sample k of a corner: from the pixel the corner is the lower corner of (or the last pixel
    /// of the row or column), its indices the corner's place among that pixel's.
    fn sample(&self, corner: [u32; 2], k: u32) -> ListedSample {
        let side = 1u32 << self.depth;
        let (px, py) = ((corner[0] / side).min(self.width - 1), (corner[1] / side).min(self.height - 1));
        let offset = [corner[0] - px * side, corner[1] - py * side];
        let local = offset[0] + (side + 1) * offset[1];
        let at = offset.map(|o| o * (REGION_UNITS / side));
        ListedSample::new(py * self.width + px, local * self.samples_per_point + k, at, at)
    }

    /// Takes the radiance of the samples `next_samples` listed, in its order.
    pub fn absorb(&mut self, values: &[Vec3]) {
        let k = self.samples_per_point as usize;
        assert_eq!(values.len(), self.requested.len() * k);
        for (corner, paths) in self.requested.iter().zip(values.chunks(k)) {
            let mut point = Point::default();
            let (mut m2, mut luminance_m2, mut luminance_mean) = (DVec3::ZERO, 0.0, 0.0);
            for x in paths {
                if !is_accumulable(*x) {
                    point.dropped += 1;
                    continue;
                }
                // Welford, in f64.
                point.samples += 1;
                let (x, y) = (x.as_dvec3(), crate::cpu::color::luminance(*x) as f64);
                let n = point.samples as f64;
                let delta = x - point.mean;
                point.mean += delta / n;
                m2 += delta * (x - point.mean);
                let delta_y = y - luminance_mean;
                luminance_mean += delta_y / n;
                luminance_m2 += delta_y * (y - luminance_mean);
            }
            if point.samples > 1 {
                let n = point.samples as f64;
                point.variance = m2 / (n - 1.0) / n;
                point.luminance_variance = luminance_m2 / (n - 1.0) / n;
            }
            self.points.insert(*corner, point);
        }
    }

    /// Whether the corners' contrast exceeds a channel's threshold.
    fn differs(&self, square: &Square) -> bool {
        let values = square.corners().map(|c| self.points[&c].mean);
        (0..3).any(|c| {
            let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v[c]), hi.max(v[c])));
            hi + lo > 0.0 && (hi - lo) / (hi + lo) > self.thresholds[c]
        })
    }

    /// The squares so far (split ones replaced by their children), in pixel regions.
    pub fn regions(&self) -> Vec<Region> {
        let unit = REGION_UNITS >> self.depth;
        let side = 1u32 << self.depth;
        self.leaves
            .iter()
            .chain(&self.pending)
            .map(|s| {
                let lo = [s.corner[0] % side, s.corner[1] % side].map(|o| o * unit);
                Region { pixel: s.pixel, lo, hi: [lo[0] + s.side * unit, lo[1] + s.side * unit] }
            })
            .collect()
    }

    /// How many corners have been evaluated (each once).
    pub fn evaluated_points(&self) -> usize {
        self.points.len()
    }

    /// The image: each pixel the area-weighted mean of its squares' corner means, its variance
    /// that of the corners' means (given the positions: the bias is not in it), its sample count
    /// the paths of its distinct corners.
    pub fn film(&self) -> Vec<FilmPixel> {
        // The squares pixel by pixel (each list is in pixel order level by level), a pixel's
        // distinct corners gathered in a short list of its own.
        let mut squares: Vec<&Square> = self.leaves.iter().chain(&self.pending).collect();
        squares.par_sort_by_key(|s| s.pixel);
        let pixel_side = (1u64 << self.depth) as f64;
        let film: Vec<FilmPixel> = squares
            .par_chunk_by(|a, b| a.pixel == b.pixel)
            .map(|squares| {
                let mut corners: Vec<([u32; 2], f64)> = Vec::with_capacity(4 * squares.len());
                for square in squares {
                    let w = (square.side as f64 / pixel_side).powi(2) / 4.0;
                    for corner in square.corners() {
                        match corners.iter_mut().find(|(c, _)| *c == corner) {
                            Some((_, weight)) => *weight += w,
                            None => corners.push((corner, w)),
                        }
                    }
                }
                let (mut mean, mut variance, mut luminance_variance, mut samples, mut dropped) = (DVec3::ZERO, DVec3::ZERO, 0.0, 0, 0);
                for (corner, w) in &corners {
                    let Some(p) = self.points.get(corner) else { continue };
                    mean += *w * p.mean;
                    variance += w * w * p.variance;
                    luminance_variance += w * w * p.luminance_variance;
                    samples += p.samples;
                    dropped += p.dropped;
                }
                pixel_estimate_film(mean, variance, luminance_variance, samples, dropped)
            })
            .collect();
        assert_eq!(film.len(), (self.width * self.height) as usize, "every pixel has its squares");
        film
    }
}
