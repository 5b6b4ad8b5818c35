//! The GGX lobe's directional albedo, tabulated on the host in f64 for the energy-preserving
//! materials (`shaders/lib/bsdf.wgsl` and its twin `cpu::bsdf` read the same words). After Kulla
//! and Conty, "Revisiting Physically Based Shading at Imageworks" (SIGGRAPH 2017 course):
//! - E(mu, alpha): the integral of D G / (4 mu_o mu_i) mu_i over the hemisphere (Fresnel 1),
//!   which the multiple-scattering lobe tops up to 1;
//! - E_w(mu, alpha): the same weighted by Schlick's (1 - wo.h)^5, so that a Schlick coat of
//!   reflectance f0 and strength s has the albedo s (f0 E + (1 - f0) E_w), exactly, for any f0;
//! - their cosine-weighted averages over mu, 2 times the integral of E(mu) mu;
//! - for the interface of a solid dielectric, seen from outside (eta = ior) and from inside
//!   (1 / ior), the albedo of reflection and refraction together, E(mu, alpha, ior) with the
//!   exact Fresnel and E_t(mu, alpha, ior) with none, and their averages, which the dielectric
//!   multiple-scattering lobe tops up to 1 (`glass_albedo`).
//!
//! The entries are computed by `cargo xtask albedo-tables` into the checked-in
//! `albedo_tables.txt` and `glass_albedo_tables.txt` (minutes of quadrature; tests/cpu/bsdf.rs
//! recomputes some of them).
//! Layout of the words, from the table's first word (a multiple of four: it is read a texel at a
//! time):
//! - for each of ROUGHNESS_STEPS rows k and each of COSINE_STEPS - 1 columns j, one texel
//!   (E, E_w at column j, E, E_w at column j + 1): a lookup in mu reads one texel per row;
//! - then for each row but the last, one texel (the averages of row k, those of row k + 1);
//! - then, at GLASS_TABLE, for each side (outside, inside), each of GLASS_IOR_STEPS indices and
//!   each of GLASS_ROUGHNESS_STEPS rows, GLASS_COSINE_STEPS - 1 texels of (E, E_t) pairs as
//!   above; for each side and index, GLASS_ROUGHNESS_STEPS - 1 texels of the averages of row k
//!   and k + 1; for each index but the last, one texel (F_avg at it, F_avg at the next, 0, 0),
//!   the average Fresnel reflectance from outside;
//! - then, at MULTIPLE_SCATTERING_TABLE, the density that samples the multiple-scattering lobe:
//!   a piecewise-constant 2D table (`device_data::distributions`) whose row k, over x = sqrt(mu_i) in
//!   the columns' intervals, follows (1 - E(mu_i)) mu_i, the lobe's shape in wi times the cosine.

use crate::device_data::distributions::piecewise_constant_2d_words;
use std::sync::OnceLock;

/// GGX's alpha = roughness^2 is kept at or above this (`shaders/lib/bsdf.wgsl`'s MIN_ALPHA; its
/// twin `cpu::bsdf` reads this one): a perfect mirror's delta lobe fits no f32.
pub const MIN_ALPHA: f32 = 1e-3;

/// Rows: roughness k / (ROUGHNESS_STEPS - 1).
pub const ROUGHNESS_STEPS: usize = 65;
/// Columns: mu = (j / (COSINE_STEPS - 1))^2, closer together at grazing angles, where a smooth
/// lobe starts to fall below the horizon and the albedo turns fastest.
pub const COSINE_STEPS: usize = 65;
/// Cells per axis of the visible normals' square of samples.
pub const QUADRATURE: usize = 256;
/// The same for the glass table.
pub const GLASS_QUADRATURE: usize = 128;
/// How many times a cell that the horizon cuts is halved.
const REFINEMENTS: u32 = 6;
/// The smallest cosine of wo the entries are computed at: at mu = 0 itself the visible normals
/// are undefined, and the albedo's limit is reached well before this.
const MIN_COSINE: f64 = 1e-4;

/// The glass table's indices of refraction: ior = (1 + g) / (1 - g) at g = sqrt(f0) = i / 40,
/// from 1 to 3 (f0 = 0.25); glTF's default 1.5 (g = 0.2) is one of them.
pub const GLASS_IOR_STEPS: usize = 21;
const GLASS_IOR_SPACING: f64 = 0.025;
/// Its rows (roughness) and columns (sqrt(mu)), fewer than the reflection table's: a solid's
/// losses are smallest where that table needs its resolution, near smooth and grazing.
pub const GLASS_ROUGHNESS_STEPS: usize = 33;
pub const GLASS_COSINE_STEPS: usize = 33;

/// Where the glass table starts, from the table's first word.
pub const GLASS_TABLE: usize = 4 * (ROUGHNESS_STEPS * (COSINE_STEPS - 1) + ROUGHNESS_STEPS - 1);
const GLASS_ROWS: usize = 2 * GLASS_IOR_STEPS * GLASS_ROUGHNESS_STEPS;
const GLASS_WORDS: usize = 4 * (GLASS_ROWS * (GLASS_COSINE_STEPS - 1) + 2 * GLASS_IOR_STEPS * (GLASS_ROUGHNESS_STEPS - 1) + GLASS_IOR_STEPS - 1);
/// Where the sampling table starts, from the table's first word.
pub const MULTIPLE_SCATTERING_TABLE: usize = GLASS_TABLE + GLASS_WORDS;
/// The share of the cosine mixed into the sampling density, so that it covers every direction
/// where the lobe has weight (at a roughness between two rows, or where a row's E rounds to 1).
const COSINE_SHARE: f64 = 1e-3;

/// The words of the table, built once from the checked-in file.
pub fn albedo_table_words() -> &'static [u32] {
    static WORDS: OnceLock<Vec<u32>> = OnceLock::new();
    WORDS.get_or_init(|| {
        let reflection = parse_table(include_str!("albedo_tables.txt"), ROUGHNESS_STEPS, COSINE_STEPS).expect("src/device_data/albedo_tables.txt is well formed (tests/cpu/bsdf.rs)");
        let glass = parse_table(include_str!("glass_albedo_tables.txt"), GLASS_ROWS, GLASS_COSINE_STEPS).expect("src/device_data/glass_albedo_tables.txt is well formed (tests/cpu/bsdf.rs)");
        table_words(&reflection, &glass)
    })
}

/// The roughness and cosine of the table's entry (k, j).
pub fn table_point(k: usize, j: usize) -> (f64, f64) {
    let x = j as f64 / (COSINE_STEPS - 1) as f64;
    (k as f64 / (ROUGHNESS_STEPS - 1) as f64, x * x)
}

/// The entry (E, E_w) of row k, column j, computed afresh.
pub fn table_entry(k: usize, j: usize) -> [f64; 2] {
    let (roughness, mu) = table_point(k, j);
    // Clamped to the albedo's bounds against the quadrature's rounding (1e-6 over 1 when smooth).
    ggx_albedo(ggx_alpha(roughness), mu.max(MIN_COSINE)).map(|e| e.clamp(0.0, 1.0))
}

/// A table's rows of (E, E_w) or (E, E_t) pairs.
pub type Table = Vec<Vec<[f64; 2]>>;

/// The glass table's row: its side (0 outside, 1 inside), index of refraction and roughness.
pub fn glass_row(side: usize, i: usize, k: usize) -> usize {
    (side * GLASS_IOR_STEPS + i) * GLASS_ROUGHNESS_STEPS + k
}

/// The index of refraction of the glass table's index i.
pub fn glass_ior(i: usize) -> f64 {
    let g = i as f64 * GLASS_IOR_SPACING;
    (1.0 + g) / (1.0 - g)
}

/// The glass entry (E, E_t) of row `glass_row(side, i, k)`, column j, computed afresh.
pub fn glass_table_entry(side: usize, i: usize, k: usize, j: usize) -> [f64; 2] {
    let (roughness, mu) = glass_table_point(k, j);
    let eta = if side == 0 { glass_ior(i) } else { 1.0 / glass_ior(i) };
    glass_albedo(ggx_alpha(roughness), mu.max(MIN_COSINE), eta).map(|e| e.clamp(0.0, 1.0))
}

/// The roughness and cosine of the glass table's entry (k, j).
pub fn glass_table_point(k: usize, j: usize) -> (f64, f64) {
    let x = j as f64 / (GLASS_COSINE_STEPS - 1) as f64;
    (k as f64 / (GLASS_ROUGHNESS_STEPS - 1) as f64, x * x)
}

/// Every entry of the reflection table and of the glass table, row by row, computed afresh on
/// every core.
pub fn compute_tables() -> (Table, Table) {
    use rayon::prelude::*;
    let reflection = (0..ROUGHNESS_STEPS).into_par_iter().map(|k| (0..COSINE_STEPS).map(|j| table_entry(k, j)).collect()).collect();
    let glass = (0..GLASS_ROWS)
        .into_par_iter()
        .map(|row| {
            let (side, i, k) = (row / (GLASS_IOR_STEPS * GLASS_ROUGHNESS_STEPS), row / GLASS_ROUGHNESS_STEPS % GLASS_IOR_STEPS, row % GLASS_ROUGHNESS_STEPS);
            (0..GLASS_COSINE_STEPS).map(|j| glass_table_entry(side, i, k, j)).collect()
        })
        .collect();
    (reflection, glass)
}

/// The reflection table file's text: two comment lines, then one line per row of `E E_w` pairs.
pub fn albedo_table_text(table: &[Vec<[f64; 2]>]) -> String {
    let header = format!(
        "# GGX directional albedo (E, E_w) for src/device_data/albedo_tables.rs, written by `cargo xtask albedo-tables`.\n\
         # {ROUGHNESS_STEPS} rows (roughness k / {}), {COSINE_STEPS} pairs each (mu = (j / {})^2), {QUADRATURE}^2 quadrature cells.\n",
        ROUGHNESS_STEPS - 1,
        COSINE_STEPS - 1
    );
    table_text(header, table)
}

/// The glass table file's text: three comment lines, then one line per row of `E E_t` pairs.
pub fn glass_table_text(table: &[Vec<[f64; 2]>]) -> String {
    let header = format!(
        "# GGX dielectric interface albedo (E, E_t) for src/device_data/albedo_tables.rs, written by `cargo xtask albedo-tables`.\n\
         # Rows: from outside (eta = ior), then from inside (1 / ior), for ior = (1 + g) / (1 - g), g = i * {GLASS_IOR_SPACING}, i < {GLASS_IOR_STEPS},\n\
         # each for roughness k / {}; {GLASS_COSINE_STEPS} pairs each (mu = (j / {})^2), {GLASS_QUADRATURE}^2 quadrature cells.\n",
        GLASS_ROUGHNESS_STEPS - 1,
        GLASS_COSINE_STEPS - 1
    );
    table_text(header, table)
}

fn table_text(mut text: String, table: &[Vec<[f64; 2]>]) -> String {
    for row in table {
        let pairs: Vec<String> = row.iter().map(|e| format!("{:.8} {:.8}", e[0], e[1])).collect();
        text += &pairs.join(" ");
        text.push('\n');
    }
    text
}

/// What is wrong with a table file.
#[derive(Debug, thiserror::Error)]
#[error("albedo table: {0}")]
pub struct TableError(String);

/// The `rows` rows of `columns` pairs of a table file, or what is wrong with it.
pub fn parse_table(text: &str, row_count: usize, columns: usize) -> Result<Table, TableError> {
    let rows: Table = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .enumerate()
        .map(|(k, line)| {
            let values: Vec<f64> = line.split_whitespace().map(|v| v.parse::<f64>().map_err(|e| TableError(format!("row {k}: {v:?}: {e}")))).collect::<Result<_, _>>()?;
            if values.len() != 2 * columns || values.iter().any(|v| !(0.0..=1.0).contains(v)) {
                return Err(TableError(format!("row {k}: {} values, not {} in [0, 1]", values.len(), 2 * columns)));
            }
            Ok(values.chunks(2).map(|p| [p[0], p[1]]).collect())
        })
        .collect::<Result<_, _>>()?;
    if rows.len() != row_count {
        return Err(TableError(format!("{} rows, not {row_count}", rows.len())));
    }
    Ok(rows)
}

fn table_words(rows: &[Vec<[f64; 2]>], glass: &[Vec<[f64; 2]>]) -> Vec<u32> {
    let mut words = Vec::with_capacity(MULTIPLE_SCATTERING_TABLE);
    push_texels(&mut words, rows, ROUGHNESS_STEPS);
    push_texels(&mut words, glass, GLASS_ROUGHNESS_STEPS);
    let fresnel: Vec<f64> = (0..GLASS_IOR_STEPS).map(|i| fresnel_average(glass_ior(i))).collect();
    for pair in fresnel.windows(2) {
        push_texel(&mut words, [pair[0], pair[1]], [0.0, 0.0]);
    }
    debug_assert_eq!(words.len(), MULTIPLE_SCATTERING_TABLE);
    let columns = COSINE_STEPS - 1;
    let mut density = Vec::with_capacity(ROUGHNESS_STEPS * columns);
    for row in rows {
        density.extend((0..columns).map(|j| over_column(j, columns, |x| {
            let t = x * columns as f64 - j as f64;
            (1.0 - (row[j][0] + (row[j + 1][0] - row[j][0]) * t) + COSINE_SHARE) * x * x * x
        })));
    }
    words.extend(piecewise_constant_2d_words(&density, columns, ROUGHNESS_STEPS));
    words
}

/// A table's texels, a pair of columns each, then for each run of `run` rows (one roughness
/// axis) the texels of their averages, a pair of rows each.
fn push_texels(words: &mut Vec<u32>, table: &[Vec<[f64; 2]>], run: usize) {
    for row in table {
        for pair in row.windows(2) {
            push_texel(words, pair[0], pair[1]);
        }
    }
    for rows in table.chunks(run) {
        let averages: Vec<[f64; 2]> = rows.iter().map(|row| cosine_average(row)).collect();
        for pair in averages.windows(2) {
            push_texel(words, pair[0], pair[1]);
        }
    }
}

fn push_texel(words: &mut Vec<u32>, a: [f64; 2], b: [f64; 2]) {
    words.extend([a[0], a[1], b[0], b[1]].map(|x| (x as f32).to_bits()));
}

/// The average Fresnel reflectance of a smooth interface seen from outside, 2 times the integral
/// of F(mu, ior) mu over mu, by 4096 midpoints (F is smooth there: no total internal reflection).
pub fn fresnel_average(ior: f64) -> f64 {
    let n = 4096;
    (0..n).map(|j| (j as f64 + 0.5) / n as f64).map(|mu| 2.0 * fresnel_dielectric(mu, ior) * mu / n as f64).sum()
}

/// The integral of a quintic or lower over column j of `columns`' interval of x, by three
/// Gauss-Legendre points.
fn over_column(j: usize, columns: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = 1.0 / columns as f64;
    let nodes = [(-(0.6f64).sqrt(), 5.0 / 9.0), (0.0, 8.0 / 9.0), ((0.6f64).sqrt(), 5.0 / 9.0)];
    nodes.iter().map(|&(node, weight)| 0.5 * h * weight * f((j as f64 + 0.5 * (1.0 + node)) * h)).sum()
}

/// 2 times the integral of a row's (E, E_w)(mu) mu over mu in [0, 1], exactly as the lookups
/// interpolate it (linearly in x = sqrt(mu) between columns): the base's albedo scaling divides
/// by 1 minus this, and returns exactly what the coat leaves only if it integrates what the
/// lookups return. With mu = x^2 the integral is 4 times that of E(x) x^3 dx, a quartic on each
/// column's interval, which three Gauss-Legendre points integrate exactly.
pub fn cosine_average(row: &[[f64; 2]]) -> [f64; 2] {
    let columns = (row.len() - 1) as f64;
    let average = |c: usize| {
        let sum: f64 = (0..row.len() - 1).map(|j| over_column(j, row.len() - 1, |x| (row[j][c] + (row[j + 1][c] - row[j][c]) * (x * columns - j as f64)) * x * x * x)).sum();
        4.0 * sum
    };
    [average(0), average(1)]
}

/// `cpu::bsdf::ggx_alpha` in f64.
fn ggx_alpha(roughness: f64) -> f64 {
    (roughness * roughness).max(MIN_ALPHA as f64)
}

/// (E, E_w) at wo = (sqrt(1 - mu^2), 0, mu): with visible normals h drawn by Heitz's map (JCGT
/// 2018), f cos / pdf = G1(wi) for the separable Smith term, so E is the mean of G1(wi) over the
/// square of samples, wi below the surface counting 0.
pub fn ggx_albedo(alpha: f64, mu: f64) -> [f64; 2] {
    visible_normal_quadrature(alpha, mu, QUADRATURE, |wo, h| {
        let o_h = dot(wo, h);
        let wi_z = 2.0 * o_h * h[2] - wo[2];
        if wi_z <= 0.0 {
            return (0, [0.0, 0.0]);
        }
        let g1 = smith_g1(alpha, wi_z);
        (1, [g1, g1 * (1.0 - o_h).clamp(0.0, 1.0).powi(5)])
    })
}

/// A smooth solid's interface seen from wo's side, eta the far side's index over the near
/// side's: (E, E_t) at wo = (sqrt(1 - mu^2), 0, mu), the single-scattering albedo of the rough
/// interface, reflection and refraction together (as Walter et al.'s BTDF carries energy: f
/// |cos| eta^2 / pdf = (1 - F) G1(wi) for a refracted visible normal h), with the exact Fresnel
/// F(wo.h) (E) and with none (E_t: everything refracts where it can), so that a Fresnel scaled by
/// KHR_materials_specular's s has the albedo s E + (1 - s) E_t. Total internal reflection
/// reflects everything.
pub fn glass_albedo(alpha: f64, mu: f64, eta: f64) -> [f64; 2] {
    visible_normal_quadrature(alpha, mu, GLASS_QUADRATURE, |wo, h| {
        let o_h = dot(wo, h);
        let reflected_z = 2.0 * o_h * h[2] - wo[2];
        let reflected = if reflected_z > 0.0 { smith_g1(alpha, reflected_z) } else { 0.0 };
        let sin2_t = (1.0 - o_h * o_h).max(0.0) / (eta * eta);
        if sin2_t >= 1.0 {
            return (4 | (reflected_z > 0.0) as u8, [reflected, 0.0]);
        }
        let cos_t = (1.0 - sin2_t).sqrt();
        let refracted_z = -wo[2] / eta + (o_h / eta - cos_t) * h[2];
        let refracted = if refracted_z < 0.0 { smith_g1(alpha, -refracted_z) } else { 0.0 };
        let f = fresnel_dielectric(o_h, eta);
        ((reflected_z > 0.0) as u8 | (2 * (refracted_z < 0.0) as u8), [f * reflected + (1.0 - f) * refracted, refracted])
    })
}

/// `cpu::bsdf::fresnel_dielectric` in f64.
pub fn fresnel_dielectric(cos_i: f64, eta: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    0.5 * (parallel * parallel + perpendicular * perpendicular)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The mean over the square of visible-normal samples at wo = (sqrt(1 - mu^2), 0, mu) of the two
/// weights that `at` returns for wo and a visible normal h, with the discrete state of the
/// scattered directions (which sides of the horizon they are on, whether they exist). Midpoints
/// of a `cells`^2 grid, and where the state changes across a cell (between its corners), of its
/// quarters, recursively: the cut would otherwise leave an error of the order of one cell along it.
fn visible_normal_quadrature(alpha: f64, mu: f64, cells: usize, at: impl Fn([f64; 3], [f64; 3]) -> (u8, [f64; 2])) -> [f64; 2] {
    let wo = [(1.0 - mu * mu).max(0.0).sqrt(), 0.0, mu];
    let at = |t: [f64; 2]| {
        // The disk's radius sqrt(u0) = sin(theta), theta = t0 pi / 2: the hemisphere's rim, where
        // the map's height sqrt(1 - r^2) has an infinite slope, becomes smooth in theta; du0 =
        // (pi / 2) sin(2 theta) dt0.
        let theta = 0.5 * std::f64::consts::PI * t[0];
        let jacobian = 0.5 * std::f64::consts::PI * (2.0 * theta).sin();
        let (state, w) = at(wo, sample_visible_normal(alpha, wo, [theta.sin().powi(2), t[1]]));
        (state, [w[0] * jacobian, w[1] * jacobian])
    };
    fn cell(at: &dyn Fn([f64; 2]) -> (u8, [f64; 2]), u: [f64; 2], size: f64, depth: u32) -> [f64; 2] {
        let state = |d: [f64; 2]| at([(u[0] + d[0] * size).min(1.0), (u[1] + d[1] * size).min(1.0)]).0;
        let corners = [state([0.0, 0.0]), state([1.0, 0.0]), state([0.0, 1.0]), state([1.0, 1.0])];
        if depth == 0 || corners.iter().all(|&c| c == corners[0]) {
            let w = at([u[0] + 0.5 * size, u[1] + 0.5 * size]).1;
            return [w[0] * size * size, w[1] * size * size];
        }
        let half = 0.5 * size;
        let mut sum = [0.0; 2];
        for d in [[0.0, 0.0], [half, 0.0], [0.0, half], [half, half]] {
            let w = cell(at, [u[0] + d[0], u[1] + d[1]], half, depth - 1);
            sum = [sum[0] + w[0], sum[1] + w[1]];
        }
        sum
    }
    let size = 1.0 / cells as f64;
    let mut sum = [0.0; 2];
    for a in 0..cells {
        for b in 0..cells {
            let w = cell(&at, [a as f64 * size, b as f64 * size], size, REFINEMENTS);
            sum = [sum[0] + w[0], sum[1] + w[1]];
        }
    }
    sum
}

fn smith_g1(alpha: f64, n_x: f64) -> f64 {
    let a2 = alpha * alpha;
    2.0 * n_x / (n_x + (a2 + (1.0 - a2) * n_x * n_x).sqrt())
}

/// `cpu::bsdf::sample_ggx_visible_normal` in f64.
fn sample_visible_normal(alpha: f64, wo: [f64; 3], u: [f64; 2]) -> [f64; 3] {
    let normalize = |v: [f64; 3]| {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        [v[0] / l, v[1] / l, v[2] / l]
    };
    let vh = normalize([alpha * wo[0], alpha * wo[1], wo[2]]);
    let lensq = vh[0] * vh[0] + vh[1] * vh[1];
    let t1 = if lensq > 0.0 { [-vh[1] / lensq.sqrt(), vh[0] / lensq.sqrt(), 0.0] } else { [1.0, 0.0, 0.0] };
    let t2 = [vh[1] * t1[2] - vh[2] * t1[1], vh[2] * t1[0] - vh[0] * t1[2], vh[0] * t1[1] - vh[1] * t1[0]];
    let r = u[0].sqrt();
    let phi = std::f64::consts::TAU * u[1];
    let p1 = r * phi.cos();
    let s = 0.5 * (1.0 + vh[2]);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * r * phi.sin();
    let p3 = (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    let nh = [p1 * t1[0] + p2 * t2[0] + p3 * vh[0], p1 * t1[1] + p2 * t2[1] + p3 * vh[1], p1 * t1[2] + p2 * t2[2] + p3 * vh[2]];
    normalize([alpha * nh[0], alpha * nh[1], nh[2].max(0.0)])
}
