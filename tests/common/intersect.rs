//! Intersection: triangles, boxes, traversal and self-intersection, with their hard cases
//! (docs/hard-cases.md), written once against a `Tracer` so the cpu binary runs them on the CPU
//! reference and the gpu binary on the WGSL (`shaders/test/trace_test.wgsl`).

use glam::{DVec3, Vec3};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg32;
use strata::cpu::bvh::traverse_bvh;
use strata::cpu::intersect::{NO_HIT, intersect_triangle, prepare_watertight_ray};
use strata::device_data::scene_data::SceneData;
use strata::scene::{Camera, Material, Scene, Triangle};

/// `shaders/test/trace_test.wgsl`'s query: mode 0 closest hit, 1 any hit, 2 count every hit.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct TraceQuery {
    pub origin: [f32; 3],
    pub t_max: f32,
    pub direction: [f32; 3],
    pub mode: u32,
}

pub const CLOSEST: u32 = 0;
pub const ANY: u32 = 1;
pub const COUNT: u32 = 2;

/// Answers queries on a scene: (t, b1, b2, triangle) or, for COUNT, the count in the last slot.
pub type Tracer<'a> = &'a dyn Fn(&SceneData, &[TraceQuery]) -> Vec<[f32; 4]>;

pub fn query(origin: Vec3, direction: Vec3, t_max: f32, mode: u32) -> TraceQuery {
    TraceQuery { origin: origin.to_array(), t_max, direction: direction.to_array(), mode }
}

/// The CPU reference's answers, as the test kernel computes them.
pub fn cpu_trace(data: &SceneData, queries: &[TraceQuery]) -> Vec<[f32; 4]> {
    queries
        .iter()
        .map(|q| {
            let (o, d) = (Vec3::from(q.origin), Vec3::from(q.direction));
            if q.mode == COUNT {
                let ray = prepare_watertight_ray(o, d);
                let v = |t: u32, c: u32| Vec3::from_slice(&data.scene.triangle_vertices[(3 * t + c) as usize][..3]);
                let count = (0..data.params.triangle_count).filter(|&t| intersect_triangle(&ray, v(t, 0), v(t, 1), v(t, 2), q.t_max).hit).count();
                return [0.0, 0.0, 0.0, f32::from_bits(count as u32)];
            }
            let h = traverse_bvh(data, o, d, q.t_max, q.mode == ANY, 0.0);
            [h.t, h.b1, h.b2, f32::from_bits(h.triangle)]
        })
        .collect()
}

pub fn hit_triangle(result: &[f32; 4]) -> u32 {
    result[3].to_bits()
}

/// A scene of bare triangles (white, lit by the environment).
pub fn triangle_scene(triangles: &[[Vec3; 3]]) -> Scene {
    Scene {
        environment_map: None,
        name: "triangles".into(),
        triangles: triangles
            .iter()
            .map(|&positions| {
                let n = (positions[1] - positions[0]).cross(positions[2] - positions[0]).normalize_or(Vec3::Z);
                Triangle { positions, normals: [n; 3], uvs: Default::default(), material: 0, motion: Vec::new(), tangents: None, colors: None, second_uvs: None }
            })
            .collect(),
        materials: vec![Material::default()],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("origin", Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0),
        environment: Vec3::ONE,
    }
}

/// An icosphere (subdivided `levels` times) with every vertex moved radially by up to 2%, from a
/// fixed seed; shared vertices stay shared, so the mesh is closed. Returns triangles and vertices.
pub fn perturbed_sphere(levels: u32, seed: u64) -> (Vec<[Vec3; 3]>, Vec<Vec3>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut vertices: Vec<Vec3> = [[-1.0, t, 0.0], [1.0, t, 0.0], [-1.0, -t, 0.0], [1.0, -t, 0.0], [0.0, -1.0, t], [0.0, 1.0, t], [0.0, -1.0, -t], [0.0, 1.0, -t], [t, 0.0, -1.0], [t, 0.0, 1.0], [-t, 0.0, -1.0], [-t, 0.0, 1.0]]
        .iter()
        .map(|v| Vec3::from(*v).normalize())
        .collect();
    let mut faces: Vec<[usize; 3]> = vec![
        [0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4], [11, 10, 2], [10, 7, 6], [7, 1, 8],
        [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8], [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut midpoints = std::collections::HashMap::new();
        let mut mid = |a: usize, b: usize, vertices: &mut Vec<Vec3>| {
            *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
                vertices.push(((vertices[a] + vertices[b]) * 0.5).normalize());
                vertices.len() - 1
            })
        };
        let mut next = Vec::new();
        for [a, b, c] in faces {
            let (ab, bc, ca) = (mid(a, b, &mut vertices), mid(b, c, &mut vertices), mid(c, a, &mut vertices));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let mut rng = Pcg32::seed_from_u64(seed);
    for v in &mut vertices {
        *v *= 1.0 + 0.02 * (rng.random::<f32>() * 2.0 - 1.0);
    }
    (faces.iter().map(|f| f.map(|i| vertices[i])).collect(), vertices)
}

/// Rays from points inside a closed, perturbed sphere toward every vertex and every edge midpoint
/// (the hardest places for cracks) must all hit it.
pub fn check_watertight_sphere(trace: Tracer) {
    let (triangles, vertices) = perturbed_sphere(3, 11);
    let data = SceneData::new(&triangle_scene(&triangles), 4, 4);
    let mut targets = vertices.clone();
    for t in &triangles {
        targets.extend([(t[0] + t[1]) * 0.5, (t[1] + t[2]) * 0.5, (t[2] + t[0]) * 0.5]);
    }
    let mut rng = Pcg32::seed_from_u64(12);
    let mut queries = Vec::new();
    for _ in 0..8 {
        let origin = (Vec3::new(rng.random(), rng.random(), rng.random()) - Vec3::splat(0.5)) * 0.6;
        queries.extend(targets.iter().map(|&p| query(origin, (p - origin).normalize(), f32::MAX, CLOSEST)));
    }
    let results = trace(&data, &queries);
    let escaped = results.iter().filter(|r| hit_triangle(r) == NO_HIT).count();
    assert_eq!(escaped, 0, "{escaped} of {} rays toward vertices and edges escaped the closed sphere", queries.len());
}

/// A consistently wound grid of 2 x 8 x 8 triangles on integer coordinates, and rays straight
/// down through points exactly on its edges, diagonals and vertices: each must be counted by
/// exactly one triangle (the top-left rule), none by two, none by none.
pub fn check_shared_edges_hit_once(trace: Tracer) {
    let mut triangles = Vec::new();
    for y in 0..8 {
        for x in 0..8 {
            let p = |dx: i32, dy: i32| Vec3::new((x + dx) as f32, (y + dy) as f32, 0.0);
            triangles.push([p(0, 0), p(1, 0), p(1, 1)]);
            triangles.push([p(0, 0), p(1, 1), p(0, 1)]);
        }
    }
    let data = SceneData::new(&triangle_scene(&triangles), 4, 4);
    let mut queries = Vec::new();
    // Interior points only: the grid's own boundary belongs to one triangle or none.
    for i in 1..64 {
        for j in 1..64 {
            let (x, y) = (i as f32 / 8.0, j as f32 / 8.0);
            let on_edge = x.fract() == 0.0 || y.fract() == 0.0 || x.fract() == y.fract();
            if on_edge && x < 8.0 && y < 8.0 {
                for direction in [Vec3::NEG_Z, Vec3::Z] {
                    queries.push(query(Vec3::new(x, y, -direction.z * 3.0), direction, f32::MAX, COUNT));
                }
            }
        }
    }
    let results = trace(&data, &queries);
    for (q, r) in queries.iter().zip(&results) {
        assert_eq!(r[3].to_bits(), 1, "a ray through ({}, {}) along {:?} is counted by {} triangles", q.origin[0], q.origin[1], q.direction, r[3].to_bits());
    }
}

/// Degenerate triangles (repeated vertices, zero area, collinear, a NaN-free sliver of zero width)
/// are never hit and never give NaN, from any side.
pub fn check_degenerate_triangles(trace: Tracer) {
    let degenerate = [
        [Vec3::ZERO, Vec3::ZERO, Vec3::ZERO],
        [Vec3::ZERO, Vec3::X, Vec3::X],
        [Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        [Vec3::new(-1.0, 0.5, 0.0), Vec3::new(0.0, 0.5, 0.0), Vec3::new(1.0, 0.5, 0.0)],
        [Vec3::Y, Vec3::Y * 3.0, Vec3::Y * 2.0],
    ];
    let data = SceneData::new(&triangle_scene(&degenerate), 4, 4);
    let mut rng = Pcg32::seed_from_u64(13);
    let mut queries = Vec::new();
    for _ in 0..2000 {
        let target = Vec3::new(rng.random::<f32>() * 3.0 - 1.0, rng.random::<f32>() * 3.0 - 0.5, 0.0);
        let origin = Vec3::new(rng.random::<f32>() - 0.5, rng.random::<f32>() - 0.5, 1.0 + rng.random::<f32>()) * if rng.random::<bool>() { 1.0 } else { -1.0 };
        queries.push(query(origin, (target - origin).normalize(), f32::MAX, CLOSEST));
    }
    // And rays along the lines the degenerate triangles lie on.
    queries.push(query(Vec3::new(-5.0, 0.0, 0.0), Vec3::X, f32::MAX, CLOSEST));
    queries.push(query(Vec3::new(-5.0, 0.5, 0.0), Vec3::X, f32::MAX, CLOSEST));
    queries.push(query(Vec3::new(0.0, -5.0, 0.0), Vec3::Y, f32::MAX, CLOSEST));
    for (q, r) in queries.iter().zip(trace(&data, &queries)) {
        assert_eq!(hit_triangle(&r), NO_HIT, "{q:?} hit a degenerate triangle: {r:?}");
        assert!(r[..3].iter().all(|x| !x.is_nan()), "{q:?} produced NaN: {r:?}");
    }
}

/// A right triangle scaled by s, shot at from distance 10 s through random points of its bounding
/// square: half should hit at every scale (1, 1e-3, 1e-5, 1e-8), with the same rays (scaled) giving
/// the same answers away from the hypotenuse.
pub fn check_tiny_triangles(trace: Tracer) {
    let mut rng = Pcg32::seed_from_u64(14);
    let points: Vec<(f32, f32)> = (0..20_000).map(|_| (rng.random(), rng.random())).collect();
    let mut fractions = Vec::new();
    for scale in [1.0f32, 1e-3, 1e-5, 1e-8] {
        let data = SceneData::new(&triangle_scene(&[[Vec3::ZERO, Vec3::X * scale, Vec3::Y * scale]]), 4, 4);
        let origin = Vec3::new(0.3, 0.4, 10.0) * scale;
        let queries: Vec<TraceQuery> = points.iter().map(|&(x, y)| query(origin, (Vec3::new(x, y, 0.0) * scale - origin).normalize(), f32::MAX, CLOSEST)).collect();
        let results = trace(&data, &queries);
        for (&(x, y), r) in points.iter().zip(&results) {
            // Away from the hypotenuse x + y = 1 (by far more than rounding), the answer is known.
            if (x + y - 1.0).abs() > 1e-3 {
                assert_eq!(hit_triangle(r) != NO_HIT, x + y < 1.0, "scale {scale}: the ray through ({x}, {y}) of the square");
            }
        }
        let hits = results.iter().filter(|r| hit_triangle(r) != NO_HIT).count() as f64 / points.len() as f64;
        fractions.push(hits);
    }
    for f in &fractions {
        // Binomial: 20000 rays, p = 0.5, 5 sigma = 0.018.
        assert!((f - 0.5).abs() < 0.018, "hit fractions by scale {fractions:?}");
    }
}

/// Intersection in f64 (Moller-Trumbore), the reference for large coordinates.
fn reference_hit(o: DVec3, d: DVec3, p: [DVec3; 3]) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let h = d.cross(e2);
    let det = e1.dot(h);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - p[0];
    let b1 = s.dot(h) / det;
    let q = s.cross(e1);
    let b2 = d.dot(q) / det;
    let t = e2.dot(q) / det;
    Some((t, b1, b2))
}

/// Triangles at offsets from 1e3 to 1e6, sized a hundredth of their distance from the origin, shot
/// at from nearby: where the f64 reference puts the hit point farther from every edge than f32
/// can resolve (a guard band of 1e-3 in barycentrics, wider for grazing rays), the watertight test
/// must agree on hit or miss, and t must agree to 1e-5 relative (more for grazing rays, along
/// which the hit point is ill-conditioned). Near-parallel rays (1e-3 to 1e-6 rad off the plane) too.
pub fn check_large_coordinates_and_grazing_rays(trace: Tracer) {
    let mut rng = Pcg32::seed_from_u64(15);
    for offset in [1e3f32, 1e4, 1e5, 1e6] {
        let size = offset * 1e-2;
        let base = Vec3::new(offset, -offset * 0.5, offset * 0.25);
        let p = [base, base + Vec3::new(size, 0.0, 0.1 * size), base + Vec3::new(0.2 * size, size, -0.3 * size)];
        let data = SceneData::new(&triangle_scene(&[p]), 4, 4);
        let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let mut queries = Vec::new();
        for i in 0..4000 {
            let target = p[0] + (p[1] - p[0]) * (rng.random::<f32>() * 1.4 - 0.2) + (p[2] - p[0]) * (rng.random::<f32>() * 1.4 - 0.2);
            let origin = if i % 2 == 0 {
                target + (normal + Vec3::new(rng.random(), rng.random(), rng.random()) - Vec3::splat(0.5)).normalize() * size * 3.0
            } else {
                // Grazing: nearly in the plane, from far along it.
                let along = (p[1] - p[0]).normalize();
                let angle = 10f32.powf(-3.0 - 3.0 * rng.random::<f32>());
                target - (along + normal * angle).normalize() * size * 2.0
            };
            queries.push(query(origin, (target - origin).normalize(), f32::MAX, CLOSEST));
        }
        let results = trace(&data, &queries);
        let to_d = |v: Vec3| DVec3::new(v.x as f64, v.y as f64, v.z as f64);
        let mut checked = 0;
        for (q, r) in queries.iter().zip(&results) {
            assert!(r[..3].iter().all(|x| !x.is_nan()), "offset {offset}: NaN for {q:?}");
            let Some((t, b1, b2)) = reference_hit(to_d(q.origin.into()), to_d(q.direction.into()), p.map(to_d)) else { continue };
            let b0 = 1.0 - b1 - b2;
            let margin = b0.abs().min(b1.abs()).min(b2.abs());
            // The guard band: 1e-3, widened for grazing rays, along which an ulp of rounding moves
            // the hit point by ulp * t / cos(theta), here measured in triangle sizes.
            let cos = (to_d(normal).dot(to_d(q.direction.into()))).abs();
            let band = 1e-3 + 64.0 * f32::EPSILON as f64 * (t / size as f64) / cos;
            if margin < band || t <= 0.0 {
                continue;
            }
            checked += 1;
            let inside = b0 > 0.0 && b1 > 0.0 && b2 > 0.0;
            let hit = hit_triangle(r) != NO_HIT;
            assert_eq!(hit, inside, "offset {offset}: f64 says inside = {inside} (b = {b0:.5}, {b1:.5}, {b2:.5}) for {q:?}");
            if hit {
                // t along a grazing ray is ill-conditioned in the same way.
                let tolerance = 1e-5 + 64.0 * f32::EPSILON as f64 / cos;
                assert!(((r[0] as f64 - t) / t).abs() < tolerance, "offset {offset}: t {} against {t} (cos {cos:e})", r[0]);
            }
        }
        assert!(checked > 2000, "offset {offset}: only {checked} rays outside the guard band");
    }
}

/// Boxes hit by rays with zero direction components, from origins exactly on their faces: no
/// NaN, and the answer the geometry gives (the ray runs along the face: it touches the box).
pub fn check_slab_edge_cases(trace: Tracer) {
    // One triangle filling the box [0,1]^2 x {0.5}; its BVH root box is [0,1] x [0,1] x [0.5,0.5].
    let data = SceneData::new(&triangle_scene(&[[Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 0.0, 0.5), Vec3::new(0.0, 1.0, 0.5)]]), 4, 4);
    let cases = [
        // Straight down through the triangle from an origin on the box's top face plane.
        (Vec3::new(0.25, 0.25, 0.5), Vec3::NEG_Z, false),
        (Vec3::new(0.25, 0.25, 2.0), Vec3::NEG_Z, true),
        // Along x with zero y and z components, in the triangle's plane: grazing, no hit, no NaN.
        (Vec3::new(-1.0, 0.25, 0.5), Vec3::X, false),
        // Origin exactly on the box's x = 0 face, pointing in and down.
        (Vec3::new(0.0, 0.25, 1.0), Vec3::new(0.2, 0.0, -1.0).normalize(), true),
        // Zero components, missing the box entirely.
        (Vec3::new(2.0, 2.0, 2.0), Vec3::NEG_Z, false),
    ];
    let queries: Vec<TraceQuery> = cases.iter().map(|(o, d, _)| query(*o, *d, f32::MAX, CLOSEST)).collect();
    for ((o, d, expected), r) in cases.iter().zip(trace(&data, &queries)) {
        assert!(r[..3].iter().all(|x| !x.is_nan()), "NaN for origin {o} direction {d}");
        assert_eq!(hit_triangle(&r) != NO_HIT, *expected, "origin {o} direction {d}: {r:?}");
    }
}

/// Rays spawned from hit points on triangles whose coordinates range from 1e-8 to 1e8 (and tiny
/// triangles far from the origin) never hit their own triangle again: primary rays hit the
/// triangle, the hit point is rebuilt from barycentrics with its error bound, and secondary rays
/// leave from the offset origin, in random directions on the normal's side (reflection) and on
/// the other side (transmission). `spawn` answers (hit triangle of the primary, of the secondary).
pub type Spawner<'a> = &'a dyn Fn(&SceneData, &[TraceQuery]) -> Vec<[f32; 4]>;

pub fn self_intersection_cases() -> Vec<(String, [Vec3; 3])> {
    // Walls in coordinate planes (a coordinate exactly 0 everywhere, as the Cornell box has): the
    // offset must still leave the plane.
    let mut cases = vec![
        ("the plane x = 0".to_string(), [Vec3::new(0.0, 0.0, 0.0), Vec3::new(0.0, 5.0, 0.3), Vec3::new(0.0, 1.0, 5.0)]),
        ("the plane z = 0 far out".to_string(), [Vec3::new(1e5, 2e5, 0.0), Vec3::new(1e5 + 10.0, 2e5, 0.0), Vec3::new(1e5, 2e5 + 10.0, 0.0)]),
    ];
    for scale in [1e-8f32, 1e-4, 1.0, 1e4, 1e8] {
        cases.push((format!("size {scale:e} at the origin"), [Vec3::ZERO, Vec3::new(scale, 0.1 * scale, 0.0), Vec3::new(0.3 * scale, scale, 0.2 * scale)]));
        let far = Vec3::new(scale, -0.7 * scale, 0.4 * scale);
        let size = (scale * 1e-3).max(1e-8);
        cases.push((format!("size {size:e} at {scale:e}"), [far, far + Vec3::new(size, 0.0, 0.3 * size), far + Vec3::new(0.1 * size, size, -0.2 * size)]));
    }
    cases
}

pub fn check_self_intersection(spawn: Spawner) {
    let mut rng = Pcg32::seed_from_u64(16);
    for (name, triangle) in self_intersection_cases() {
        let data = SceneData::new(&triangle_scene(&[triangle]), 4, 4);
        let normal = (triangle[1] - triangle[0]).cross(triangle[2] - triangle[0]).normalize();
        let size = (triangle[1] - triangle[0]).length();
        let mut queries = Vec::new();
        for _ in 0..4000 {
            let (b1, b2) = (rng.random::<f32>(), rng.random::<f32>());
            let (b1, b2) = if b1 + b2 > 1.0 { (1.0 - b1, 1.0 - b2) } else { (b1, b2) };
            let target = triangle[0] + (triangle[1] - triangle[0]) * b1 + (triangle[2] - triangle[0]) * b2;
            let side = if rng.random::<bool>() { normal } else { -normal };
            let origin = target + (side + (Vec3::new(rng.random(), rng.random(), rng.random()) - Vec3::splat(0.5))).normalize() * size;
            queries.push(query(origin, (target - origin).normalize(), f32::MAX, CLOSEST));
        }
        let results = spawn(&data, &queries);
        let primaries = results.iter().filter(|r| r[0].to_bits() != NO_HIT).count();
        let rehits = results.iter().filter(|r| r[0].to_bits() != NO_HIT && r[1].to_bits() != NO_HIT).count();
        assert!(primaries > 3000, "{name}: only {primaries} primary rays hit");
        assert_eq!(rehits, 0, "{name}: {rehits} of {primaries} spawned rays hit their own triangle again");
    }
}

/// The CPU twin of `spawn_test` in `shaders/test/trace_test.wgsl`.
pub fn cpu_spawn(data: &SceneData, queries: &[TraceQuery]) -> Vec<[f32; 4]> {
    use strata::cpu::bsdf::sample_lambert;
    use strata::cpu::bvh::trace_closest;
    use strata::cpu::intersect::offset_ray_origin;
    use strata::cpu::rng::{pcg4d, u32_to_unit_float};
    use strata::cpu::surface::surface_at;
    let none = f32::from_bits(NO_HIT);
    queries
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let direction = Vec3::from(q.direction);
            let primary = trace_closest(data, q.origin.into(), direction, 0.0);
            if primary.triangle == NO_HIT {
                return [none, none, 0.0, 0.0];
            }
            let s = surface_at(data, primary.triangle, primary.b1, primary.b2, direction, 0.0, 0.0);
            let h = pcg4d([i as u32, 0x5a5a, 0, 0]);
            let side = if i % 2 == 0 { 1.0 } else { -1.0 };
            let wi = sample_lambert(side * s.geometric_normal, [u32_to_unit_float(h[0]), u32_to_unit_float(h[1])]);
            let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, wi);
            let secondary = trace_closest(data, origin, wi, 0.0);
            [f32::from_bits(primary.triangle), f32::from_bits(secondary.triangle), secondary.t, 0.0]
        })
        .collect()
}

/// The Cornell box at 1e-4 (at the origin) and at 1e5 (moved 1e5 away) renders like the
/// unscaled one, on the same sample stream: no acne (dark speckles where rays re-hit their own
/// surface), no light leaking into the contact shadows of the blocks. Images agree in mean within
/// 3 standard errors, and pixel by pixel.
pub fn check_scaled_scenes_render_alike(render: &dyn Fn(&SceneData, u32, u32, u32) -> Vec<strata::device_data::layouts::FilmPixel>) {
    use super::{cpu_path_radiance, estimate, film_mean, load_scene, whole_image_pass};
    let (width, height, spp) = (48, 48, 16);
    let reference_data = SceneData::new(&load_scene("scenes/cornell-box.gltf"), width, height);
    let reference = render(&reference_data, width, height, spp);
    let spread = estimate(&cpu_path_radiance(&reference_data, &whole_image_pass(width, height, spp, 0, 8, 0)));
    let reference_mean = film_mean(&reference);
    for file in ["scenes/hard/cornell-tiny.gltf", "scenes/hard/cornell-huge.gltf"] {
        let data = SceneData::new(&load_scene(file), width, height);
        let film = render(&data, width, height, spp);
        let mean = film_mean(&film);
        for c in 0..3 {
            let z = (mean[c] - reference_mean[c]) / spread.standard_error[c];
            assert!(z.abs() < 3.0, "{file}: channel {c} mean {} against {} (z = {z:.2})", mean[c], reference_mean[c]);
        }
        // Same samples, same paths, except where rounding sends one elsewhere.
        let differing = film.iter().zip(&reference).filter(|(a, b)| (0..3).any(|c| (a.mean[c] - b.mean[c]).abs() > 0.02 * b.mean[c].max(0.05))).count();
        assert!(differing * 100 < film.len(), "{file}: {differing} of {} pixels differ by more than 2% from the unscaled box", film.len());
    }
}
