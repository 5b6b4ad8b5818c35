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

impl Warp {
    /// The warp a harness input names (its parameter from the input's last word).
    pub fn of_input(input: [u32; 4]) -> Warp {
        let p = f32::from_bits(input[3]);
        match input[0] {
            0 => Warp::DiskPolarNaive,
            1 => Warp::DiskPolar,
            2 => Warp::DiskConcentric,
            3 => Warp::DiskRejection,
            4 => Warp::Triangle,
            5 => Warp::Power(p),
            6 => Warp::PiecewiseConstant,
            7 => Warp::Discrete,
            8 => Warp::Alias,
            9 => Warp::Sphere,
            10 => Warp::Hemisphere,
            11 => Warp::CosineHemisphere,
            12 => Warp::Cone(p),
            other => panic!("no warp {other}"),
        }
    }
}

/// A device that runs the sampling harness (`shaders/test/sampling_test.wgsl`, or its CPU twin
/// `cpu_sampling`): the two texels of every input, with `table` as the distribution tables.
pub type Sampling<'a> = &'a dyn Fn(&[[u32; 4]], &[u32]) -> Outputs;

/// The harness's two texels of each input: (point or direction, pdf) and (inverse u, extra, 0).
pub type Outputs = Vec<[[f32; 4]; 2]>;

/// The sampling harness on the CPU: the warps, and the helpers 100 to 102 as the WGSL numbers them.
pub fn cpu_sampling(inputs: &[[u32; 4]], table: &[u32]) -> Outputs {
    let f = |w: u32| f32::from_bits(w);
    inputs
        .iter()
        .map(|&input| match input[0] {
            100 => [[power_heuristic(f(input[1]), f(input[2])), 0.0, 0.0, 0.0], [0.0; 4]],
            101 => [[area_to_solid_angle_pdf(f(input[1]), f(input[2]), f(input[3])), 0.0, 0.0, 0.0], [0.0; 4]],
            102 => {
                let frame = frame_from_normal(Vec3::new(f(input[1]), f(input[2]), f(input[3])));
                [frame.tangent.extend(0.0).to_array(), frame.bitangent.extend(0.0).to_array()]
            }
            _ => cpu_warp(Warp::of_input(input), input, table),
        })
        .collect()
}

/// Warps whose results come from comparisons, table lookups and single operations on exact
/// values, so no compiler freedom changes a bit (measured bit-identical on lavapipe). The
/// triangle warp is not among them: lavapipe rewrites 1 - b0 - b1 with b0 = 1 - s as s - b1.
fn exact(warp: Warp) -> bool {
    matches!(warp, Warp::DiskRejection | Warp::PiecewiseConstant | Warp::Discrete | Warp::Alias)
}

fn has_inverse(warp: Warp) -> bool {
    !matches!(warp, Warp::DiskRejection | Warp::Discrete | Warp::Alias)
}

/// Dimensions a warp's inverse recovers.
fn inverse_dimensions(warp: Warp) -> usize {
    if matches!(warp, Warp::Power(_) | Warp::PiecewiseConstant) { 1 } else { 2 }
}

/// Every warp tested, on a million of the device's samples (`seed` picks the input stream):
/// chi-squared against its own pdf (the naive polar map also against the uniform disk, which it
/// must fail), its inverse taking the device's own sample back to u, and, where `twin`, the
/// same samples as the CPU twin (bit for bit where `exact`; within 16 ulps where the shader
/// compiler may reassociate arithmetic or cos, sin, atan2 and pow round differently).
pub fn check_every_warp(sampling: Sampling, twin: bool, seed: u64) {
    let significance = super::chi2::corrected_significance(TESTED.len() as u32);
    let mut report = String::new();
    for warp in TESTED {
        let table = table_for(warp);
        let inputs = uniform_inputs(warp, 1_000_000, input_seed(warp) + seed);
        let outputs = sampling(&inputs, &table);
        let (mut worst, mut worst_round_trip) = (0.0f32, 0.0f32);
        for (input, [sample, inverse]) in inputs.iter().zip(&outputs) {
            if twin {
                let cpu = cpu_warp(warp, *input, &table)[0];
                if exact(warp) {
                    assert_eq!(sample.map(f32::to_bits), cpu.map(f32::to_bits), "{warp:?} input {input:x?}: device {sample:?} cpu {cpu:?}");
                }
                // Relative to the value's magnitude (at least 1): outputs are O(1), pdfs may be
                // large. The cosine hemisphere's z = sqrt(1 - r^2) (and its pdf z / pi) is
                // ill-conditioned at the rim: an ulp of r^2 moves z by ulp / (2 z), which the
                // comparison allows.
                for k in 0..4 {
                    let conditioning = if warp == Warp::CosineHemisphere && k >= 2 { 1.0f32.max(0.5 / cpu[2].max(1e-12)) } else { 1.0 };
                    worst = worst.max((sample[k] - cpu[k]).abs() / cpu[k].abs().max(1.0) / conditioning);
                }
            }
            // Away from the seams and the singular points where inverses are ill-conditioned.
            let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
            if has_inverse(warp) && u.iter().all(|x| (0.001..0.999).contains(x)) {
                for d in 0..inverse_dimensions(warp) {
                    worst_round_trip = worst_round_trip.max((inverse[d] - u[d]).abs());
                }
            }
        }
        // The WGSL compiler may reassociate and contract (lavapipe does) and transcendentals
        // round differently: 16 ulps of 1 bound what that does to a warp's output.
        assert!(worst <= 16.0 * f32::EPSILON, "{warp:?}: device and CPU samples differ by {worst:e}");
        assert!(worst_round_trip < 2e-5, "{warp:?}: the round trip is off by {worst_round_trip:e}");
        let samples: Vec<[f32; 4]> = outputs.iter().map(|o| o[0]).collect();
        if warp == Warp::DiskPolarNaive {
            assert!(chi2_of(warp, &samples, 1e-9, true).is_err(), "the naive polar map passed as uniform");
        }
        match chi2_of(warp, &samples, significance, false) {
            Ok(line) => report.push_str(&format!("{line}; difference from the CPU {worst:e}, round trip {worst_round_trip:e}\n")),
            Err(e) => panic!("{e}"),
        }
    }
    eprint!("{report}");
}

/// The counter-example: r = u crowds the centre. Against the uniform disk it must be rejected,
/// and decisively (p far below any level), while it passes against its own density.
pub fn check_naive_polar_map_is_not_uniform(sampling: Sampling) {
    let inputs = uniform_inputs(Warp::DiskPolarNaive, 100_000, input_seed(Warp::DiskPolarNaive));
    let outputs: Vec<[f32; 4]> = sampling(&inputs, &[0, 0]).iter().map(|o| o[0]).collect();
    let result = chi2_of(Warp::DiskPolarNaive, &outputs, 1e-9, true);
    assert!(result.is_err(), "the naive polar map passed as uniform: {result:?}");
}

/// sample -> invert returns u, away from the seams where the inverse is ambiguous (phi = 0, the
/// centre of a disk), for every warp with an inverse and a cone of 1 - cos = 1e-3.
pub fn check_inverses_undo_their_warps(sampling: Sampling) {
    for warp in [Warp::DiskPolarNaive, Warp::DiskPolar, Warp::DiskConcentric, Warp::Triangle, Warp::Power(2.5), Warp::PiecewiseConstant, Warp::Sphere, Warp::Hemisphere, Warp::CosineHemisphere, Warp::Cone(0.3), Warp::Cone(1e-3)] {
        let inputs = uniform_inputs(warp, 20_000, 2);
        let mut worst = 0.0f32;
        for (input, [_, inverse]) in inputs.iter().zip(sampling(&inputs, &table_for(warp))) {
            let u = [f32::from_bits(input[1]), f32::from_bits(input[2])];
            if u.iter().all(|x| (0.001..0.999).contains(x)) {
                for d in 0..inverse_dimensions(warp) {
                    worst = worst.max((inverse[d] - u[d]).abs());
                }
            }
        }
        // Transcendental round trips (atan2 after cos and sin, pow after pow) lose a few ulps of
        // the angle; 2e-5 of the unit square is well below any stratum.
        assert!(worst < 2e-5, "{warp:?}: round trip off by {worst}");
    }
}

/// 0, 1/2 and 1 - 2^-24 in each dimension: finite, a positive pdf, in the domain.
pub fn check_exact_edge_inputs(sampling: Sampling) {
    for warp in TESTED {
        let inputs = edge_inputs(warp);
        for (input, output) in inputs.iter().zip(sampling(&inputs, &table_for(warp))) {
            check_edge_result(warp, *input, output);
        }
    }
}

/// Candidates per accepted point are geometric with p = pi/4: mean 4/pi, variance (1-p)/p^2.
pub fn check_rejection_accepts_pi_over_four(sampling: Sampling) {
    let n = 1_000_000;
    let inputs = uniform_inputs(Warp::DiskRejection, n, input_seed(Warp::DiskRejection));
    let mean = sampling(&inputs, &[0, 0]).iter().map(|o| o[1][2] as f64).sum::<f64>() / n as f64;
    let p = std::f64::consts::FRAC_PI_4;
    let sigma = ((1.0 - p) / (p * p) / n as f64).sqrt();
    eprintln!("rejection: {mean:.4} candidates per point, acceptance rate {:.4} (pi/4 = {p:.4})", 1.0 / mean);
    assert!((mean - 1.0 / p).abs() < 5.0 * sigma, "mean candidates {mean}, expected {} +- {sigma}", 1.0 / p);
}

const LAST: f32 = 1.0 - 1.0 / 16_777_216.0; // 1 - 2^-24, the largest sample value

/// Hard cases (docs/hard-cases.md): the warps at their singular points and the helpers at
/// extreme inputs, with the answers exact where they can be; where `twin`, the helpers give the
/// CPU twin's answers too (bit for bit for 0, 1/2 and 1, within 2 ulps elsewhere).
pub fn check_singular_points(sampling: Sampling, twin: bool) {
    let run = |warp: Warp, us: &[[f32; 2]]| -> Vec<[[f32; 4]; 2]> { sampling(&us.iter().map(|&u| warp.input(u, 0)).collect::<Vec<_>>(), &[0, 0]) };
    // The concentric disk's centre maps to the centre, without 0/0; its corners stay on the disk.
    let centre = run(Warp::DiskConcentric, &[[0.5, 0.5]])[0];
    assert_eq!((centre[0][0], centre[0][1]), (0.0, 0.0));
    assert_eq!((centre[1][0], centre[1][1]), (0.5, 0.5), "the centre inverts to the centre");
    let corners = [[0.0, 0.0], [LAST, 0.0], [0.0, LAST], [LAST, LAST], [0.5, 0.0], [0.0, 0.5], [0.5, LAST]];
    for (u, [p, back]) in corners.iter().zip(run(Warp::DiskConcentric, &corners)) {
        assert!(p[..2].iter().all(|x| x.is_finite()) && p[0].hypot(p[1]) <= 1.0 + 1e-6, "u {u:?} -> {p:?}");
        assert!(back[..2].iter().all(|x| x.is_finite() && (0.0..1.0).contains(x)), "u {u:?} -> {p:?} -> {back:?}");
    }
    // u on the square's boundary maps to the cosine hemisphere's rim: z = 0, a direction in the
    // surface, of density 0 (shading ends a path on a BSDF sample of pdf 0 rather than divide).
    let rim = [[0.0, 0.3], [0.0, 0.0], [0.5, 0.0], [0.7, 0.0]];
    for (u, [w, _]) in rim.iter().zip(run(Warp::CosineHemisphere, &rim)) {
        let w = Vec3::from_slice(&w[..3]);
        assert!(w.is_finite() && (w.length() - 1.0).abs() < 1e-6, "u {u:?} -> {w}");
        assert!(w.z.abs() < 1e-3, "u {u:?} lands on the rim: {w}");
    }
    for (u, [w, _]) in rim.iter().zip(run(Warp::CosineHemisphere, &rim)) {
        if w[2] == 0.0 {
            assert_eq!(w[3], 0.0, "u {u:?}: a rim direction has density 0");
        }
    }
    // Cones of sin^2(theta_max) = 1e-8 and 1e-14: 1 - cos(theta_max) from sin^2 / (1 + cos),
    // without cancellation; and 1 - cos = 1e-12 given directly (the naive 1 - cos rounds to 0).
    for sin2 in [1e-8f32, 1e-14] {
        let cos_max = (1.0 - sin2).sqrt();
        let one_minus_cos_max = sin2 / (1.0 + cos_max);
        assert!(one_minus_cos_max > 0.0, "the naive 1 - cos would round to {}", 1.0 - cos_max);
        let us = [[0.0, 0.0], [0.5, 0.5], [LAST, LAST], [0.25, 0.75]];
        for (u, [w, back]) in us.iter().zip(run(Warp::Cone(one_minus_cos_max), &us)) {
            assert!(w[3].is_finite() && w[3] > 0.0, "sin^2 {sin2}: pdf {}", w[3]);
            let sin_theta = w[0].hypot(w[1]);
            assert!(w.iter().all(|x| x.is_finite()) && sin_theta * sin_theta <= sin2 * 1.0001, "sin^2 {sin2}: u {u:?} -> {w:?}");
            assert!((back[0] - u[0]).abs() < 1e-3, "sin^2 {sin2}: u {u:?} inverts to {back:?}");
        }
    }
    let one_minus_cos_max = 1e-12f32;
    let sin_max = (one_minus_cos_max * (2.0 - one_minus_cos_max)).sqrt();
    let inputs = uniform_inputs(Warp::Cone(one_minus_cos_max), 10_000, 3);
    for (input, [w, inverse]) in inputs.iter().zip(sampling(&inputs, &[0, 0])) {
        let sin_theta = w[0].hypot(w[1]);
        assert!(sin_theta <= sin_max * (1.0 + 1e-5), "outside the cone: sin theta {sin_theta} > {sin_max}");
        assert!(w[3].is_finite() && w[3] > 0.0);
        let u0 = f32::from_bits(input[1]);
        assert!((inverse[0] - u0).abs() < 1e-3, "the inverse recovers u0 ({} vs {u0})", inverse[0]);
    }

    // Equal, or both NaN, or within 2 ulps where the shader compiler may contract (never for
    // the exact answers 0, 0.5 and 1, which must match bit for bit).
    let agrees = |device: f32, cpu: f32| device.to_bits() == cpu.to_bits() || (device.is_nan() && cpu.is_nan()) || (![0.0, 0.5, 1.0].contains(&cpu) && (device - cpu).abs() <= 2.0 * f32::EPSILON * cpu.abs());
    // The power heuristic: a^2 would overflow f32 at 1e20; the ratio form does not.
    let pairs: Vec<[u32; 4]> = EXTREME_PDF_PAIRS.iter().map(|&(a, b)| [100, a.to_bits(), b.to_bits(), 0]).collect();
    let heuristic: Vec<f32> = sampling(&pairs, &[0, 0]).iter().map(|o| o[0][0]).collect();
    let expected = [Some(1.0), None, Some(0.5), Some(0.5), Some(1.0), Some(0.0), Some(0.0), Some(1.0), Some(0.0), Some(1.0)];
    for ((&(a, b), &w), expected) in EXTREME_PDF_PAIRS.iter().zip(&heuristic).zip(expected) {
        match expected {
            Some(1.0) if a == 1e20 => assert!((w - 1.0).abs() < 1e-6, "power heuristic of ({a}, {b}): {w}"),
            Some(e) => assert_eq!(w, e, "power heuristic of ({a}, {b})"),
            None => assert!(w < 1e-30, "power heuristic of ({a}, {b}): {w}"),
        }
        if twin {
            let cpu = power_heuristic(a, b);
            assert!(agrees(w, cpu), "power heuristic of ({a}, {b}): device {w}, CPU {cpu}");
        }
    }
    // The two weights of one pair sum to 1.
    let sums: Vec<[u32; 4]> = [(1.0f32, 2.0f32), (1e-30, 1e-29), (3e10, 7e9)].iter().flat_map(|&(a, b)| [[100, a.to_bits(), b.to_bits(), 0], [100, b.to_bits(), a.to_bits(), 0]]).collect();
    for pair in sampling(&sums, &[0, 0]).chunks(2) {
        assert!((pair[0][0][0] + pair[1][0][0] - 1.0).abs() < 1e-6, "the weights of one pair sum to 1: {pair:?}");
    }
    // Area to solid angle: either side of the surface; singular or overflowing densities are
    // rejected (0), never infinite.
    let conversions: Vec<[u32; 4]> = SINGULAR_AREA_CONVERSIONS.iter().map(|&(p, d2, c)| [101, p.to_bits(), d2.to_bits(), c.to_bits()]).collect();
    for (k, (&(p, d2, c), out)) in SINGULAR_AREA_CONVERSIONS.iter().zip(sampling(&conversions, &[0, 0])).enumerate() {
        let expected = if k < 2 { 36.0 } else { 0.0 };
        assert_eq!(out[0][0], expected, "area to solid angle of ({p}, {d2}, {c})");
        if twin {
            let cpu = area_to_solid_angle_pdf(p, d2, c);
            assert!(agrees(out[0][0], cpu), "area to solid angle of ({p}, {d2}, {c}): device {}, CPU {cpu}", out[0][0]);
        }
    }
    // Orthonormal frames near the negative pole.
    let normals = hard_normals();
    let frames: Vec<[u32; 4]> = normals.iter().map(|n| [102, n.x.to_bits(), n.y.to_bits(), n.z.to_bits()]).collect();
    for (n, [tangent, bitangent]) in normals.iter().zip(sampling(&frames, &[0, 0])) {
        check_frame(*n, Vec3::from_slice(&tangent[..3]), Vec3::from_slice(&bitangent[..3]));
    }
}
