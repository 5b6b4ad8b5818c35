// The film: per pixel, the running mean and the sum of squared deviations (Welford's M2) of its
// samples, and the M2 of their luminance, merged one batch at a time. Rust twin: src/cpu/film.rs.
//
// Running statistics never add a sample to a large sum, so they do not drift as sample counts
// grow, and a constant input keeps its mean exactly and its M2 at exactly zero (x - mean is
// exactly 0).
#import "lib/color.wgsl"

struct FilmPixel {
    mean: vec3f,
    sample_count: u32,
    // Sum of squared deviations from the mean: the variance is m2 / (sample_count - 1).
    m2: vec3f,
    // Samples of this pixel left out: NaN, infinite, or too large to square.
    dropped: u32,
    // The same statistics of the samples of even index alone: one half of the samples, chosen
    // before they are drawn, to judge the other half by (src/render/adaptive.rs).
    even_mean: vec3f,
    even_count: u32,
    even_m2: vec3f,
    // M2 of the samples' luminance (its mean is the mean's luminance), of all and of the even
    // half: the confidence in the pixel (src/render/confidence.rs) is judged on it.
    luminance_m2: f32,
    even_luminance_m2: f32,
}

// Running statistics of some samples: Welford (1962) one sample at a time, Chan, Golub and
// LeVeque (1979) to merge two sets.
struct Running {
    mean: vec3f,
    m2: vec3f,
    luminance_m2: f32,
    count: u32,
}

fn running_add(r: Running, x: vec3f) -> Running {
    let count = r.count + 1u;
    let delta = x - r.mean;
    let mean = r.mean + delta / f32(count);
    let y = luminance(x);
    let luminance_m2 = r.luminance_m2 + (y - luminance(r.mean)) * (y - luminance(mean));
    return Running(mean, r.m2 + delta * (x - mean), luminance_m2, count);
}

fn running_merge(a: Running, b: Running) -> Running {
    if b.count == 0u {
        return a;
    }
    let count = a.count + b.count;
    let delta = b.mean - a.mean;
    let weight = f32(b.count) / f32(count);
    let delta_y = luminance(delta);
    return Running(a.mean + delta * weight, a.m2 + b.m2 + delta * delta * (f32(a.count) * weight),
                   a.luminance_m2 + b.luminance_m2 + delta_y * delta_y * (f32(a.count) * weight), count);
}

// A pass's samples of one pixel: all of them, and those of even sample index.
struct SampleBatch {
    all: Running,
    even: Running,
}

fn empty_batch() -> SampleBatch {
    let none = Running(vec3f(0.0), vec3f(0.0), 0.0, 0u);
    return SampleBatch(none, none);
}

// A sample is kept when every component is finite (by bit pattern: comparisons with NaN may be
// folded away) and below 2^62 in magnitude, so squares and their sums stay finite.
const MAX_SAMPLE_MAGNITUDE: f32 = 4.611686e18;

fn is_accumulable(x: vec3f) -> bool {
    let exponent = bitcast<vec3u>(x) & vec3u(0x7f800000u);
    return all(exponent != vec3u(0x7f800000u)) && all(abs(x) < vec3f(MAX_SAMPLE_MAGNITUDE));
}

fn batch_add(batch: SampleBatch, x: vec3f, sample_index: u32) -> SampleBatch {
    var out = batch;
    out.all = running_add(batch.all, x);
    if sample_index % 2u == 0u {
        out.even = running_add(batch.even, x);
    }
    return out;
}

fn film_merge(pixel: FilmPixel, batch: SampleBatch, dropped: u32) -> FilmPixel {
    let all = running_merge(Running(pixel.mean, pixel.m2, pixel.luminance_m2, pixel.sample_count), batch.all);
    let even = running_merge(Running(pixel.even_mean, pixel.even_m2, pixel.even_luminance_m2, pixel.even_count), batch.even);
    return FilmPixel(all.mean, all.count, all.m2, pixel.dropped + dropped, even.mean, even.count, even.m2, all.luminance_m2,
                     even.luminance_m2);
}
