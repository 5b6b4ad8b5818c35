//! Hard cases, warps at their singular points (docs/hard-cases.md), on the CPU twin (the GPU runs
//! the same warps on the same inputs in the gpu binary's warps tests).

use crate::common::warps::{SINGULAR_AREA_CONVERSIONS, check_frame, hard_normals};
use glam::{Vec2, Vec3};
use strata::cpu::sampling::*;

const LAST: f32 = 1.0 - 1.0 / 16_777_216.0; // 1 - 2^-24, the largest sample value

#[test]
fn concentric_disk_at_its_centre_and_corners() {
    assert_eq!(sample_concentric_disk([0.5, 0.5]), Vec2::ZERO, "the centre maps to the centre, without 0/0");
    assert_eq!(invert_concentric_disk(Vec2::ZERO), [0.5, 0.5]);
    for u in [[0.0, 0.0], [LAST, 0.0], [0.0, LAST], [LAST, LAST], [0.5, 0.0], [0.0, 0.5], [0.5, LAST]] {
        let p = sample_concentric_disk(u);
        assert!(p.is_finite() && p.length() <= 1.0 + 1e-6, "u {u:?} -> {p}");
        let back = invert_concentric_disk(p);
        assert!(back.iter().all(|x| x.is_finite() && (0.0..1.0).contains(x)), "u {u:?} -> {p} -> {back:?}");
    }
}

#[test]
fn cosine_hemisphere_rim_samples_have_pdf_zero() {
    // u on the square's boundary maps to the disk's rim: z = 0, a direction in the surface, whose
    // density is 0. Shading rejects a BSDF sample of pdf 0 (the path ends) instead of dividing.
    for u in [[0.0, 0.3], [0.0, 0.0], [0.5, 0.0], [0.7, 0.0]] {
        let w = sample_cosine_hemisphere(u);
        assert!(w.is_finite() && (w.length() - 1.0).abs() < 1e-6, "u {u:?} -> {w}");
        assert!(w.z.abs() < 1e-3, "u {u:?} lands on the rim: {w}");
        if w.z == 0.0 {
            assert_eq!(cosine_hemisphere_pdf(w.z), 0.0);
        }
    }
}

#[test]
fn cones_of_tiny_half_angles() {
    // sin^2(theta_max) = 1e-8 and 1e-14: 1 - cos(theta_max) from sin^2 / (1 + cos), no cancellation.
    for sin2 in [1e-8f32, 1e-14] {
        let cos_max = (1.0 - sin2).sqrt();
        let one_minus_cos_max = sin2 / (1.0 + cos_max);
        assert!(one_minus_cos_max > 0.0, "the naive 1 - cos would round to {}", 1.0 - cos_max);
        let pdf = uniform_cone_pdf(one_minus_cos_max);
        assert!(pdf.is_finite() && pdf > 0.0);
        for u in [[0.0, 0.0], [0.5, 0.5], [LAST, LAST], [0.25, 0.75]] {
            let w = sample_uniform_cone(u, one_minus_cos_max);
            let sin_theta = w.truncate().length();
            assert!(w.is_finite() && sin_theta * sin_theta <= sin2 * 1.0001, "sin^2 {sin2}: u {u:?} -> {w}");
            let back = invert_uniform_cone(w, one_minus_cos_max);
            assert!((back[0] - u[0]).abs() < 1e-3, "sin^2 {sin2}: u {u:?} inverts to {back:?}");
        }
    }
}

#[test]
fn area_to_solid_angle_at_grazing_and_coincident_points() {
    assert_eq!(area_to_solid_angle_pdf(2.0, 9.0, 0.5), 36.0);
    assert_eq!(area_to_solid_angle_pdf(2.0, 9.0, -0.5), 36.0, "either side of the surface");
    for (pdf, d2, cos) in SINGULAR_AREA_CONVERSIONS[2..].iter().copied() {
        let p = area_to_solid_angle_pdf(pdf, d2, cos);
        assert_eq!(p, 0.0, "({pdf}, {d2}, {cos}) gave {p}: singular or overflowing densities are rejected, never infinite");
    }
}

#[test]
fn power_heuristic_with_extreme_pdfs() {
    // a^2 would overflow f32 at 1e20; the ratio form does not.
    assert!((power_heuristic(1e20, 1.0) - 1.0).abs() < 1e-6);
    assert!(power_heuristic(1.0, 1e20) < 1e-30);
    assert_eq!(power_heuristic(1e20, 1e20), 0.5);
    assert_eq!(power_heuristic(f32::MAX, f32::MAX), 0.5);
    assert_eq!(power_heuristic(f32::INFINITY, 1.0), 1.0);
    assert_eq!(power_heuristic(0.0, 0.0), 0.0);
    assert_eq!(power_heuristic(0.0, 1.0), 0.0);
    assert_eq!(power_heuristic(1.0, 0.0), 1.0);
    assert_eq!(power_heuristic(f32::NAN, 1.0), 0.0);
    assert_eq!(power_heuristic(1.0, f32::NAN), 1.0);
    // The two weights of one pair sum to 1.
    for (a, b) in [(1.0f32, 2.0f32), (1e-30, 1e-29), (3e10, 7e9)] {
        assert!((power_heuristic(a, b) + power_heuristic(b, a) - 1.0).abs() < 1e-6);
    }
}

#[test]
fn orthonormal_bases_near_the_negative_pole() {
    for n in hard_normals() {
        let f = frame_from_normal(n);
        check_frame(n, f.tangent, f.bitangent);
    }
}

#[test]
fn triangle_light_sampling_for_tiny_and_huge_solid_angles() {
    // Irradiance at the origin (normal +z) from a triangle of unit radiance, estimated by light
    // sampling, against Lambert's exact formula for a polygon: E = 1/2 sum_i theta_i (n . g_i), g_i
    // the unit normal of the plane through the origin and edge i, theta_i the edge's angle.
    use strata::cpu::light::sample_light;
    use strata::device_data::scene_data::SceneData;
    use strata::scene::{Camera, Material, Scene, Triangle};
    let cases = [
        ("tiny (1e-4 at distance 1)", [Vec3::new(0.0, 0.0, 1.0), Vec3::new(1e-4, 0.0, 1.0), Vec3::new(0.0, 1e-4, 1.0)]),
        ("huge (100 across at height 0.01)", [Vec3::new(-50.0, -50.0, 0.01), Vec3::new(50.0, -50.0, 0.01), Vec3::new(0.0, 80.0, 0.01)]),
    ];
    for (name, vertices) in cases {
        let exact: f64 = (0..3)
            .map(|i| {
                let (a, b) = (vertices[i].as_dvec3().normalize(), vertices[(i + 1) % 3].as_dvec3().normalize());
                let theta = a.dot(b).clamp(-1.0, 1.0).acos();
                0.5 * theta * a.cross(b).normalize().z
            })
            .sum::<f64>()
            .abs();
        let scene = Scene {
            environment_map: None,
            name: name.into(),
            triangles: vec![Triangle { positions: vertices, normals: [Vec3::Z; 3], uvs: Default::default(), material: 0, motion: Vec::new(), tangents: None, colors: None, second_uvs: None }],
            materials: vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() }],
            textures: vec![],
            lights: vec![],
            camera: Camera::look_at("c", Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0),
            environment: Vec3::ZERO,
        };
        let data = SceneData::new(&scene, 4, 4);
        let n = 1_000usize;
        let (mut sum, mut sum2) = (0.0f64, 0.0f64);
        for i in 0..n {
            for j in 0..n {
                let u = [(i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32];
                let s = sample_light(&data, Vec3::ZERO, 0.5, u, 0.0);
                let value = if s.pdf > 0.0 { (s.radiance.x * s.wi.z.max(0.0) / s.pdf) as f64 } else { 0.0 };
                assert!(value.is_finite(), "{name}: a non-finite estimate at u {u:?}: {s:?}");
                sum += value;
                sum2 += value * value;
            }
        }
        let count = (n * n) as f64;
        let mean = sum / count;
        let standard_error = ((sum2 / count - mean * mean).max(0.0) / count).sqrt();
        assert!((mean - exact).abs() < 5.0 * standard_error + 1e-4 * exact, "{name}: light sampling gives {mean} +- {standard_error}, Lambert's formula {exact}");
    }
}
