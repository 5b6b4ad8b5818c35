//! The warps on the CPU twin: every check of `tests/common/warps.rs` (the GPU binary runs them
//! on the WGSL), and the tests of the CPU's own helpers.

use crate::common::chi2::chi2_survival;
use crate::common::warps::*;
use glam::Vec3;

#[test]
fn chi2_survival_matches_tabulated_quantiles() {
    // Critical values from standard chi-squared tables.
    for (x, k, p) in [(3.841_459, 1.0, 0.05), (6.634_897, 1.0, 0.01), (123.225_2, 99.0, 0.05), (148.230_5, 99.0, 0.001), (18.307_04, 10.0, 0.05)] {
        let q = chi2_survival(x, k);
        assert!((q - p).abs() < 1e-4 * p.max(1e-3) * 10.0, "Q({x}, {k}) = {q}, expected {p}");
    }
}

#[test]
fn every_warp_passes_chi_squared_and_undoes_itself_on_the_cpu() {
    check_every_warp(&cpu_sampling, false, 0);
}

#[test]
fn naive_polar_map_is_not_uniform_on_the_disk() {
    check_naive_polar_map_is_not_uniform(&cpu_sampling);
}

#[test]
fn inverses_undo_their_warps() {
    check_inverses_undo_their_warps(&cpu_sampling);
}

#[test]
fn exact_edge_inputs_give_finite_in_domain_results() {
    check_exact_edge_inputs(&cpu_sampling);
}

#[test]
fn rejection_accepts_pi_over_four_of_its_candidates() {
    check_rejection_accepts_pi_over_four(&cpu_sampling);
}

#[test]
fn warps_and_helpers_at_their_singular_points() {
    check_singular_points(&cpu_sampling, false);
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
