// Stage 1: one camera ray per path of the pass, into ray queue 0: a pixel filter sample about
// the pixel centre (or a position in a listed sample's region), a lens sample where the camera
// has a lens, an instant of the shutter where something moves.
#import "wavefront/state.wgsl"
#import "lib/camera.wgsl"
#import "lib/filter.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn generate_camera_rays(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let path = thread_index(id, workgroups);
    if path >= pass_params.path_count {
        return;
    }
    let start = camera_path(path);
    store_ray(path, start.ray);
    store_path(path, start.path);
}

// A path's camera ray and its state before the first hit.
struct CameraPath {
    ray: RayWorkItem,
    path: PathState,
}

fn camera_path(path: u32) -> CameraPath {
    let key = path_sample_key(path);
    let pixel = vec2u(key.pixel % pass_params.width, key.pixel / pass_params.width);
    let u_pixel = sample_2d(key, DIM_PIXEL);
    var film_position: vec2f;
    var filter_weight = 1.0;
    if pass_params.listed_pixels == LIST_SAMPLES {
        // Uniform in the listed region, no filter (src/render/refine.rs).
        let sample = listed_sample(path);
        let lo = unpack_region_corner(sample.z);
        let hi = unpack_region_corner(sample.w);
        film_position = vec2f(pixel) + (lo + u_pixel * (hi - lo));
    } else {
        let pixel_filter = sample_filter(u_pixel);
        film_position = vec2f(pixel) + vec2f(0.5) + pixel_filter.offset;
        filter_weight = pixel_filter.weight;
    }
    var u_lens = vec2f(0.5);
    if LENS {
        u_lens = sample_2d(key, DIM_LENS);
    }
    var time = 0.0;
    if MOTION {
        time = sample_1d(key, DIM_TIME);
    }
    let ray = generate_camera_ray(film_position, pass_params.width, pass_params.height, u_lens);
    return CameraPath(RayWorkItem(ray.origin, path, ray.direction, 0.0), PathState(vec3f(1.0), filter_weight, vec3f(0.0), time));
}
