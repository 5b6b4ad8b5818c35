//! Skins and morph targets (`scene::gltf::pose`), each on a file built here whose posed vertices
//! are known in closed form: a strip of two quads bound to two joints, and a morphing quad.

use crate::common::pose::*;
use glam::Vec3;
use std::path::Path;
use strata::scene::gltf::load_slice;
use strata::scene::{Scene, Shutter};

fn load(document: &str, shutter: Option<Shutter>) -> Scene {
    load_slice(document.as_bytes(), Path::new("posed.gltf"), None, shutter).unwrap_or_else(|e| panic!("{e}")).scene
}

/// The corner of any triangle at `p` (within 1e-5), at shutter open or at key `key`.
fn has_corner(scene: &Scene, key: Option<usize>, p: Vec3) -> bool {
    scene.triangles.iter().any(|t| {
        let corners = match key {
            None => t.positions,
            Some(k) => t.motion.get(k).map_or(t.positions, |m| m.positions),
        };
        corners.iter().any(|c| (*c - p).length() < 1e-5)
    })
}

#[test]
fn a_skinned_strip_is_posed_by_linear_blend_skinning_at_rest() {
    let quarter = std::f32::consts::FRAC_PI_2;
    let scene = load(&skinned_strip(quarter, false), None);
    assert_eq!(scene.triangles.len(), 4);
    let expected = [
        Vec3::new(0.0, 0.0, 0.0),                                            // joint 0 alone
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),                                            // half each: both map it to itself
        (Vec3::new(1.0, 1.0, 0.0) + about_tip(Vec3::new(1.0, 1.0, 0.0), quarter)) / 2.0, // (0.5, 0.5, 0)
        about_tip(Vec3::new(2.0, 0.0, 0.0), quarter),                        // (1, 1, 0)
        about_tip(Vec3::new(2.0, 1.0, 0.0), quarter),                        // (0, 1, 0)
    ];
    for p in expected {
        assert!(has_corner(&scene, None, p), "no corner at {p}: {:?}", scene.triangles.iter().map(|t| t.positions).collect::<Vec<_>>());
    }
    // The skinned node's own translation (100, 0, 0) is ignored, and nothing moves.
    assert!(scene.triangles.iter().all(|t| t.positions.iter().all(|p| p.x < 50.0) && t.motion.is_empty()));
    // Normals turn with the joints: +z stays +z under a turn about z.
    assert!(scene.triangles.iter().all(|t| t.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6)));
}

#[test]
fn an_animated_skin_moves_its_vertices_through_the_shutter() {
    let shutter = Shutter { open: 0.0, close: 1.0, segments: 4 };
    let scene = load(&skinned_strip(0.0, true), Some(shutter));
    for k in 0..=4usize {
        // Slerp turns at a constant rate: 90 degrees times t at key time t = k / 4.
        let angle = std::f32::consts::FRAC_PI_2 * k as f32 / 4.0;
        let tip = about_tip(Vec3::new(2.0, 0.0, 0.0), angle);
        assert!(has_corner(&scene, Some(k), tip), "key {k}: no corner at {tip}");
        let half = (Vec3::new(1.0, 1.0, 0.0) + about_tip(Vec3::new(1.0, 1.0, 0.0), angle)) / 2.0;
        assert!(has_corner(&scene, Some(k), half), "key {k}: no corner at {half}");
        assert!(has_corner(&scene, Some(k), Vec3::ZERO), "key {k}: the root's vertex moved");
    }
    let moving = scene.triangles.iter().filter(|t| t.motion.len() == 5).count();
    assert_eq!(moving, 4, "every triangle of the strip is keyed at the shutter's five instants");
    // Without a shutter, the file's rest pose (the tip unturned).
    let still = load(&skinned_strip(0.0, true), None);
    assert!(has_corner(&still, None, Vec3::new(2.0, 0.0, 0.0)) && still.triangles.iter().all(|t| t.motion.is_empty()));
}

#[test]
fn skins_that_name_missing_joints_or_lack_weights_are_errors() {
    let document = skinned_strip(0.0, false);
    // Joint index 5 of a skin of two joints.
    let broken = document.replacen(r#""skins":[{"joints":[1,2]"#, r#""skins":[{"joints":[1]"#, 1);
    let message = load_slice(broken.as_bytes(), Path::new("posed.gltf"), None, None).unwrap_err().to_string();
    assert!(message.contains("names joint 1") && message.contains("1 joints"), "{message}");
    // A joint outside the scene.
    let outside = document.replacen(r#""scenes":[{"nodes":[0,1]}]"#, r#""scenes":[{"nodes":[0]}]"#, 1);
    let message = load_slice(outside.as_bytes(), Path::new("posed.gltf"), None, None).unwrap_err().to_string();
    assert!(message.contains("not in the scene") && message.contains("(at /skins/0)"), "{message}");
}

#[test]
fn morph_targets_displace_positions_and_normals_by_their_weights() {
    // The mesh's weights (0.5, 0.25): vertex 0 at (0.25, 0, 0.5), the others lifted by 0.5; the
    // normal (0, 0, 1) + 0.5 (1, 0, 0), normalized.
    let scene = load(&morphing_quad("", None), None);
    for p in [Vec3::new(0.25, 0.0, 0.5), Vec3::new(1.0, 0.0, 0.5), Vec3::new(1.0, 1.0, 0.5), Vec3::new(0.0, 1.0, 0.5)] {
        assert!(has_corner(&scene, None, p), "no corner at {p}");
    }
    let normal = Vec3::new(0.5, 0.0, 1.0).normalize();
    assert!(scene.triangles.iter().all(|t| t.normals.iter().all(|n| (*n - normal).length() < 1e-6)), "{:?}", scene.triangles[0].normals);
    // The tangent (1, 0, 0) + 0.5 (0, 1, 0), normalized, its bitangent sign kept.
    let tangent = Vec3::new(1.0, 0.5, 0.0).normalize().extend(1.0);
    assert!(scene.triangles.iter().all(|t| t.tangents.is_some_and(|ts| ts.iter().all(|x| (*x - tangent).length() < 1e-6))), "{:?}", scene.triangles[0].tangents);
    // The node's weights override the mesh's.
    let scene = load(&morphing_quad(r#","weights":[0.0,1.0]"#, None), None);
    assert!(has_corner(&scene, None, Vec3::new(1.0, 0.0, 0.0)) && has_corner(&scene, None, Vec3::new(0.0, 1.0, 0.0)));
    // As many weights as targets, or an error naming the node.
    let message = load_slice(morphing_quad(r#","weights":[1.0]"#, None).as_bytes(), Path::new("posed.gltf"), None, None).unwrap_err().to_string();
    assert!(message.contains("1 morph target weights for a mesh of 2 targets") && message.contains("(at /nodes/0)"), "{message}");
}

#[test]
fn animated_weights_are_keyed_step_linear_and_cubic_spline() {
    let shutter = Shutter { open: 0.0, close: 1.0, segments: 4 };
    // Lift keyed 0 at t = 0 to 1 at t = 1, slide held at 0: vertex 0 at (0, 0, w(t)).
    type Weight = fn(f32) -> f32;
    let cases: [(&str, &[f32], Weight); 3] = [
        ("LINEAR", &[0.0, 0.0, 1.0, 0.0], |t| t),
        ("STEP", &[0.0, 0.0, 1.0, 0.0], |t| if t < 1.0 { 0.0 } else { 1.0 }),
        // In-tangent, value, out-tangent per key and target, all tangents zero: the Hermite
        // basis's smoothstep, 3 t^2 - 2 t^3.
        ("CUBICSPLINE", &[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0], |t| 3.0 * t * t - 2.0 * t * t * t),
    ];
    for (interpolation, values, weight) in cases {
        let scene = load(&morphing_quad("", Some((interpolation, &[0.0, 1.0], values))), Some(shutter));
        for k in 0..=4usize {
            let t = k as f32 / 4.0;
            let p = Vec3::new(0.0, 0.0, weight(t));
            assert!(has_corner(&scene, Some(k), p), "{interpolation}, key {k}: no corner at {p}");
        }
    }
}
