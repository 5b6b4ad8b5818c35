//! Helpers shared by the cpu and gpu test binaries.
#![allow(dead_code)]

pub mod bsdf;
pub mod adaptive;
pub mod bvh;
pub mod chi2;
pub mod distribution;
pub mod effects;
pub mod examples;
pub mod intersect;
pub mod part;
pub mod pose;
pub mod quantization;
pub mod refine;
pub mod tiles;
pub mod warps;

use glam::Vec3;
use std::path::PathBuf;
use strata::cpu::wavefront::trace_path;
use strata::device_data::layouts::PassParams;
use strata::device_data::scene_data::SceneData;
use strata::scene::Scene;

pub fn repo_path(relative: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(relative)
}

pub fn load_scene(relative: &str) -> Scene {
    strata::scene::load(&repo_path(relative), None, None).unwrap().scene
}

/// The furnace: inside a closed sphere with albedo 0.5 emitting 0.5 on both sides, L = 1.
pub fn furnace() -> Scene {
    load_scene("scenes/furnace.gltf")
}

/// One batch covering every pixel with `spp` samples from sample index `first_sample`.
pub fn whole_image_pass(width: u32, height: u32, spp: u32, first_sample: u32, max_depth: u32, seed: u32) -> PassParams {
    let pixel_count = width * height;
    PassParams {
        width,
        height,
        max_depth,
        seed,
        first_sample,
        samples_per_pixel: spp,
        first_pixel: 0,
        pixel_count,
        path_count: pixel_count * spp,
        // Set by Wavefront::submit_batch.
        queue_capacity: 0,
        footprint_spread: 0.0,
        listed_pixels: 0,
        tile_first_pixel: 0,
    }
}

/// Radiance of every path of a batch on the CPU reference, in path order.
pub fn cpu_path_radiance(scene: &SceneData, pass: &PassParams) -> Vec<Vec3> {
    use rayon::prelude::*;
    (0..pass.path_count).into_par_iter().map(|i| Vec3::from(trace_path(scene, pass, i, None).0.radiance)).collect()
}

/// Mean and standard error of the mean, per channel, in f64.
pub struct MeanEstimate {
    pub mean: [f64; 3],
    pub standard_error: [f64; 3],
}

pub fn estimate(samples: &[Vec3]) -> MeanEstimate {
    let n = samples.len() as f64;
    let mut mean = [0.0; 3];
    for s in samples {
        for c in 0..3 {
            mean[c] += s[c] as f64 / n;
        }
    }
    let mut variance = [0.0; 3];
    for s in samples {
        for c in 0..3 {
            variance[c] += (s[c] as f64 - mean[c]).powi(2) / (n - 1.0);
        }
    }
    MeanEstimate { mean, standard_error: variance.map(|v| (v / n).sqrt()) }
}

/// Luminance-free channel mean of a film.
pub fn film_mean(film: &[strata::device_data::layouts::FilmPixel]) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    for p in film {
        for c in 0..3 {
            sum[c] += p.mean[c] as f64;
        }
    }
    sum.map(|s| s / film.len() as f64)
}

/// A 20 x 20 diffuse square in the z = 0 plane (albedo 0.5, facing +z), seen from straight above,
/// lit by one punctual light of `kind` at height `h` above the origin pointing down (or, for a
/// directional light, shining straight down).
pub fn lit_plane(kind: strata::scene::PunctualLightKind, h: f32, intensity: f32) -> Scene {
    use strata::scene::{Camera, Material, PunctualLight, Triangle};
    let corner = |x: f32, y: f32| Vec3::new(x, y, 0.0);
    let quad = [corner(-10.0, -10.0), corner(10.0, -10.0), corner(10.0, 10.0), corner(-10.0, 10.0)];
    let triangle = |a: usize, b: usize, c: usize| Triangle {
        positions: [quad[a], quad[b], quad[c]],
        normals: [Vec3::Z; 3],
        uvs: Default::default(),
        material: 0,
        motion: Vec::new(),
        tangents: None, colors: None, second_uvs: None,
    };
    Scene {
        environment_map: None,
        name: "lit plane".into(),
        triangles: vec![triangle(0, 1, 2), triangle(0, 2, 3)],
        materials: vec![Material { base_color: Vec3::splat(0.5), ..Default::default() }],
        textures: vec![],
        lights: vec![PunctualLight {
            name: "light".into(),
            kind,
            position: Vec3::new(0.0, 0.0, h),
            direction: -Vec3::Z,
            intensity: Vec3::splat(intensity),
        }],
        camera: Camera::look_at("above", Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, Vec3::Y, 1e-4),
        environment: Vec3::ZERO,
    }
}

/// The black furnace: inside a closed sphere that emits `radiance` and reflects nothing, every
/// path has exactly that value: zero variance.
pub fn black_furnace(radiance: f32) -> Scene {
    let mut scene = furnace();
    scene.materials = vec![strata::scene::Material { base_color: Vec3::ZERO, emission: Vec3::splat(radiance), double_sided: true, ..Default::default() }];
    scene
}

/// The furnace with three triangles that reflect 1e30 times what they receive: paths that bounce
/// off them carry samples around 1e30 to the film (finite arithmetic all the way, so both devices
/// compute the same ones); the others do not.
pub fn poisoned_furnace() -> Scene {
    let mut scene = furnace();
    let base = scene.materials[0].clone();
    scene.materials.push(strata::scene::Material { base_color: Vec3::splat(1e30), ..base.clone() });
    // Three triangles in front of the camera (which looks along -z from the centre).
    let mut in_front: Vec<usize> = (0..scene.triangles.len()).collect();
    in_front.sort_by(|&a, &b| {
        let z = |i: usize| scene.triangles[i].positions.iter().map(|p| p.z).sum::<f32>();
        z(a).total_cmp(&z(b))
    });
    for &t in in_front.iter().take(3) {
        scene.triangles[t].material = 1;
    }
    scene
}

/// Standard base64 with padding, for data URIs in the glTF files tests build.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}
