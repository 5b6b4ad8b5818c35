//! Intersection on the CPU reference: triangles, boxes, traversal and
//! self-intersection, with their hard cases (docs/hard-cases.md), every check written once in
//! `tests/common/intersect.rs`.

use crate::common::intersect::*;

#[test]
fn watertight_sphere_never_lets_a_ray_escape() {
    check_watertight_sphere(&cpu_trace);
}

#[test]
fn shared_edges_are_hit_exactly_once() {
    check_shared_edges_hit_once(&cpu_trace);
}

#[test]
fn degenerate_triangles_are_never_hit() {
    check_degenerate_triangles(&cpu_trace);
}

#[test]
fn tiny_triangles_hit_like_large_ones() {
    check_tiny_triangles(&cpu_trace);
}

#[test]
fn large_coordinates_and_grazing_rays_agree_with_f64() {
    check_large_coordinates_and_grazing_rays(&cpu_trace);
}

#[test]
fn slab_tests_with_zero_components_and_origins_on_faces() {
    check_slab_edge_cases(&cpu_trace);
}

#[test]
fn spawned_rays_never_hit_their_own_triangle() {
    check_self_intersection(&cpu_spawn);
}

#[test]
fn a_fixed_epsilon_fails_where_the_scaled_offset_passes() {
    // The counter-example on the scaled scenes: from the first hit of a ray through each pixel
    // centre, a diffuse bounce spawned a fixed 1e-4 along the normal (a value that works on the
    // unscaled box: no ray re-hits its own triangle there) re-hits its own triangle on the box
    // 1e5 times as large and 1e5 away (an ulp of its coordinates is 0.03 to 0.06), while the
    // offset scaled to the hit point's rounding error never does, on any of the three boxes.
    use glam::Vec2;
    use strata::cpu::bsdf::sample_lambert;
    use strata::cpu::bvh::trace_closest;
    use strata::cpu::camera::generate_camera_ray;
    use strata::cpu::intersect::{NO_HIT, offset_ray_origin};
    use strata::cpu::rng::{pcg4d, u32_to_unit_float};
    use strata::cpu::surface::surface_at;
    let size = 48;
    let self_hits = |scene: &str| {
        let data = strata::device_data::scene_data::SceneData::new(&crate::common::load_scene(scene), size, size);
        let (mut fixed, mut scaled, mut hits) = (0, 0, 0);
        for pixel in 0..size * size {
            let film = Vec2::new((pixel % size) as f32 + 0.5, (pixel / size) as f32 + 0.5);
            let ray = generate_camera_ray(&data, film, size, size, [0.5, 0.5]);
            let primary = trace_closest(&data, ray.origin, ray.direction, 0.0);
            if primary.triangle == NO_HIT {
                continue;
            }
            hits += 1;
            let s = surface_at(&data, primary.triangle, primary.b1, primary.b2, ray.direction, 0.0, 0.0);
            let h = pcg4d([pixel, 0x0ff5e7, 0, 0]);
            let wi = sample_lambert(s.geometric_normal, [u32_to_unit_float(h[0]), u32_to_unit_float(h[1])]);
            for (origin, count) in [(s.position + s.geometric_normal * 1e-4, &mut fixed), (offset_ray_origin(s.position, s.position_error, s.geometric_normal, wi), &mut scaled)] {
                if trace_closest(&data, origin, wi, 0.0).triangle == primary.triangle {
                    *count += 1;
                }
            }
        }
        eprintln!("{scene}: of {hits} bounces, {fixed} re-hit their own triangle with a fixed epsilon, {scaled} with the scaled offset");
        (fixed, scaled, hits)
    };
    let (fixed, scaled, hits) = self_hits("scenes/cornell-box.gltf");
    assert!(hits > size * size / 2 && fixed == 0 && scaled == 0, "the unscaled box: {fixed} and {scaled} self-hits of {hits}");
    let (fixed, scaled, hits) = self_hits("scenes/hard/cornell-huge.gltf");
    assert!(fixed * 10 > hits, "the fixed epsilon should fail on the huge box (else the test is toothless): {fixed} of {hits}");
    assert_eq!(scaled, 0, "the scaled offset on the huge box");
    assert_eq!(self_hits("scenes/hard/cornell-tiny.gltf").1, 0, "the scaled offset on the tiny box");
    check_self_intersection(&cpu_spawn);
}

#[test]
fn scaled_cornell_boxes_render_like_the_unscaled_one() {
    use strata::render::{Device, RenderSettings, render};
    check_scaled_scenes_render_alike(&|data, width, height, spp| {
        render(data, &RenderSettings { width, height, spp, ..Default::default() }, Device::Cpu, None, |_| {}).unwrap().film
    });
}
