//! Twin of `shaders/lib/distribution.wgsl`: sampling the tables of `device_data::distributions`, read
//! from the same words.

use super::rng::ONE_MINUS_EPSILON;

/// Word `i` of the distributions' words as an f32 (WGSL: the texture's word).
pub fn distribution_f32(words: &[u32], i: u32) -> f32 {
    f32::from_bits(words[i as usize])
}

pub fn search_cdf(words: &[u32], cdf: u32, n: u32, u: f32) -> u32 {
    let (mut lo, mut hi) = (0u32, n);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if distribution_f32(words, cdf + mid) <= u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteSample {
    pub index: u32,
    pub probability: f32,
}

pub fn sample_discrete(words: &[u32], table: u32, u: f32) -> DiscreteSample {
    let n = words[table as usize];
    let i = search_cdf(words, table + 1, n, u);
    DiscreteSample { index: i, probability: discrete_probability(words, table, i) }
}

pub fn discrete_probability(words: &[u32], table: u32, i: u32) -> f32 {
    distribution_f32(words, table + 2 + i) - distribution_f32(words, table + 1 + i)
}

pub fn sample_alias(words: &[u32], table: u32, u: [f32; 2]) -> DiscreteSample {
    let n = words[table as usize];
    let i = ((u[0] * n as f32) as u32).min(n - 1);
    let entry = table + 1 + 3 * i;
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // as in the shader: a NaN threshold takes the alias
    let chosen = if !(u[1] < distribution_f32(words, entry)) { words[entry as usize + 1] } else { i };
    DiscreteSample { index: chosen, probability: alias_probability(words, table, chosen) }
}

pub fn alias_probability(words: &[u32], table: u32, i: u32) -> f32 {
    distribution_f32(words, table + 3 + 3 * i)
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiecewiseSample {
    pub x: f32,
    pub pdf: f32,
    pub piece: u32,
}

pub fn sample_piecewise_constant(words: &[u32], table: u32, u: f32) -> PiecewiseSample {
    let n = words[table as usize];
    let func = table + 2;
    let cdf = func + n;
    let i = search_cdf(words, cdf, n, u);
    let lo = distribution_f32(words, cdf + i);
    let width = distribution_f32(words, cdf + i + 1) - lo;
    let mut du = u - lo;
    if width > 0.0 {
        du /= width;
    }
    let integral = distribution_f32(words, table + 1);
    let pdf = if integral > 0.0 { distribution_f32(words, func + i) / integral } else { 1.0 };
    PiecewiseSample { x: ((i as f32 + du) / n as f32).min(ONE_MINUS_EPSILON), pdf, piece: i }
}

pub fn piecewise_constant_pdf(words: &[u32], table: u32, x: f32) -> f32 {
    let n = words[table as usize];
    if !(0.0..1.0).contains(&x) {
        return 0.0;
    }
    let integral = distribution_f32(words, table + 1);
    let i = ((x * n as f32) as u32).min(n - 1);
    if integral > 0.0 { distribution_f32(words, table + 2 + i) / integral } else { 1.0 }
}

pub fn invert_piecewise_constant(words: &[u32], table: u32, x: f32) -> f32 {
    let n = words[table as usize];
    let cdf = table + 2 + n;
    let i = ((x * n as f32) as u32).min(n - 1);
    let lo = distribution_f32(words, cdf + i);
    let width = distribution_f32(words, cdf + i + 1) - lo;
    lo + (x * n as f32 - i as f32) * width
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piecewise2dSample {
    pub uv: [f32; 2],
    pub pdf: f32,
    pub texel: [u32; 2],
}

pub fn piecewise_2d_conditional(words: &[u32], table: u32, row: u32) -> u32 {
    let (width, height) = (words[table as usize], words[table as usize + 1]);
    table + 2 + (2 * height + 3) + row * (2 * width + 3)
}

pub fn sample_piecewise_constant_2d(words: &[u32], table: u32, u: [f32; 2]) -> Piecewise2dSample {
    let row = sample_piecewise_constant(words, table + 2, u[1]);
    let column = sample_piecewise_constant(words, piecewise_2d_conditional(words, table, row.piece), u[0]);
    Piecewise2dSample { uv: [column.x, row.x], pdf: row.pdf * column.pdf, texel: [column.piece, row.piece] }
}

pub fn piecewise_constant_2d_pdf(words: &[u32], table: u32, uv: [f32; 2]) -> f32 {
    let height = words[table as usize + 1];
    if !(0.0..1.0).contains(&uv[1]) {
        return 0.0;
    }
    let row = ((uv[1] * height as f32) as u32).min(height - 1);
    piecewise_constant_pdf(words, table + 2, uv[1]) * piecewise_constant_pdf(words, piecewise_2d_conditional(words, table, row), uv[0])
}
