// Discrete and piecewise-constant distributions, read from tables of 32-bit words built on the
// host in f64 (layouts in src/device_data/distributions.rs). Rust twin: src/cpu/distribution.rs.
#import "lib/rng.wgsl"
#import "lib/words.wgsl"

// Bind group 0: every table the scene needs (the light CDF first), back to back, in a word
// texture (lib/words.wgsl): lavapipe fetches a texel for eight lanes as one gather, where it
// loads a storage buffer's words lane by lane (docs/perf.md).
@group(0) @binding(6) var distributions: texture_storage_2d<rgba32uint, read>;

fn distribution_word(i: u32) -> u32 {
    return textureLoad(distributions, texel_coordinate(i >> 2u))[i & 3u];
}

fn distribution_f32(i: u32) -> f32 {
    return bitcast<f32>(distribution_word(i));
}

// The largest i with cdf[i] <= u, where the n + 1 CDF values start at `cdf`. An entry of zero
// weight is an empty interval and is never returned; u < 1 always finds an entry.
fn search_cdf(cdf: u32, n: u32, u: f32) -> u32 {
    var lo = 0u;
    var hi = n; // invariant: cdf[lo] <= u < cdf[hi]
    while hi - lo > 1u {
        let mid = (lo + hi) / 2u;
        if distribution_f32(cdf + mid) <= u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    return lo;
}

struct DiscreteSample {
    index: u32,
    probability: f32,
}

// Discrete CDF table at `table`: n, then cdf[0..=n].
fn sample_discrete(table: u32, u: f32) -> DiscreteSample {
    let n = distribution_word(table);
    let i = search_cdf(table + 1u, n, u);
    return DiscreteSample(i, discrete_probability(table, i));
}

fn discrete_probability(table: u32, i: u32) -> f32 {
    return distribution_f32(table + 2u + i) - distribution_f32(table + 1u + i);
}

// Alias table at `table`: n, then (threshold, alias, probability) per entry. u.x picks the entry,
// u.y (a separate dimension) decides between it and its alias.
fn sample_alias(table: u32, u: vec2f) -> DiscreteSample {
    let n = distribution_word(table);
    let i = min(u32(u.x * f32(n)), n - 1u);
    let entry = table + 1u + 3u * i;
    var chosen = i;
    if !(u.y < distribution_f32(entry)) {
        chosen = distribution_word(entry + 1u);
    }
    return DiscreteSample(chosen, alias_probability(table, chosen));
}

fn alias_probability(table: u32, i: u32) -> f32 {
    return distribution_f32(table + 3u + 3u * i);
}

// Piecewise-constant density on [0, 1) at `table`: n, integral, func[n], cdf[n + 1].
struct PiecewiseSample {
    x: f32,
    pdf: f32,
    piece: u32,
}

fn sample_piecewise_constant(table: u32, u: f32) -> PiecewiseSample {
    let n = distribution_word(table);
    let func = table + 2u;
    let cdf = func + n;
    let i = search_cdf(cdf, n, u);
    let lo = distribution_f32(cdf + i);
    let width = distribution_f32(cdf + i + 1u) - lo;
    var du = u - lo;
    if width > 0.0 {
        du /= width;
    }
    let integral = distribution_f32(table + 1u);
    let pdf = select(1.0, distribution_f32(func + i) / integral, integral > 0.0);
    return PiecewiseSample(min((f32(i) + du) / f32(n), ONE_MINUS_EPSILON), pdf, i);
}

fn piecewise_constant_pdf(table: u32, x: f32) -> f32 {
    let n = distribution_word(table);
    if !(x >= 0.0 && x < 1.0) {
        return 0.0;
    }
    let integral = distribution_f32(table + 1u);
    let i = min(u32(x * f32(n)), n - 1u);
    return select(1.0, distribution_f32(table + 2u + i) / integral, integral > 0.0);
}

fn invert_piecewise_constant(table: u32, x: f32) -> f32 {
    let n = distribution_word(table);
    let cdf = table + 2u + n;
    let i = min(u32(x * f32(n)), n - 1u);
    let lo = distribution_f32(cdf + i);
    let width = distribution_f32(cdf + i + 1u) - lo;
    return lo + (x * f32(n) - f32(i)) * width;
}

// Piecewise-constant density on [0, 1)^2 at `table`: width, height, the marginal table of v,
// then one conditional table of u per row, 2 width + 3 words each.
struct Piecewise2dSample {
    uv: vec2f,
    pdf: f32,
    texel: vec2u,
}

fn piecewise_2d_conditional(table: u32, row: u32) -> u32 {
    let width = distribution_word(table);
    let height = distribution_word(table + 1u);
    return table + 2u + (2u * height + 3u) + row * (2u * width + 3u);
}

fn sample_piecewise_constant_2d(table: u32, u: vec2f) -> Piecewise2dSample {
    let row = sample_piecewise_constant(table + 2u, u.y);
    let column = sample_piecewise_constant(piecewise_2d_conditional(table, row.piece), u.x);
    return Piecewise2dSample(vec2f(column.x, row.x), row.pdf * column.pdf, vec2u(column.piece, row.piece));
}

fn piecewise_constant_2d_pdf(table: u32, uv: vec2f) -> f32 {
    let height = distribution_word(table + 1u);
    if !(uv.y >= 0.0 && uv.y < 1.0) {
        return 0.0;
    }
    let row = min(u32(uv.y * f32(height)), height - 1u);
    return piecewise_constant_pdf(table + 2u, uv.y) * piecewise_constant_pdf(piecewise_2d_conditional(table, row), uv.x);
}
