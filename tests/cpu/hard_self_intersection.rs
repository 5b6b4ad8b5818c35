//! Hard cases, self-intersection (docs/hard-cases.md), on the CPU reference.

use crate::common::hard::*;

#[test]
fn spawned_rays_never_hit_their_own_triangle() {
    check_self_intersection(&cpu_spawn);
}

#[test]
fn a_fixed_epsilon_fails_where_the_scaled_offset_passes() {
    // The counter-example: origins moved a fixed 1e-4 along the normal re-hit triangles far from
    // the origin, where 1e-4 is below the coordinates' rounding (an ulp of 1e8 is 8).
    use glam::Vec3;
    use strata::cpu::bvh::trace_closest;
    use strata::cpu::intersect::NO_HIT;
    let far = Vec3::new(1e8, -7e7, 4e7);
    let triangle = [far, far + Vec3::new(1e5, 0.0, 3e4), far + Vec3::new(1e4, 1e5, -2e4)];
    let data = strata::render::scene_data::SceneData::new(&triangle_scene(&[triangle]), 4, 4);
    let normal = (triangle[1] - triangle[0]).cross(triangle[2] - triangle[0]).normalize();
    let mut rehits = 0;
    for i in 0..1000 {
        let b = (i as f32 + 0.5) / 1000.0;
        let p = triangle[0] * (1.0 - b) * 0.5 + triangle[1] * b * 0.5 + triangle[2] * 0.5;
        let origin = p + normal * 1e-4;
        let direction = (normal + Vec3::new(0.3, -0.2, 0.1) * b).normalize();
        if trace_closest(&data, origin, direction, 0.0).triangle != NO_HIT {
            rehits += 1;
        }
    }
    assert!(rehits > 0, "the fixed epsilon should fail here (and the test would then be toothless)");
    check_self_intersection(&cpu_spawn);
}

#[test]
fn scaled_cornell_boxes_render_like_the_unscaled_one() {
    use strata::render::{Device, RenderSettings, render};
    check_scaled_scenes_render_alike(&|data, width, height, spp| {
        render(data, &RenderSettings { width, height, spp, ..Default::default() }, Device::Cpu, None, |_| {}).unwrap().film
    });
}
