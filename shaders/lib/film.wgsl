// The film: per pixel, the running mean and the sum of squared deviations (Welford's M2) of its
// samples, and the M2 of their luminance, merged one batch at a time. Rust twin: src/cpu/film.rs.
//
// Running statistics never add a sample to a large sum, so they do not drift as sample counts
// grow, and a constant input keeps its mean exactly and its M2 at exactly zero (x - mean is
// exactly 0). Welford (1962) within a batch; Chan, Golub and LeVeque (1979) to merge batches.
#import "lib/color.wgsl"

struct FilmPixel {
    mean: vec3f,
    sample_count: u32,
    // Sum of squared deviations from the mean: the variance is m2 / (sample_count - 1).
    m2: vec3f,
    // Samples of this pixel left out: NaN, infinite, or too large to square.
    dropped: u32,
    // M2 of the samples' luminance (its mean is the mean's luminance): the confidence in the
    // pixel (src/render/confidence.rs) is judged on it.
    luminance_m2: f32,
}

struct SampleBatch {
    mean: vec3f,
    m2: vec3f,
    luminance_m2: f32,
    count: u32,
}

// A sample is kept when every component is finite (by bit pattern: comparisons with NaN may be
// folded away) and below 2^62 in magnitude, so squares and their sums stay finite.
const MAX_SAMPLE_MAGNITUDE: f32 = 4.611686e18;

fn is_accumulable(x: vec3f) -> bool {
    let exponent = bitcast<vec3u>(x) & vec3u(0x7f800000u);
    return all(exponent != vec3u(0x7f800000u)) && all(abs(x) < vec3f(MAX_SAMPLE_MAGNITUDE));
}

fn batch_add(batch: SampleBatch, x: vec3f) -> SampleBatch {
    let count = batch.count + 1u;
    let delta = x - batch.mean;
    let mean = batch.mean + delta / f32(count);
    let y = luminance(x);
    let luminance_m2 = batch.luminance_m2 + (y - luminance(batch.mean)) * (y - luminance(mean));
    return SampleBatch(mean, batch.m2 + delta * (x - mean), luminance_m2, count);
}

fn film_merge(pixel: FilmPixel, batch: SampleBatch, dropped: u32) -> FilmPixel {
    var out = pixel;
    out.dropped += dropped;
    if batch.count == 0u {
        return out;
    }
    let count = pixel.sample_count + batch.count;
    let delta = batch.mean - pixel.mean;
    let weight = f32(batch.count) / f32(count);
    out.mean = pixel.mean + delta * weight;
    out.m2 = pixel.m2 + batch.m2 + delta * delta * (f32(pixel.sample_count) * weight);
    let delta_y = luminance(delta);
    out.luminance_m2 = pixel.luminance_m2 + batch.luminance_m2 + delta_y * delta_y * (f32(pixel.sample_count) * weight);
    out.sample_count = count;
    return out;
}
