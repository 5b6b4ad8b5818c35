// Stage 6: each pixel gathers its samples of this pass, in sample order (so the image does not
// depend on queue order), and merges the batch into the film.
#import "wavefront/state.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn accumulate(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let local = thread_index(id, workgroups);
    let pixel_count = pass_params.pixel_count;
    if local >= pixel_count {
        return;
    }
    let pixel = batch_pixel(local);
    var batch = empty_batch();
    var dropped = 0u;
    for (var s = 0u; s < pass_params.samples_per_pixel; s++) {
        let path = local + s * pixel_count;
        let x = paths[path].radiance_time.xyz * paths[path].throughput_filter.w;
        // A NaN, infinite or absurdly large sample would poison the pixel for good: it is left
        // out and counted.
        if is_accumulable(x) {
            batch = batch_add(batch, x, pixel.y + s);
        } else {
            dropped++;
        }
    }
    let index = pixel.x - pass_params.tile_first_pixel;
    film[index] = film_merge(film[index], batch, dropped);
}
