// The pinhole camera: image-plane position in pixels to a world-space ray.
// Rust twin: src/cpu/camera.rs.
#import "lib/scene.wgsl"

struct CameraRay {
    origin: vec3f,
    direction: vec3f,
}

// film_position in pixels, (0, 0) at the top-left corner of the image.
fn generate_camera_ray(film_position: vec2f, width: u32, height: u32) -> CameraRay {
    let x = 2.0 * film_position.x / f32(width) - 1.0;
    let y = 1.0 - 2.0 * film_position.y / f32(height);
    let d = scene.camera_forward + x * scene.camera_horizontal + y * scene.camera_vertical;
    return CameraRay(scene.camera_position, normalize(d));
}
