//! Pictures of the sampling code: point sets of every sampler, their periodograms (the Fourier
//! power spectrum averaged over many realizations), every warp applied to a stratified grid, and
//! the gallery sheet with all of them side by side. Points come from the CPU twins, which are
//! bit-identical (samplers) or within a few ulps (warps) of the WGSL.

use crate::cpu::distribution::{sample_alias, sample_discrete, sample_piecewise_constant};
use crate::cpu::sampler::{SampleKey, sample_2d};
use crate::cpu::sampling::*;
use crate::image::plot::{BLACK, Canvas, GREY, WHITE, hue};
use crate::device_data::distributions::{alias_table_words, discrete_cdf_words, piecewise_constant_words};
use crate::device_data::sampler_data::{SamplerData, SamplerKind};
use glam::{Vec2, Vec3};
use rayon::prelude::*;

crate::choices! {
    /// The warps `strata samples --warp` draws.
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum WarpKind {
        /// r = u: not equal-area (the counter-example).
        PolarNaive = "polar-naive",
        /// r = sqrt(u).
        Polar = "polar",
        /// Shirley and Chiu's concentric map.
        Concentric = "concentric",
        /// Candidates in the square, kept inside the disk.
        Rejection = "rejection",
        /// Uniform barycentrics.
        Triangle = "triangle",
        /// p(x) = 3.5 x^2.5 by inverse CDF.
        Power = "power",
        /// A 12-piece piecewise-constant density by inverse CDF.
        PiecewiseConstant = "piecewise-constant",
        /// 12 weights by binary search in the CDF.
        Discrete = "discrete",
        /// The same 12 weights by Walker's alias method.
        Alias = "alias",
        /// Uniform directions on the sphere.
        Sphere = "sphere",
        /// Uniform directions on the hemisphere.
        Hemisphere = "hemisphere",
        /// Cosine-weighted directions (Malley's method).
        CosineHemisphere = "cosine-hemisphere",
        /// Uniform directions in a cone of half-angle 30 degrees.
        Cone = "cone",
    }
}

/// Weights of the discrete and piecewise pictures (zeros never chosen).
pub const PICTURE_WEIGHTS: [f64; 12] = [1.0, 0.0, 3.0, 0.5, 0.0, 2.0, 7.0, 0.01, 1.5, 0.0, 4.0, 0.25];

impl WarpKind {
    pub fn label(self) -> &'static str {
        match self {
            WarpKind::PolarNaive => "polar r=u (naive)",
            WarpKind::Polar => "polar r=sqrt(u)",
            WarpKind::Concentric => "concentric",
            WarpKind::Rejection => "rejection",
            WarpKind::Triangle => "triangle",
            WarpKind::Power => "power x^2.5",
            WarpKind::PiecewiseConstant => "piecewise constant",
            WarpKind::Discrete => "discrete cdf",
            WarpKind::Alias => "alias table",
            WarpKind::Sphere => "sphere",
            WarpKind::Hemisphere => "hemisphere",
            WarpKind::CosineHemisphere => "cosine hemisphere",
            WarpKind::Cone => "cone 30 deg",
        }
    }
}

/// The first `count` 2D samples (dimension 0) of one pixel.
pub fn sampler_points(kind: SamplerKind, count: u32, pixel: u32, seed: u32) -> (Vec<[f32; 2]>, SamplerData, Option<String>) {
    let (sampler, note) = SamplerData::new(kind, count, seed);
    let points = (0..count).map(|i| sample_2d(&sampler, SampleKey { pixel, index: i, seed }, 0)).collect();
    (points, sampler, note)
}

/// Points in the unit square, y up.
pub fn draw_points(points: &[[f32; 2]], size: usize) -> Canvas {
    let mut c = Canvas::new(size, size, WHITE);
    c.rectangle((0.0, 0.0), ((size - 1) as f64, (size - 1) as f64), GREY);
    let radius = (size as f64 / (points.len() as f64).sqrt() / 8.0).clamp(1.0, 3.0);
    for p in points {
        c.dot(p[0] as f64 * size as f64, (1.0 - p[1] as f64) * size as f64, radius, BLACK);
    }
    c
}

/// The periodogram |sum_k exp(-2 pi i f . x_k)|^2 / n on the integer frequencies |f| <= half,
/// averaged over `realizations` pixels; row-major from f = (-half, -half). White noise is 1
/// everywhere; blue noise is low near the centre (the DC term is set to 0). A pixel's Poisson
/// points are one pattern shifted, which changes phases but not power, so each Poisson
/// realization is a pattern of its own (seed + pixel).
pub fn periodogram(kind: SamplerKind, count: u32, realizations: u32, seed: u32, half: i64) -> Vec<f64> {
    let side = (2 * half + 1) as usize;
    let sum = (0..realizations)
        .into_par_iter()
        .map(|pixel| {
            let pattern_seed = if kind == SamplerKind::Poisson { seed.wrapping_add(pixel) } else { seed };
            let (sampler, _) = SamplerData::new(kind, count, pattern_seed);
            let mut re = vec![0.0f64; side * side];
            let mut im = vec![0.0f64; side * side];
            for i in 0..count {
                let p = sample_2d(&sampler, SampleKey { pixel, index: i, seed }, 0);
                // exp(-2 pi i f x) for every f, by repeated multiplication.
                let phasors = |x: f32| {
                    let step = (-std::f64::consts::TAU * x as f64).sin_cos();
                    let (mut s, mut c) = ((half as f64) * std::f64::consts::TAU * x as f64).sin_cos(); // f = -half
                    let mut out = Vec::with_capacity(side);
                    for _ in 0..side {
                        out.push((c, s));
                        (c, s) = (c * step.1 - s * step.0, s * step.1 + c * step.0);
                    }
                    out
                };
                let (px, py) = (phasors(p[0]), phasors(p[1]));
                for (j, &(cy, sy)) in py.iter().enumerate() {
                    for (k, &(cx, sx)) in px.iter().enumerate() {
                        re[j * side + k] += cx * cy - sx * sy;
                        im[j * side + k] += sx * cy + cx * sy;
                    }
                }
            }
            re.iter().zip(&im).map(|(r, i)| (r * r + i * i) / count as f64).collect::<Vec<f64>>()
        })
        .reduce(|| vec![0.0; side * side], |a, b| a.iter().zip(&b).map(|(x, y)| x + y).collect());
    let mut p: Vec<f64> = sum.iter().map(|s| s / realizations as f64).collect();
    p[side * side / 2] = 0.0;
    p
}

/// The periodogram as a grey image, power 0 black and 2 white.
pub fn draw_spectrum(power: &[f64], size: usize) -> Canvas {
    let side = (power.len() as f64).sqrt() as usize;
    let mut c = Canvas::new(size, size, BLACK);
    for y in 0..size {
        for x in 0..size {
            let (fx, fy) = (x * side / size, (size - 1 - y) * side / size);
            let v = (power[fy * side + fx] / 2.0).clamp(0.0, 1.0);
            let g = (255.0 * v.sqrt()) as u8;
            c.set(x as i64, y as i64, [g, g, g]);
        }
    }
    c
}

/// Inputs for the warp pictures: one jittered sample per cell of a grid, coloured by cell (hue
/// across u0 in 8 bands, darker for odd bands of u1), so the picture shows how a warp bends strata.
fn stratified_inputs(count: u32) -> Vec<([f32; 2], [u8; 3])> {
    let (points, _, _) = sampler_points(SamplerKind::Stratified, count, 0, 5);
    points
        .into_iter()
        .map(|u| {
            let band = (u[0] * 8.0).floor() as f64 / 8.0;
            let mut color = hue(band);
            if ((u[1] * 8.0) as u32) % 2 == 1 {
                color = color.map(|c| c / 2);
            }
            (u, color)
        })
        .collect()
}

/// A warp applied to `count` stratified inputs, drawn in its domain; also a line of figures.
pub fn draw_warp(warp: WarpKind, count: u32, size: usize) -> (Canvas, String) {
    let mut c = Canvas::new(size, size, WHITE);
    let s = size as f64;
    let inputs = stratified_inputs(count);
    let radius = (s / (count as f64).sqrt() / 6.0).clamp(1.0, 3.0);
    // Disks and projected directions fill a circle of radius 0.45 s about the centre.
    let disk = |p: Vec2| (s * (0.5 + 0.45 * p.x as f64), s * (0.5 - 0.45 * p.y as f64));
    // Lambert's equal-area projection of the hemisphere about +z onto the unit disk.
    let project = |w: Vec3, scale: f32| w.truncate() * ((2.0 * (1.0 - w.z).max(0.0)).sqrt() / w.truncate().length().max(1e-12) / scale);
    let mut summary = String::new();
    let outline = |c: &mut Canvas| c.circle((s * 0.5, s * 0.5), 0.45 * s, GREY);
    match warp {
        WarpKind::PolarNaive | WarpKind::Polar | WarpKind::Concentric | WarpKind::Rejection => {
            outline(&mut c);
            let mut candidates = 0u64;
            for (i, (u, color)) in inputs.iter().enumerate() {
                let p = match warp {
                    WarpKind::PolarNaive => sample_disk_polar_naive(*u),
                    WarpKind::Polar => sample_disk_polar(*u),
                    WarpKind::Concentric => sample_concentric_disk(*u),
                    _ => {
                        let r = sample_disk_rejection(*u, i as u32);
                        candidates += r.candidates as u64;
                        r.point
                    }
                };
                let (x, y) = disk(p);
                c.dot(x, y, radius, *color);
            }
            if warp == WarpKind::Rejection {
                summary = format!("acceptance rate {:.4} (pi/4 = {:.4})", count as f64 / candidates as f64, std::f64::consts::FRAC_PI_4);
            }
        }
        WarpKind::Triangle => {
            let corners = [(0.08 * s, 0.92 * s), (0.92 * s, 0.92 * s), (0.5 * s, 0.12 * s)];
            for k in 0..3 {
                c.line(corners[k], corners[(k + 1) % 3], GREY);
            }
            for (u, color) in &inputs {
                let b = sample_uniform_triangle(*u);
                let x = b.x as f64 * corners[0].0 + b.y as f64 * corners[1].0 + b.z as f64 * corners[2].0;
                let y = b.x as f64 * corners[0].1 + b.y as f64 * corners[1].1 + b.z as f64 * corners[2].1;
                c.dot(x, y, radius, *color);
            }
        }
        WarpKind::Sphere | WarpKind::Hemisphere | WarpKind::CosineHemisphere | WarpKind::Cone => {
            outline(&mut c);
            let one_minus_cos = 1.0 - 30f32.to_radians().cos();
            for (u, color) in &inputs {
                let (w, scale) = match warp {
                    WarpKind::Sphere => (sample_uniform_sphere(*u), 2.0),
                    WarpKind::Hemisphere => (sample_uniform_hemisphere(*u), std::f32::consts::SQRT_2),
                    WarpKind::CosineHemisphere => (sample_cosine_hemisphere(*u), std::f32::consts::SQRT_2),
                    _ => (sample_uniform_cone(*u, one_minus_cos), (2.0 * one_minus_cos).sqrt()),
                };
                // Lambert's projection maps the whole sphere onto a disk of radius 2, equal-area.
                let (x, y) = disk(project(w, scale));
                c.dot(x, y, radius, *color);
            }
            if warp == WarpKind::Sphere {
                c.circle((s * 0.5, s * 0.5), 0.45 * s * std::f64::consts::FRAC_1_SQRT_2, GREY);
                summary = "equal-area projection: the upper half inside the inner circle, the lower half outside".into();
            }
        }
        WarpKind::Power | WarpKind::PiecewiseConstant => {
            let table = piecewise_constant_words(&PICTURE_WEIGHTS);
            let (x_of, pdf_of): (Box<dyn Fn(f32) -> f32>, Box<dyn Fn(f32) -> f32>) = match warp {
                WarpKind::Power => (Box::new(|u| sample_power(u, 2.5)), Box::new(|x| power_pdf(x, 2.5))),
                _ => {
                    let t = table.clone();
                    (Box::new(move |u| sample_piecewise_constant(&table, 0, u).x), Box::new(move |x| crate::cpu::distribution::piecewise_constant_pdf(&t, 0, x)))
                }
            };
            histogram_picture(&mut c, inputs.iter().map(|(u, _)| x_of(u[0])).collect(), 48, &*pdf_of);
        }
        WarpKind::Discrete | WarpKind::Alias => {
            let total: f64 = PICTURE_WEIGHTS.iter().sum();
            let table = if warp == WarpKind::Discrete { discrete_cdf_words(&PICTURE_WEIGHTS) } else { alias_table_words(&PICTURE_WEIGHTS) }.expect("the weights sum to more than zero");
            let mut counts = vec![0u32; PICTURE_WEIGHTS.len()];
            for (u, _) in &inputs {
                let i = if warp == WarpKind::Discrete { sample_discrete(&table, 0, u[0]).index } else { sample_alias(&table, 0, *u).index };
                counts[i as usize] += 1;
            }
            let bars = counts.len() as f64;
            for (i, &n) in counts.iter().enumerate() {
                let x0 = s * (0.05 + 0.9 * i as f64 / bars);
                let x1 = s * (0.05 + 0.9 * (i as f64 + 0.8) / bars);
                let top = |fraction: f64| s * (0.95 - 0.8 * fraction / (7.0 / total));
                let observed = top(n as f64 / count as f64);
                for x in x0 as i64..x1 as i64 {
                    c.line((x as f64, s * 0.95), (x as f64, observed), hue(i as f64 / bars));
                }
                let expected = top(PICTURE_WEIGHTS[i] / total);
                c.line((x0, expected), (x1, expected), BLACK);
            }
            summary = "bars: counts; lines: weights".into();
        }
    }
    (c, summary)
}

/// A histogram of values in [0, 1) (bars) with the density they should follow (line).
fn histogram_picture(c: &mut Canvas, values: Vec<f32>, bins: usize, pdf: &dyn Fn(f32) -> f32) {
    let s = c.width as f64;
    let mut counts = vec![0u32; bins];
    for &v in &values {
        counts[((v * bins as f32) as usize).min(bins - 1)] += 1;
    }
    let peak = (0..200).map(|i| pdf(i as f32 / 200.0)).fold(1.0f32, f32::max) as f64 * 1.15;
    let y_of = |density: f64| s * (0.95 - 0.85 * density / peak);
    for (i, &n) in counts.iter().enumerate() {
        let density = n as f64 / values.len() as f64 * bins as f64;
        let (x0, x1) = (s * (0.05 + 0.9 * i as f64 / bins as f64), s * (0.05 + 0.9 * (i + 1) as f64 / bins as f64));
        for x in x0 as i64..x1 as i64 {
            c.line((x as f64, s * 0.95), (x as f64, y_of(density)), GREY);
        }
    }
    let mut last = None;
    for i in 0..=400 {
        let x = (i as f32 / 400.0).min(0.9999);
        let point = (s * (0.05 + 0.9 * x as f64), y_of(pdf(x) as f64));
        if let Some(previous) = last {
            c.line(previous, point, BLACK);
        }
        last = Some(point);
    }
}

const SAMPLERS: [SamplerKind; 4] = [SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol];

/// The gallery's rows of warps, with the number of points each tile draws.
pub const GALLERY_WARPS: [(&[WarpKind], u32); 3] = [
    (&[WarpKind::PolarNaive, WarpKind::Polar, WarpKind::Concentric, WarpKind::Rejection, WarpKind::Triangle], 1024),
    (&[WarpKind::Sphere, WarpKind::Hemisphere, WarpKind::CosineHemisphere, WarpKind::Cone], 1024),
    (&[WarpKind::Power, WarpKind::PiecewiseConstant, WarpKind::Discrete, WarpKind::Alias], 4096),
];

/// One sheet: samplers' points and spectra, then every warp, each tile labelled.
pub fn gallery(tile: usize) -> Canvas {
    let label_height = 18;
    let mut rows: Vec<Vec<(String, Canvas)>> = vec![
        SAMPLERS.iter().map(|&k| (format!("{} 256", k.name()), draw_points(&sampler_points(k, 256, 0, 1).0, tile))).collect(),
        SAMPLERS.iter().map(|&k| (format!("{} spectrum", k.name()), draw_spectrum(&periodogram(k, 256, 64, 1, 32), tile))).collect(),
    ];
    rows.extend(GALLERY_WARPS.iter().map(|(warps, count)| warps.iter().map(|&w| (w.label().to_string(), draw_warp(w, *count, tile).0)).collect()));
    let (columns, gap) = (rows.iter().map(Vec::len).max().unwrap_or(0), 8);
    let mut sheet = Canvas::new(columns * (tile + gap) + gap, rows.len() * (tile + label_height + gap) + gap, WHITE);
    for (r, row) in rows.iter().enumerate() {
        for (col, (label, canvas)) in row.iter().enumerate() {
            let (x, y) = (gap + col * (tile + gap), gap + r * (tile + label_height + gap));
            sheet.text(x as i64 + 2, y as i64 + 4, label, 2, BLACK);
            sheet.paste(canvas, x, y + label_height);
        }
    }
    sheet
}
