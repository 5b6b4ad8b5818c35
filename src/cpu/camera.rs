//! Twin of `shaders/lib/camera.wgsl`: the pinhole, thin-lens and orthographic camera.

use super::sampling::sample_concentric_disk;
use crate::device_data::layouts::PROJECTION_ORTHOGRAPHIC;
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3};

pub struct CameraRay {
    pub origin: Vec3,
    pub direction: Vec3,
}

pub fn generate_camera_ray(scene: &SceneData, film_position: Vec2, width: u32, height: u32, u_lens: [f32; 2]) -> CameraRay {
    let x = 2.0 * film_position.x / width as f32 - 1.0;
    let y = 1.0 - 2.0 * film_position.y / height as f32;
    let p = &scene.params;
    if p.projection == PROJECTION_ORTHOGRAPHIC {
        let origin = Vec3::from(p.camera_position) + x * Vec3::from(p.camera_horizontal) + y * Vec3::from(p.camera_vertical);
        return CameraRay { origin, direction: Vec3::from(p.camera_forward) };
    }
    let d = Vec3::from(p.camera_forward) + x * Vec3::from(p.camera_horizontal) + y * Vec3::from(p.camera_vertical);
    if scene.choices().has_lens() {
        let lens = p.lens_radius * sample_concentric_disk(u_lens);
        let offset = lens.x * Vec3::from(p.camera_right) + lens.y * Vec3::from(p.camera_up);
        return CameraRay { origin: Vec3::from(p.camera_position) + offset, direction: (d - offset / p.focus_distance).normalize() };
    }
    CameraRay { origin: Vec3::from(p.camera_position), direction: d.normalize() }
}

/// Distance along the view axis to what the image centre's pinhole ray hits first.
pub fn autofocus_distance(scene: &SceneData) -> Option<f32> {
    let (origin, forward) = (Vec3::from(scene.params.camera_position), Vec3::from(scene.params.camera_forward));
    let hit = super::bvh::trace_closest(scene, origin, forward, 0.0);
    (hit.triangle != super::intersect::NO_HIT).then_some(hit.t)
}
