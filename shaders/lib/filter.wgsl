// The pixel filter by importance sampling (pbrt-v4's approach): an offset from the pixel centre
// drawn in proportion to |f|, with weight sign(f) times the integral of |f| over that of f, so
// the running mean of weighted samples is the filtered image. Table layout in
// src/device_data/filters.rs. Rust twin: src/cpu/filter.rs.
#import "lib/scene.wgsl"
#import "lib/distribution.wgsl"

const FILTER_BOX: u32 = 0u;
const FILTER_TENT: u32 = 1u;
const FILTER_TABULATED: u32 = 2u;

// Specialization: the box filter needs no table lookups at all.
override FILTER: u32 = FILTER_BOX;

struct FilterSample {
    offset: vec2f,
    weight: f32,
}

// 1D tent on [-r, r] by its inverse CDF.
fn sample_tent(u: f32, radius: f32) -> f32 {
    if u < 0.5 {
        return radius * (sqrt(2.0 * u) - 1.0);
    }
    return radius * (1.0 - sqrt(2.0 - 2.0 * u));
}

// One axis of a tabulated filter: (offset, sign).
fn sample_filter_table(u: f32) -> vec2f {
    let table = scene.filter_table;
    let radius = distribution_f32(table);
    let pieces = table + 2u;
    let s = sample_piecewise_constant(pieces, u);
    let n = distribution_word(pieces);
    let sign = distribution_f32(pieces + 2u * n + 3u + s.piece);
    return vec2f((2.0 * s.x - 1.0) * radius, sign);
}

fn sample_filter(u: vec2f) -> FilterSample {
    let radius = distribution_f32(scene.filter_table);
    switch FILTER {
        case FILTER_TENT: {
            return FilterSample(vec2f(sample_tent(u.x, radius), sample_tent(u.y, radius)), 1.0);
        }
        case FILTER_TABULATED: {
            let x = sample_filter_table(u.x);
            let y = sample_filter_table(u.y);
            let scale = distribution_f32(scene.filter_table + 1u);
            return FilterSample(vec2f(x.x, y.x), x.y * y.y * scale * scale);
        }
        default: {
            return FilterSample((2.0 * u - vec2f(1.0)) * radius, 1.0);
        }
    }
}
