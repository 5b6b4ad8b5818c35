// Test harness: the film's accumulation of given samples (eight per pixel, as loaded from memory,
// NaN and infinity bit patterns included), merged into a pixel that already holds `prior`.
#import "lib/film.wgsl"

@group(0) @binding(0) var<storage, read> samples: array<vec4f>;
@group(0) @binding(1) var<storage, read_write> pixels: array<FilmPixel>;

@compute @workgroup_size(64)
fn film_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&samples) / 8u {
        return;
    }
    var batch = empty_batch();
    var dropped = 0u;
    for (var s = 0u; s < 8u; s++) {
        let x = samples[8u * id.x + s].xyz;
        if is_accumulable(x) {
            batch = batch_add(batch, x, s);
        } else {
            dropped++;
        }
    }
    let prior = FilmPixel(vec3f(0.5), 3u, vec3f(0.25), 1u, vec3f(0.4), 2u, vec3f(0.1), 0.2, 0.1);
    pixels[id.x] = film_merge(prior, batch, dropped);
}
