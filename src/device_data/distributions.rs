//! Discrete and piecewise-constant distributions, built on the host in f64 and flattened into
//! 32-bit words that `shaders/lib/distribution.wgsl` and its twin `cpu::distribution` read (the
//! same words on both devices). Layouts, from a table's first word:
//! - discrete CDF: n, then n + 1 CDF values (f32) from 0 to exactly 1;
//! - alias table: n, then n triples (threshold f32, alias u32, probability f32);
//! - piecewise-constant 1D on [0, 1): n, integral (f32), n function values, n + 1 CDF values.

/// Weights that sum to nothing: no distribution can be built from them.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("all {count} weights are zero, negative or not finite: there is nothing to sample")]
pub struct NoWeight {
    pub count: usize,
}

/// Running sums of the weights (negative and non-finite weights count as zero), in f64, divided
/// by their total and stored as f32 ending at exactly 1.
pub fn normalized_cdf(weights: &[f64]) -> Result<Vec<f32>, NoWeight> {
    let clean = |w: f64| if w.is_finite() && w > 0.0 { w } else { 0.0 };
    let total: f64 = weights.iter().map(|&w| clean(w)).sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(NoWeight { count: weights.len() });
    }
    let mut cdf = Vec::with_capacity(weights.len() + 1);
    let mut sum = 0.0f64;
    cdf.push(0.0);
    for &w in weights {
        sum += clean(w);
        cdf.push((sum / total) as f32);
    }
    *cdf.last_mut().unwrap() = 1.0;
    Ok(cdf)
}

/// A discrete distribution sampled by binary search in its CDF.
pub fn discrete_cdf_words(weights: &[f64]) -> Result<Vec<u32>, NoWeight> {
    let cdf = normalized_cdf(weights)?;
    Ok(std::iter::once(weights.len() as u32).chain(cdf.iter().map(|c| c.to_bits())).collect())
}

/// Walker's alias method with Vose's construction ("A Linear Algorithm for Generating Random
/// Numbers with a Given Distribution", 1991), in f64: one uniform picks an entry, a second
/// decides between it and its alias. Entries of zero weight are never returned.
pub fn alias_table_words(weights: &[f64]) -> Result<Vec<u32>, NoWeight> {
    let n = weights.len();
    let clean: Vec<f64> = weights.iter().map(|&w| if w.is_finite() && w > 0.0 { w } else { 0.0 }).collect();
    let total: f64 = clean.iter().sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(NoWeight { count: n });
    }
    let mut scaled: Vec<f64> = clean.iter().map(|w| w * n as f64 / total).collect();
    let mut threshold = vec![1.0f64; n];
    let mut alias: Vec<u32> = (0..n as u32).collect();
    let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| scaled[i] < 1.0);
    while let (Some(&s), Some(&l)) = (small.last(), large.last()) {
        small.pop();
        large.pop();
        threshold[s] = scaled[s];
        alias[s] = l as u32;
        scaled[l] = (scaled[l] + scaled[s]) - 1.0;
        if scaled[l] < 1.0 { small.push(l) } else { large.push(l) }
    }
    // What is left has scaled weight 1 up to rounding, except that a zero weight must never be
    // kept: send it to an entry that has weight.
    let some_weighted = clean.iter().position(|&w| w > 0.0).unwrap() as u32;
    for i in small.into_iter().chain(large) {
        threshold[i] = 1.0;
        if clean[i] == 0.0 {
            threshold[i] = 0.0;
            alias[i] = some_weighted;
        }
    }
    let mut words = vec![n as u32];
    for i in 0..n {
        words.extend([(threshold[i] as f32).to_bits(), alias[i], ((clean[i] / total) as f32).to_bits()]);
    }
    Ok(words)
}

/// A piecewise-constant density on [0, 1) with `values.len()` equal pieces, proportional to the
/// values (pbrt's PiecewiseConstant1D). The CDF is summed in f64, so a million tiny values next
/// to large ones still get their share (as far as f32 can hold it: a piece narrower than f32's
/// spacing of the CDF near its value has zero width). Unlike a choice among weights, a density of
/// zeros has a meaning here: an environment map that is black somewhere or everywhere, sampled
/// uniformly where it has nothing to favour.
pub fn piecewise_constant_words(values: &[f64]) -> Vec<u32> {
    let n = values.len().max(1);
    let func: Vec<f64> = values.iter().map(|&v| if v.is_finite() { v.abs() } else { 0.0 }).collect();
    let integral: f64 = func.iter().sum::<f64>() / n as f64;
    let cdf = normalized_cdf(&func).unwrap_or_else(|_| (0..=n).map(|i| i as f32 / n as f32).collect());
    let mut words = vec![n as u32, (integral as f32).to_bits()];
    words.extend((0..n).map(|i| (func.get(i).copied().unwrap_or(0.0) as f32).to_bits()));
    words.extend(cdf.iter().map(|c| c.to_bits()));
    words
}

/// A piecewise-constant density on [0, 1)^2 over a width x height grid of values, row-major,
/// row y covering v in [y / height, (y + 1) / height) (pbrt's PiecewiseConstant2D): width,
/// height, the marginal density of v (a `piecewise_constant_words` table of the rows' means),
/// then each row's conditional density of u (tables of 2 width + 3 words, back to back).
pub fn piecewise_constant_2d_words(values: &[f64], width: usize, height: usize) -> Vec<u32> {
    let rows: Vec<&[f64]> = values.chunks(width).take(height).collect();
    let means: Vec<f64> = rows.iter().map(|r| r.iter().map(|v| if v.is_finite() { v.abs() } else { 0.0 }).sum::<f64>() / width as f64).collect();
    let mut words = vec![width as u32, height as u32];
    words.extend(piecewise_constant_words(&means));
    for row in rows {
        words.extend(piecewise_constant_words(row));
    }
    words
}
