//! The warps of `shaders/test/sampling_test.wgsl`, numbered as there, with their CPU twins, the
//! domains their chi-squared tests bin over, and the expected cell probabilities from each warp's
//! own pdf.

use glam::{Vec2, Vec3};
use strata::cpu::distribution::*;
use strata::cpu::sampling::*;

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Warp {
    DiskPolarNaive,
    DiskPolar,
    DiskConcentric,
    DiskRejection,
    Triangle,
    Power(f32),
    PiecewiseConstant,
    Discrete,
    Alias,
    Sphere,
    Hemisphere,
    CosineHemisphere,
    Cone(f32), // 1 - cos(theta_max)
}

impl Warp {
    pub fn id(self) -> u32 {
        match self {
            Warp::DiskPolarNaive => 0,
            Warp::DiskPolar => 1,
            Warp::DiskConcentric => 2,
            Warp::DiskRejection => 3,
            Warp::Triangle => 4,
            Warp::Power(_) => 5,
            Warp::PiecewiseConstant => 6,
            Warp::Discrete => 7,
            Warp::Alias => 8,
            Warp::Sphere => 9,
            Warp::Hemisphere => 10,
            Warp::CosineHemisphere => 11,
            Warp::Cone(_) => 12,
        }
    }

    pub fn parameter(self) -> f32 {
        match self {
            Warp::Power(n) | Warp::Cone(n) => n,
            _ => 0.0,
        }
    }

    /// The harness input for one sample (the rejection warp takes a seed as its parameter).
    pub fn input(self, u: [f32; 2], seed: u32) -> [u32; 4] {
        let parameter = if self == Warp::DiskRejection { seed } else { self.parameter().to_bits() };
        [self.id(), u[0].to_bits(), u[1].to_bits(), parameter]
    }
}

/// What the harness writes for one input: (point or direction, pdf) and (inverse u, extra, 0).
pub fn cpu_warp(warp: Warp, input: [u32; 4], table: &[u32]) -> [[f32; 4]; 2] {
    let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
    let p = f32::from_bits(input[3]);
    let v2 = |p: Vec2, pdf: f32| [p.x, p.y, 0.0, pdf];
    let v3 = |w: Vec3, pdf: f32| [w.x, w.y, w.z, pdf];
    let inv = |u: [f32; 2]| [u[0], u[1], 0.0, 0.0];
    match warp {
        Warp::DiskPolarNaive => {
            let q = sample_disk_polar_naive(u);
            [v2(q, disk_polar_naive_pdf(q)), inv(invert_disk_polar_naive(q))]
        }
        Warp::DiskPolar => {
            let q = sample_disk_polar(u);
            [v2(q, uniform_disk_pdf(q)), inv(invert_disk_polar(q))]
        }
        Warp::DiskConcentric => {
            let q = sample_concentric_disk(u);
            [v2(q, uniform_disk_pdf(q)), inv(invert_concentric_disk(q))]
        }
        Warp::DiskRejection => {
            let r = sample_disk_rejection(u, input[3]);
            [v2(r.point, uniform_disk_pdf(r.point)), [0.0, 0.0, r.candidates as f32, 0.0]]
        }
        Warp::Triangle => {
            let b = sample_uniform_triangle(u);
            [v3(b, uniform_triangle_pdf(b)), inv(invert_uniform_triangle(b))]
        }
        Warp::Power(_) => {
            let x = sample_power(u[0], p);
            [[x, 0.0, 0.0, power_pdf(x, p)], [invert_power(x, p), 0.0, 0.0, 0.0]]
        }
        Warp::PiecewiseConstant => {
            let s = sample_piecewise_constant(table, 0, u[0]);
            [[s.x, s.piece as f32, 0.0, s.pdf], [invert_piecewise_constant(table, 0, s.x), 0.0, piecewise_constant_pdf(table, 0, s.x), 0.0]]
        }
        Warp::Discrete => {
            let s = sample_discrete(table, 0, u[0]);
            [[s.index as f32, 0.0, 0.0, s.probability], [0.0; 4]]
        }
        Warp::Alias => {
            let s = sample_alias(table, 0, u);
            [[s.index as f32, 0.0, 0.0, s.probability], [0.0; 4]]
        }
        Warp::Sphere => {
            let w = sample_uniform_sphere(u);
            [v3(w, uniform_sphere_pdf()), inv(invert_uniform_sphere(w))]
        }
        Warp::Hemisphere => {
            let w = sample_uniform_hemisphere(u);
            [v3(w, uniform_hemisphere_pdf(w)), inv(invert_uniform_hemisphere(w))]
        }
        Warp::CosineHemisphere => {
            let w = sample_cosine_hemisphere(u);
            [v3(w, cosine_hemisphere_pdf(w.z)), inv(invert_cosine_hemisphere(w))]
        }
        Warp::Cone(_) => {
            let w = sample_uniform_cone(u, p);
            [v3(w, uniform_cone_pdf(p)), inv(invert_uniform_cone(w, p))]
        }
    }
}

/// A 2D binning of a warp's output domain into `nx` x `ny` cells over parameters (a, b): disks in
/// (r, theta), triangles in (s, t) = (b1 + b2, b2 / (b1 + b2)), directions in (cos theta, phi).
/// Each parameterization covers its domain with rectangles, so the densities are smooth over
/// every cell and the expected counts integrate accurately.
pub struct Binning<'a> {
    pub nx: usize,
    pub ny: usize,
    pub a_range: (f64, f64),
    pub b_range: (f64, f64),
    /// The cell of an output, or None when it is outside the domain.
    pub cell_of: fn(&[f32; 4]) -> Option<(f64, f64)>,
    /// Density over (a, b): the warp's pdf times the Jacobian of the parameterization.
    pub density: Box<dyn Fn(f64, f64) -> f64 + 'a>,
}

fn polar(s: &[f32; 4]) -> Option<(f64, f64)> {
    let p = Vec2::new(s[0], s[1]);
    let r = p.length() as f64;
    (r <= 1.000_001).then(|| (r.min(1.0), turns(p) as f64 * std::f64::consts::TAU))
}

fn barycentric(s: &[f32; 4]) -> Option<(f64, f64)> {
    let b = Vec3::new(s[0], s[1], s[2]);
    let sum = b.y as f64 + b.z as f64;
    (b.cmpge(Vec3::ZERO).all() && sum <= 1.0 + 1e-6).then(|| (sum.min(1.0), if sum > 0.0 { b.z as f64 / sum } else { 0.0 }))
}

fn spherical(s: &[f32; 4]) -> Option<(f64, f64)> {
    let w = Vec3::new(s[0], s[1], s[2]);
    ((w.length() - 1.0).abs() < 1e-4).then(|| (w.z as f64, turns(w.truncate()) as f64 * std::f64::consts::TAU))
}

pub fn binning(warp: Warp, uniform_disk_for_naive: bool) -> Binning<'static> {
    use std::f64::consts::TAU;
    let disk = |density: Box<dyn Fn(f64, f64) -> f64>| Binning { nx: 12, ny: 24, a_range: (0.0, 1.0), b_range: (0.0, TAU), cell_of: polar, density };
    let directions = |z_lo: f64, density: Box<dyn Fn(f64, f64) -> f64>| Binning { nx: 16, ny: 32, a_range: (z_lo, 1.0), b_range: (0.0, TAU), cell_of: spherical, density };
    // Densities come from the CPU twin's pdf functions, times the Jacobian (r for polar).
    match warp {
        Warp::DiskPolarNaive if !uniform_disk_for_naive => {
            disk(Box::new(|r, t| disk_polar_naive_pdf(Vec2::new((r * t.cos()) as f32, (r * t.sin()) as f32)) as f64 * r))
        }
        Warp::DiskPolarNaive | Warp::DiskPolar | Warp::DiskConcentric | Warp::DiskRejection => {
            disk(Box::new(|r, t| uniform_disk_pdf(Vec2::new((r * t.cos()) as f32, (r * t.sin()) as f32)) as f64 * r))
        }
        Warp::Triangle => Binning {
            nx: 16,
            ny: 16,
            a_range: (0.0, 1.0),
            b_range: (0.0, 1.0),
            cell_of: barycentric,
            // b1 = s (1 - t), b2 = s t: the Jacobian is s.
            density: Box::new(|s, t| uniform_triangle_pdf(Vec3::new((1.0 - s) as f32, (s * (1.0 - t)) as f32, (s * t) as f32)) as f64 * s),
        },
        Warp::Sphere => directions(-1.0, Box::new(|_, _| uniform_sphere_pdf() as f64)),
        Warp::Hemisphere => directions(0.0, Box::new(|z, _| uniform_hemisphere_pdf(Vec3::new(0.0, 0.0, z as f32)) as f64)),
        Warp::CosineHemisphere => directions(0.0, Box::new(|z, _| cosine_hemisphere_pdf(z as f32) as f64)),
        Warp::Cone(one_minus_cos) => directions(1.0 - one_minus_cos as f64, Box::new(move |_, _| uniform_cone_pdf(one_minus_cos) as f64)),
        Warp::Power(n) => Binning {
            nx: 40,
            ny: 1,
            a_range: (0.0, 1.0),
            b_range: (0.0, 1.0),
            cell_of: |s| (0.0..=1.0).contains(&s[0]).then_some((s[0] as f64, 0.5)),
            density: Box::new(move |x, _| power_pdf(x as f32, n) as f64),
        },
        _ => panic!("{warp:?} is binned by its own categories"),
    }
}

/// Probability of each cell: the density integrated by 4-point Gauss-Legendre on a 4 x 4 sub-grid.
pub fn cell_probabilities(b: &Binning) -> Vec<f64> {
    const NODES: [f64; 4] = [-0.861_136_311_594_053, -0.339_981_043_584_856, 0.339_981_043_584_856, 0.861_136_311_594_053];
    const WEIGHTS: [f64; 4] = [0.347_854_845_137_454, 0.652_145_154_862_546, 0.652_145_154_862_546, 0.347_854_845_137_454];
    let (da, db) = ((b.a_range.1 - b.a_range.0) / b.nx as f64, (b.b_range.1 - b.b_range.0) / b.ny as f64);
    let sub = 4;
    let mut out = vec![0.0; b.nx * b.ny];
    for j in 0..b.ny {
        for i in 0..b.nx {
            let mut sum = 0.0;
            for sj in 0..sub {
                for si in 0..sub {
                    let (a0, b0) = (b.a_range.0 + (i as f64 + si as f64 / sub as f64) * da, b.b_range.0 + (j as f64 + sj as f64 / sub as f64) * db);
                    let (ha, hb) = (da / sub as f64 / 2.0, db / sub as f64 / 2.0);
                    for (x, wx) in NODES.iter().zip(WEIGHTS) {
                        for (y, wy) in NODES.iter().zip(WEIGHTS) {
                            sum += wx * wy * ha * hb * (b.density)(a0 + ha * (1.0 + x), b0 + hb * (1.0 + y));
                        }
                    }
                }
            }
            out[j * b.nx + i] = sum;
        }
    }
    out
}

/// Where a warp's true density is 0 or infinite on the boundary of its domain, so a pdf of 0 is
/// the right answer for an output that rounding put exactly there: the rim of the cosine
/// hemisphere (z = 0), the power function at x = 0, the centre of the naive polar map.
pub fn on_degenerate_boundary(warp: Warp, s: &[f32; 4]) -> bool {
    match warp {
        Warp::CosineHemisphere => s[2] == 0.0,
        Warp::Power(n) => n > 0.0 && s[0] == 0.0,
        Warp::DiskPolarNaive => s[0] == 0.0 && s[1] == 0.0,
        _ => false,
    }
}

/// Each warp's inputs at the exact edges of the unit square: 0, 1/2 and the largest float below 1
/// in each dimension.
pub fn edge_inputs(warp: Warp) -> Vec<[u32; 4]> {
    let edges = [0.0f32, 0.5, 1.0 - 2f32.powi(-24)];
    edges.iter().flat_map(|&a| edges.iter().map(move |&b| warp.input([a, b], 7))).collect()
}

/// A warp's sample and inverse at an edge input: finite, a positive pdf (off a degenerate
/// boundary) and inside the warp's domain.
pub fn check_edge_result(warp: Warp, input: [u32; 4], [out, inverse]: [[f32; 4]; 2]) {
    let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
    assert!(out.iter().chain(&inverse).all(|x| x.is_finite()), "{warp:?} at {u:?}: {out:?} {inverse:?}");
    assert!(out[3] > 0.0 || on_degenerate_boundary(warp, &out), "{warp:?} at {u:?}: pdf {}", out[3]);
    let in_domain = match warp {
        Warp::DiskPolarNaive | Warp::DiskPolar | Warp::DiskConcentric | Warp::DiskRejection => out[0] * out[0] + out[1] * out[1] <= 1.000_001,
        Warp::Triangle => out[..3].iter().all(|&x| (0.0..=1.0).contains(&x)),
        Warp::Power(_) | Warp::PiecewiseConstant => (0.0..1.0 + 1e-7).contains(&out[0]),
        Warp::Discrete | Warp::Alias => TABLE_WEIGHTS[out[0] as usize] > 0.0,
        Warp::Sphere | Warp::Hemisphere | Warp::CosineHemisphere | Warp::Cone(_) => (Vec3::new(out[0], out[1], out[2]).length() - 1.0).abs() < 1e-6,
    };
    assert!(in_domain, "{warp:?} at {u:?} leaves its domain: {out:?}");
}

/// Counts of warp outputs per cell; Err names the first output outside the domain or with pdf 0
/// (off a degenerate boundary, where such outputs must stay as rare as rounding makes them).
pub fn histogram(warp: Warp, b: &Binning, outputs: &[[f32; 4]]) -> Result<Vec<f64>, String> {
    let mut counts = vec![0.0; b.nx * b.ny];
    let mut on_boundary = 0usize;
    for s in outputs {
        if !(s[3] > 0.0) {
            if !on_degenerate_boundary(warp, s) {
                return Err(format!("a sample has pdf {}: {s:?}", s[3]));
            }
            on_boundary += 1;
        }
        let Some((a, c)) = (b.cell_of)(s) else { return Err(format!("a sample is outside the domain: {s:?}")) };
        let i = (((a - b.a_range.0) / (b.a_range.1 - b.a_range.0) * b.nx as f64) as usize).min(b.nx - 1);
        let j = (((c - b.b_range.0) / (b.b_range.1 - b.b_range.0) * b.ny as f64) as usize).min(b.ny - 1);
        counts[j * b.nx + i] += 1.0;
    }
    if on_boundary * 10_000 > outputs.len() {
        return Err(format!("{on_boundary} of {} samples fell on the boundary where the density vanishes", outputs.len()));
    }
    Ok(counts)
}

/// Weights of the discrete and piecewise tests: zeros among them (never to be chosen), a wide range.
pub const TABLE_WEIGHTS: [f64; 12] = [1.0, 0.0, 3.0, 0.5, 0.0, 2.0, 7.0, 0.01, 1.5, 0.0, 4.0, 0.25];

/// The table a warp reads (the first table in the distribution words).
pub fn table_for(warp: Warp) -> Vec<u32> {
    use strata::device_data::distributions::*;
    match warp {
        Warp::Discrete => discrete_cdf_words(&TABLE_WEIGHTS).unwrap(),
        Warp::Alias => alias_table_words(&TABLE_WEIGHTS).unwrap(),
        Warp::PiecewiseConstant => piecewise_constant_words(&TABLE_WEIGHTS),
        _ => vec![0, 0],
    }
}

/// The chi-squared test of a warp's outputs (first vec4 of each harness output) against its own
/// pdf (or, for the naive polar map, `uniform_disk_for_naive` against the uniform disk).
pub fn chi2_of(warp: Warp, outputs: &[[f32; 4]], significance: f64, uniform_disk_for_naive: bool) -> Result<String, String> {
    let name = format!("{warp:?}{}", if uniform_disk_for_naive { " against the uniform disk" } else { "" });
    match warp {
        Warp::Discrete | Warp::Alias | Warp::PiecewiseConstant => {
            // Categories: the entry chosen, expected in proportion to its weight; for the
            // piecewise-constant density, each piece's quarters too (the density within a piece
            // is flat), and the piece reported must be the one x lies in.
            let quarters = if warp == Warp::PiecewiseConstant { 4 } else { 1 };
            let total: f64 = TABLE_WEIGHTS.iter().sum();
            let probabilities: Vec<f64> = TABLE_WEIGHTS.iter().flat_map(|w| std::iter::repeat_n(w / total / quarters as f64, quarters)).collect();
            let mut counts = vec![0.0; probabilities.len()];
            for s in outputs {
                let index = if warp == Warp::PiecewiseConstant { s[1] as usize } else { s[0] as usize };
                if !(s[3] > 0.0) || TABLE_WEIGHTS[index] == 0.0 {
                    return Err(format!("{name}: entry {index} of weight {} chosen with probability {}", TABLE_WEIGHTS[index], s[3]));
                }
                let mut cell = index * quarters;
                if warp == Warp::PiecewiseConstant {
                    let within = s[0] as f64 * TABLE_WEIGHTS.len() as f64 - index as f64;
                    if !(-1e-5..1.0 + 1e-5).contains(&within) {
                        return Err(format!("{name}: x = {} does not lie in piece {index}", s[0]));
                    }
                    cell += ((within * quarters as f64) as usize).min(quarters - 1);
                }
                counts[cell] += 1.0;
            }
            chi2_test(&name, &counts, &probabilities, significance)
        }
        _ => {
            let b = binning(warp, uniform_disk_for_naive);
            let counts = histogram(warp, &b, outputs).map_err(|e| format!("{name}: {e}"))?;
            chi2_test(&name, &counts, &cell_probabilities(&b), significance)
        }
    }
}

use super::chi2::chi2_test;

/// Every warp with a chi-squared test, with the parameters tested.
pub const TESTED: [Warp; 14] = [
    Warp::DiskPolarNaive,
    Warp::DiskPolar,
    Warp::DiskConcentric,
    Warp::DiskRejection,
    Warp::Triangle,
    Warp::Power(2.5),
    Warp::PiecewiseConstant,
    Warp::Discrete,
    Warp::Alias,
    Warp::Sphere,
    Warp::Hemisphere,
    Warp::CosineHemisphere,
    Warp::Cone(0.3),
    Warp::Cone(1e-3),
];

/// A different input stream for every warp tested, so their chi-squared tests are independent
/// (the Sidak correction assumes it).
pub fn input_seed(warp: Warp) -> u64 {
    1000 + TESTED.iter().position(|w| *w == warp).unwrap_or(99) as u64
}

/// Uniform 2D inputs for the warps, from a fixed seed.
pub fn uniform_inputs(warp: Warp, count: usize, seed: u64) -> Vec<[u32; 4]> {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_pcg::Pcg32::seed_from_u64(seed);
    (0..count).map(|i| warp.input([rng.random(), rng.random()], i as u32)).collect()
}

/// Normals where orthonormal bases fail: Duff et al. 2017's cases where Frisvad's basis breaks,
/// the poles themselves, and -0.0.
pub fn hard_normals() -> [Vec3; 8] {
    [
        Vec3::new(0.000_385_273_16, 0.000_384_600_16, -0.999_999_88),
        Vec3::new(-0.000_017_027_7, 0.000_054_301_5, -0.999_999_9),
        Vec3::new(0.0, 0.0, -1.0),
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1e-20, 0.0, -1.0),
        Vec3::new(1.0, 0.0, -0.0),
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, -1.0, -0.0),
    ]
    .map(|n| n.normalize())
}

/// A frame about `n`: finite unit vectors, perpendicular to each other and to n, right-handed.
pub fn check_frame(n: Vec3, tangent: Vec3, bitangent: Vec3) {
    for (name, v) in [("tangent", tangent), ("bitangent", bitangent)] {
        assert!(v.is_finite() && (v.length() - 1.0).abs() < 1e-5, "n {n}: {name} {v}");
        assert!(v.dot(n).abs() < 1e-5, "n {n}: {name} {v} not perpendicular to n");
    }
    assert!(tangent.dot(bitangent).abs() < 1e-5, "n {n}: tangent and bitangent not perpendicular");
    assert!((tangent.cross(bitangent) - n).length() < 1e-5, "n {n}: the frame is not right-handed");
}

/// The power heuristic's extreme pairs (overflow of a^2 at 1e20, infinities, zeros, NaN) and the
/// area-to-solid-angle conversion's singular configurations (pdf, distance squared, cosine).
pub const EXTREME_PDF_PAIRS: [(f32, f32); 10] =
    [(1e20, 1.0), (1.0, 1e20), (1e20, 1e20), (f32::MAX, f32::MAX), (f32::INFINITY, 1.0), (0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (f32::NAN, 1.0), (1.0, f32::NAN)];
pub const SINGULAR_AREA_CONVERSIONS: [(f32, f32, f32); 8] =
    [(2.0, 9.0, 0.5), (2.0, 9.0, -0.5), (1.0, 1.0, 0.0), (1.0, 1.0, 1e-9), (1.0, 0.0, 1.0), (1.0, -1.0, 1.0), (1e30, 1e30, 1e-6), (1.0, f32::INFINITY, 0.5)];
