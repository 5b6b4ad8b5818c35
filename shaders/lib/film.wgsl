// The film: a running mean per pixel, merged one pass at a time.
// Rust twin: src/cpu/film.rs.

struct FilmPixel {
    mean: vec3f,
    sample_count: u32,
}

// Running means never add a sample to a large sum, so they do not drift as sample counts grow, and
// a constant input stays exactly constant: x - mean is exactly zero (Welford 1962; Chan, Golub
// and LeVeque 1979 for merging a batch).
fn batch_mean_add(mean: vec3f, count_after: u32, x: vec3f) -> vec3f {
    return mean + (x - mean) / f32(count_after);
}

fn film_merge(pixel: FilmPixel, batch_mean: vec3f, batch_count: u32) -> FilmPixel {
    let count = pixel.sample_count + batch_count;
    let weight = f32(batch_count) / f32(count);
    return FilmPixel(pixel.mean + (batch_mean - pixel.mean) * weight, count);
}

// NaN and infinities by bit pattern: an all-ones exponent (comparisons with NaN may be folded away).
fn is_finite_vec3(v: vec3f) -> bool {
    let exponent = bitcast<vec3u>(v) & vec3u(0x7f800000u);
    return all(exponent != vec3u(0x7f800000u));
}
