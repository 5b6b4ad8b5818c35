// Stage 1: one camera ray per path of the pass, into ray queue 0.
#import "wavefront/state.wgsl"
#import "lib/camera.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn generate_camera_rays(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let path = thread_index(id, workgroups);
    if path >= pass_params.path_count {
        return;
    }
    let key = path_sample_key(path);
    let pixel = vec2u(key.pixel % pass_params.width, key.pixel / pass_params.width);
    let film_position = vec2f(pixel) + sample_2d(key, DIM_PIXEL);
    let ray = generate_camera_ray(film_position, pass_params.width, pass_params.height);
    rays[path] = RayWorkItem(ray.origin, path, ray.direction, 0.0);
    paths[path] = PathState(vec3f(1.0), vec3f(0.0));
}
