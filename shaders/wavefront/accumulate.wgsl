// Stage 6: each pixel averages its samples of this pass, in sample order (so the image does not
// depend on queue order), and merges the batch into the film.
#import "wavefront/state.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn accumulate(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let local = thread_index(id, workgroups);
    let pixel_count = pass_params.pixel_count;
    if local >= pixel_count {
        return;
    }
    let pixel = pass_params.first_pixel + local;
    var batch_mean = vec3f(0.0);
    var non_finite = 0u;
    for (var s = 0u; s < pass_params.samples_per_pixel; s++) {
        var x = paths[local + s * pixel_count].radiance;
        // A NaN or infinite sample would poison the pixel for good: count it and take zero.
        if !is_finite_vec3(x) {
            x = vec3f(0.0);
            non_finite++;
        }
        batch_mean = batch_mean_add(batch_mean, s + 1u, x);
    }
    if non_finite > 0u {
        atomicAdd(&queues.non_finite_samples, non_finite);
    }
    film[pixel] = film_merge(film[pixel], batch_mean, pass_params.samples_per_pixel);
}
