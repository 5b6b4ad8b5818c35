//! KHR_mesh_quantization, as gltfpack writes it: a quantized copy of the Duck sample (positions
//! as normalized u16 under one uniform scale and offset on their node, normals as normalized i8,
//! texture coordinates as normalized u16), built here from the float original, and held to it.

use glam::Vec3;
use std::path::PathBuf;
use strata::scene::Scene;

pub const DUCK: &str = "tests/data/gltf-samples/Duck/Duck.gltf";

/// Half a step of each quantized attribute, in its own units: positions (before the node's
/// scale), normal components, texture coordinates.
pub struct Quanta {
    pub position: f32,
    pub normal: f32,
    pub uv: f32,
}

/// The Duck's JSON with its mesh quantized (and `KHR_mesh_quantization` listed as used and
/// required when `declared`), and the half-steps of the quantization.
pub fn quantized_duck(declared: bool) -> (String, Quanta) {
    let path = super::repo_path(DUCK);
    let (document, buffers, _) = gltf::import(&path).expect("the Duck sample loads");
    let mesh = document.meshes().next().unwrap();
    let primitive = mesh.primitives().next().unwrap();
    let reader = primitive.reader(|b| Some(&buffers[b.index()]));
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let normals: Vec<[f32; 3]> = reader.read_normals().unwrap().collect();
    let uvs: Vec<[f32; 2]> = reader.read_tex_coords(0).unwrap().into_f32().collect();
    let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();

    // gltfpack's scheme: one scale for all three axes (so the normal matrix stays a rotation),
    // the offset the box's corner; q = round((p - offset) / scale * 65535).
    let lo = positions.iter().fold(Vec3::splat(f32::INFINITY), |m, p| m.min(Vec3::from(*p)));
    let hi = positions.iter().fold(Vec3::splat(f32::NEG_INFINITY), |m, p| m.max(Vec3::from(*p)));
    let scale = (hi - lo).max_element();
    let mut blob: Vec<u8> = indices.iter().flat_map(|&i| (i as u16).to_le_bytes()).collect();
    while !blob.len().is_multiple_of(4) {
        blob.push(0);
    }
    let position_offset = blob.len();
    for p in &positions {
        for c in 0..3 {
            let q = ((p[c] - lo[c]) / scale * 65535.0).round() as u16;
            blob.extend(q.to_le_bytes());
        }
        blob.extend([0, 0]); // each element 4-byte aligned: stride 8
    }
    let normal_offset = blob.len();
    for n in &normals {
        blob.extend(n.map(|c| (c * 127.0).round() as i8 as u8));
        blob.push(0); // stride 4
    }
    let uv_offset = blob.len();
    for uv in &uvs {
        for c in uv {
            blob.extend(((c * 65535.0).round() as u16).to_le_bytes());
        }
    }
    let count = positions.len();
    let json = document.into_json();
    let root_node = &json.nodes[0];
    let camera_node = &json.nodes[1];
    let extensions = if declared { r#""extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"],"# } else { "" };
    let text = format!(
        r#"{{"asset":{{"version":"2.0"}},{extensions}"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{},{},{{"mesh":0,"translation":[{},{},{}],"scale":[{scale},{scale},{scale}]}}],
"cameras":{},"materials":{},"textures":{},"images":{},"samplers":{},
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":1,"NORMAL":2,"TEXCOORD_0":3}},"indices":0,"material":0}}]}}],
"accessors":[{{"bufferView":0,"componentType":5123,"count":{},"type":"SCALAR"}},
  {{"bufferView":1,"componentType":5123,"normalized":true,"count":{count},"type":"VEC3","min":[0,0,0],"max":[65535,65535,65535]}},
  {{"bufferView":2,"componentType":5120,"normalized":true,"count":{count},"type":"VEC3"}},
  {{"bufferView":3,"componentType":5123,"normalized":true,"count":{count},"type":"VEC2"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{}}},{{"buffer":0,"byteOffset":{position_offset},"byteLength":{},"byteStride":8}},
  {{"buffer":0,"byteOffset":{normal_offset},"byteLength":{},"byteStride":4}},{{"buffer":0,"byteOffset":{uv_offset},"byteLength":{},"byteStride":4}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        to_json(root_node),
        to_json(camera_node),
        lo.x,
        lo.y,
        lo.z,
        to_json(&json.cameras),
        to_json(&json.materials),
        to_json(&json.textures),
        to_json(&json.images),
        to_json(&json.samplers),
        indices.len(),
        2 * indices.len(),
        8 * count,
        4 * count,
        4 * count,
        blob.len(),
        super::base64(&blob)
    );
    (text, Quanta { position: 0.5 * scale / 65535.0, normal: 0.5 / 127.0, uv: 0.5 / 65535.0 })
}

/// JSON text of a glTF element (the crate's serializer).
fn to_json<T: serde::Serialize>(value: &T) -> String {
    gltf::json::serialize::to_string(value).expect("glTF JSON serializes")
}

/// Writes the quantized Duck beside a temp folder's other files and loads both.
pub fn load_both() -> (Scene, Scene, Quanta) {
    let (text, quanta) = quantized_duck(true);
    let dir = std::env::temp_dir().join(format!("strata-quantized-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let quantized_path: PathBuf = dir.join("duck-quantized.gltf");
    std::fs::write(&quantized_path, text).unwrap();
    let float = strata::scene::load(&super::repo_path(DUCK), None, None).unwrap().scene;
    let quantized = strata::scene::load(&quantized_path, None, None).unwrap().scene;
    let _ = std::fs::remove_dir_all(&dir);
    (float, quantized, quanta)
}

/// Every vertex of the quantized copy lies within half a step of the original's (the Duck's
/// root node scales positions by 0.01), every normal within the step of its components, every
/// texture coordinate within half its step (plus f32 rounding of the decode).
pub fn check_quantized_vertices_lie_within_half_a_step(float: &Scene, quantized: &Scene, quanta: &Quanta) {
    assert_eq!(float.triangles.len(), quantized.triangles.len());
    let position_bound = quanta.position * 0.01 * 3f32.sqrt() * 1.01 + 1e-6;
    let uv_bound = quanta.uv * 2f32.sqrt() * 1.01 + 1e-7;
    // A normal's components move by half a step each; renormalized, it turns by at most about
    // that much again.
    let normal_bound = 2.0 * quanta.normal * 3f32.sqrt();
    let (mut worst_p, mut worst_n, mut worst_uv) = (0f32, 0f32, 0f32);
    for (f, q) in float.triangles.iter().zip(&quantized.triangles) {
        for k in 0..3 {
            worst_p = worst_p.max((f.positions[k] - q.positions[k]).length());
            worst_n = worst_n.max((f.normals[k].normalize() - q.normals[k].normalize()).length());
            worst_uv = worst_uv.max((f.uvs[k] - q.uvs[k]).length());
        }
    }
    assert!(worst_p <= position_bound, "a position moved {worst_p}, more than {position_bound}");
    assert!(worst_n <= normal_bound, "a normal moved {worst_n}, more than {normal_bound}");
    assert!(worst_uv <= uv_bound, "a texture coordinate moved {worst_uv}, more than {uv_bound}");
}

/// The quantized Duck renders as the original does: the same paths from the same seed, so pixels
/// differ only where a path's choices flip on geometry moved by under half a quantum. The mean
/// of the per-pixel differences is zero within five standard errors (their own spread), the two
/// images' means agree to 1%, and nine pixels in ten agree to 1e-4 of the mean.
pub fn check_quantized_duck_renders_as_the_original(render: super::effects::Renderer) {
    use strata::device_data::scene_data::SceneData;
    use strata::render::RenderSettings;
    let (float, quantized, _) = load_both();
    let size = 48;
    let settings = RenderSettings { width: size, height: size, spp: 16, max_depth: 3, seed: 3, ..Default::default() };
    let a = render(&SceneData::new(&float, size, size), &settings);
    let b = render(&SceneData::new(&quantized, size, size), &settings);
    let luminance = |p: &strata::device_data::layouts::FilmPixel| (p.mean[0] + p.mean[1] + p.mean[2]) as f64 / 3.0;
    let d: Vec<f64> = a.iter().zip(&b).map(|(x, y)| luminance(x) - luminance(y)).collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let se = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    let image_mean = a.iter().map(luminance).sum::<f64>() / n;
    let identical = d.iter().filter(|x| x.abs() < 1e-4 * image_mean).count();
    eprintln!("quantized duck: mean difference {mean:.3e} (se {se:.3e}), image mean {image_mean:.4}, {identical} of {n} pixels within 1e-4");
    assert!(mean.abs() <= 5.0 * se + 1e-7, "the quantized copy's image differs by {mean:.3e} on average (standard error {se:.3e})");
    assert!((mean / image_mean).abs() < 0.01, "the quantized copy's image mean differs by {:.2}%", 100.0 * mean / image_mean);
    assert!(identical as f64 >= 0.9 * n, "only {identical} of {n} pixels agree to 1e-4");
}
