// The camera: image-plane position in pixels (and a lens sample) to a world-space ray, through a
// pinhole or a thin lens, or orthographic. Rust twin: src/cpu/camera.rs.
#import "lib/scene.wgsl"
#import "lib/sampling.wgsl"

// Specialization: a pinhole camera compiles no lens code and reads no lens dimensions.
override LENS: bool = false;

struct CameraRay {
    origin: vec3f,
    direction: vec3f,
}

// film_position in pixels, (0, 0) at the top-left corner of the image. A thin lens of radius R
// focused at distance F: the ray leaves a point on the lens (the concentric disk scaled by R, in
// the camera's right and up directions) toward where the pinhole ray meets the plane in focus,
// so points at distance F stay sharp and others blur into discs. From lens offset o that point,
// camera_position + F d, lies along F d - o, that is along d - o / F: a lens of radius 0 gives
// the pinhole's ray bit for bit.
// An orthographic camera's rays are parallel to the view axis, from the film's point on the
// plane through camera_position (camera_horizontal and camera_vertical are in world units); it
// has no lens (Job::prepare refuses one).
fn generate_camera_ray(film_position: vec2f, width: u32, height: u32, u_lens: vec2f) -> CameraRay {
    let x = 2.0 * film_position.x / f32(width) - 1.0;
    let y = 1.0 - 2.0 * film_position.y / f32(height);
    if scene.projection == PROJECTION_ORTHOGRAPHIC {
        return CameraRay(scene.camera_position + x * scene.camera_horizontal + y * scene.camera_vertical, scene.camera_forward);
    }
    let d = scene.camera_forward + x * scene.camera_horizontal + y * scene.camera_vertical;
    if LENS {
        let lens = scene.lens_radius * sample_concentric_disk(u_lens);
        let offset = lens.x * scene.camera_right + lens.y * scene.camera_up;
        return CameraRay(scene.camera_position + offset, normalize(d - offset / scene.focus_distance));
    }
    return CameraRay(scene.camera_position, normalize(d));
}
