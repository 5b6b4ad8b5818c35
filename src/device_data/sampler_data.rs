//! Host side of the samplers: which one a render uses, its parameters, and the tileable
//! Poisson-disk pattern it uploads once. The sampling code itself is `shaders/lib/sampler.wgsl`
//! and its twin `cpu::sampler`.

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;

crate::choices! {
    /// The sampler names on the command line, in the settings file, and in `SAMPLER`
    /// (`shaders/lib/sampler.wgsl`).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum SamplerKind {
        /// Uniform random numbers (the baseline).
        #[default]
        Independent = "independent",
        /// Jittered: one sample per stratum, strata permuted independently per dimension.
        Stratified = "stratified",
        /// Poisson-disk (blue noise) points from a tileable pattern, shifted per pixel.
        Poisson = "poisson",
        /// Owen-scrambled Sobol' (Burley 2020), progressive.
        Sobol = "sobol",
    }
}

impl SamplerKind {
    /// The `SAMPLER` override constant's value.
    pub fn code(self) -> u32 {
        match self {
            SamplerKind::Independent => 0,
            SamplerKind::Stratified => 1,
            SamplerKind::Poisson => 2,
            SamplerKind::Sobol => 3,
        }
    }
}

/// The Poisson pattern fits a 64 KiB uniform buffer: 2048 vec4s of two points each.
pub const MAX_POISSON_POINTS: usize = 4096;

/// Everything the sampler functions read besides the sample key.
#[derive(Clone, Debug, PartialEq)]
pub struct SamplerData {
    pub kind: SamplerKind,
    /// Stratified: strata per 1D dimension (`STRATA`); 2D pairs use floor(sqrt(strata))^2.
    pub strata: u32,
    /// Poisson: the tileable pattern in [0, 1)^2 and its minimum toroidal distance.
    pub pattern: Vec<[f32; 2]>,
    pub min_distance: f32,
    /// Poisson in two levels (Mitchell 1987): the pattern's first points are a sparser
    /// Poisson-disk set of their own, which a pixel's first samples take, the rest fill it in
    /// (`POISSON_FIRST_LEVEL`; 0: one level). Their minimum distance.
    pub first_level: u32,
    pub first_level_distance: f32,
}

impl Default for SamplerData {
    fn default() -> Self {
        SamplerData { kind: SamplerKind::Independent, strata: 1, pattern: vec![[0.5, 0.5]], min_distance: 0.0, first_level: 0, first_level_distance: 0.0 }
    }
}

impl SamplerData {
    /// The sampler for a render of `spp` samples per pixel, and a note on what was done where
    /// the request does not fit the sampler exactly.
    pub fn new(kind: SamplerKind, spp: u32, seed: u32) -> (SamplerData, Option<String>) {
        let spp = spp.max(1);
        match kind {
            SamplerKind::Independent | SamplerKind::Sobol => (SamplerData { kind, ..Default::default() }, None),
            SamplerKind::Stratified => {
                let strata = spp.min(1 << 24);
                let n = (strata as f64).sqrt().floor() as u32;
                let note = (n * n != strata).then(|| {
                    format!(
                        "stratified: {spp} spp is not a square; 2D dimensions use {n}x{n} = {} strata and \
                         independent samples for the other {} samples of each pixel (1D dimensions use {strata} strata)",
                        n * n,
                        strata - n * n
                    )
                });
                let note = if spp > strata { Some(format!("stratified: strata stop at {strata}; later samples are independent")) } else { note };
                (SamplerData { kind, strata, ..Default::default() }, note)
            }
            SamplerKind::Poisson => {
                let target = (spp as usize).clamp(1, MAX_POISSON_POINTS);
                let (pattern, min_distance) = poisson_disk_pattern(target, seed);
                let mut note = format!(
                    "poisson: a tileable pattern of {} points with minimum distance {min_distance:.4} (toroidal)",
                    pattern.len()
                );
                if spp as usize > pattern.len() {
                    note.push_str(&format!("; {spp} spp go round it {} times, each round reshuffled and reshifted", (spp as usize).div_ceil(pattern.len())));
                }
                (SamplerData { kind, strata: 1, pattern, min_distance, ..Default::default() }, Some(note))
            }
        }
    }

    /// Mitchell's (1987) two levels of Poisson-disk samples: a pixel's first `first` samples a
    /// sparse set (its minimum distance for that many points), the next ones filling it in to
    /// `spp` with the smaller distance of that many, without moving the first. What was made, as
    /// a note.
    pub fn two_level_poisson(first: u32, spp: u32, seed: u32) -> (SamplerData, String) {
        let mut rng = Pcg32::seed_from_u64(seed as u64 ^ 0x9e37_79b9_7f4a_7c15);
        let sparse = poisson_disk_fill(&[], (first as usize).clamp(1, MAX_POISSON_POINTS / 4), &mut rng);
        let target = (spp as usize).max(sparse.len() + 1);
        let pattern = poisson_disk_fill(&sparse, target, &mut rng);
        let (min_distance, first_level_distance) = (min_toroidal_distance(&pattern), min_toroidal_distance(&sparse));
        let note = format!(
            "poisson in two levels (Mitchell 1987): each pixel's first {} samples a Poisson-disk set of minimum distance {first_level_distance:.4}, filled in to {} points of minimum distance {min_distance:.4} (toroidal)",
            sparse.len(),
            pattern.len()
        );
        let first_level = sparse.len() as u32;
        (SamplerData { kind: SamplerKind::Poisson, strata: 1, pattern, min_distance, first_level, first_level_distance }, note)
    }

    /// The pattern as the shader's uniform: two points per vec4, padded to 2048 vec4s.
    pub fn pattern_uniform(&self) -> Vec<[f32; 4]> {
        let mut out = vec![[0.0f32; 4]; MAX_POISSON_POINTS / 2];
        for (i, p) in self.pattern.iter().enumerate() {
            out[i / 2][2 * (i % 2)..][..2].copy_from_slice(p);
        }
        out
    }
}

/// Toroidal distance in the unit square.
pub fn toroidal_distance(a: [f32; 2], b: [f32; 2]) -> f32 {
    let d = |x: f32, y: f32| {
        let d = (x - y).abs();
        d.min(1.0 - d)
    };
    d(a[0], b[0]).hypot(d(a[1], b[1]))
}

/// Bridson's algorithm ("Fast Poisson Disk Sampling in Arbitrary Dimensions", 2007) on the torus:
/// points at least `radius` apart, grown from a random seed point (or from `initial`, points at
/// least that far apart, kept first) by up to 30 candidates in the annulus [r, 2r) around each
/// active point.
fn bridson(radius: f32, initial: &[[f32; 2]], rng: &mut Pcg32) -> Vec<[f32; 2]> {
    let cell = radius / std::f32::consts::SQRT_2;
    let cells = ((1.0 / cell).floor() as usize).max(1);
    let cell = 1.0 / cells as f32; // cells tile the torus exactly, each no larger than r / sqrt(2)
    let mut grid: Vec<Option<usize>> = vec![None; cells * cells];
    let index = |p: [f32; 2]| ((p[1] / cell) as usize).min(cells - 1) * cells + ((p[0] / cell) as usize).min(cells - 1);
    let mut points = if initial.is_empty() { vec![[rng.random::<f32>(), rng.random::<f32>()]] } else { initial.to_vec() };
    for (i, &p) in points.iter().enumerate() {
        grid[index(p)] = Some(i);
    }
    let mut active: Vec<usize> = (0..points.len()).collect();
    let reach = 2 + (radius / cell).ceil() as isize;
    while !active.is_empty() {
        let k = rng.random_range(0..active.len());
        let centre = points[active[k]];
        let mut placed = false;
        for _ in 0..30 {
            let angle = rng.random::<f32>() * std::f32::consts::TAU;
            let distance = radius * (1.0 + rng.random::<f32>());
            let wrap = |x: f32| x - x.floor();
            let candidate = [wrap(centre[0] + distance * angle.cos()), wrap(centre[1] + distance * angle.sin())];
            let (cx, cy) = ((candidate[0] / cell) as isize, (candidate[1] / cell) as isize);
            let far_enough = (-reach..=reach).all(|dy| {
                (-reach..=reach).all(|dx| {
                    let gx = (cx + dx).rem_euclid(cells as isize) as usize;
                    let gy = (cy + dy).rem_euclid(cells as isize) as usize;
                    grid[gy * cells + gx].is_none_or(|j| toroidal_distance(points[j], candidate) >= radius)
                })
            });
            if far_enough && grid[index(candidate)].is_none() {
                grid[index(candidate)] = Some(points.len());
                active.push(points.len());
                points.push(candidate);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(k);
        }
    }
    points
}

/// A tileable Poisson-disk pattern of at least `target` points (at most 95% of
/// MAX_POISSON_POINTS): the largest radius whose maximal Bridson set still has `target` points, by
/// bisection. Returns the points and their minimum toroidal distance.
pub fn poisson_disk_pattern(target: usize, seed: u32) -> (Vec<[f32; 2]>, f32) {
    let mut rng = Pcg32::seed_from_u64(seed as u64 ^ 0x9e37_79b9_7f4a_7c15);
    let pattern = poisson_disk_fill(&[], target, &mut rng);
    let min_distance = if pattern.len() == 1 { 1.0 } else { min_toroidal_distance(&pattern) };
    (pattern, min_distance)
}

/// `initial` (points a Poisson-disk set of their own) grown to a maximal Bridson set of at
/// least `target` points (at most 95% of MAX_POISSON_POINTS) with the largest radius that gives
/// that many, by bisection.
fn poisson_disk_fill(initial: &[[f32; 2]], target: usize, rng: &mut Pcg32) -> Vec<[f32; 2]> {
    let target = target.clamp(1, MAX_POISSON_POINTS * 95 / 100);
    if target == 1 && initial.is_empty() {
        return vec![[rng.random(), rng.random()]];
    }
    // A maximal set has about 0.7 / r^2 points: these radii give about 3 times more and half as
    // many.
    let (mut lo, mut hi) = (0.5 / (target as f32).sqrt(), 1.2 / (target as f32).sqrt());
    let mut best = bridson(lo, initial, rng);
    for _ in 0..16 {
        let radius = 0.5 * (lo + hi);
        let points = bridson(radius, initial, rng);
        if points.len() >= target {
            lo = radius;
            best = points;
        } else {
            hi = radius;
        }
    }
    best.truncate(MAX_POISSON_POINTS);
    best
}

fn min_toroidal_distance(points: &[[f32; 2]]) -> f32 {
    let mut min_distance = f32::INFINITY;
    for i in 0..points.len() {
        for j in 0..i {
            min_distance = min_distance.min(toroidal_distance(points[i], points[j]));
        }
    }
    min_distance
}
