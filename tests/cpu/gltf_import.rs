//! glTF import: every sample of tests/data/gltf-samples loads (or fails as documented), specific samples give known
//! answers, and broken files give errors that name the file and the cause, never a panic.

use glam::{Quat, Vec2, Vec3};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use crate::common::base64;
use strata::scene::gltf::{load_file, load_slice};
use strata::scene::{LoadedScene, Projection, PunctualLightKind, Scene, Wrap};

// ---------------------------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------------------------

/// The Khronos samples, copied unchanged from ../shared/gltf-samples (licenses and attributions in
/// its README.md) so the tests run from any clone.
fn samples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-samples")
}

fn sample(relative: &str) -> PathBuf {
    samples_dir().join(relative)
}

fn load_sample(relative: &str) -> LoadedScene {
    let path = sample(relative);
    load_file(&path, None, None).unwrap_or_else(|e| panic!("{relative} should load: {e}"))
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).abs().max_element() <= tolerance
}

fn assert_close(a: Vec3, b: Vec3, tolerance: f32, what: &str) {
    assert!(close(a, b, tolerance), "{what}: got {a}, expected {b} (tolerance {tolerance})");
}

/// Does any triangle of the scene have a corner at `p`?
fn has_vertex(scene: &Scene, p: Vec3) -> bool {
    scene.triangles.iter().any(|t| t.positions.iter().any(|&q| close(q, p, 1e-5)))
}

/// A folder under the system temp dir, unique to this test run, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> TempDir {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let unique = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("strata-gltf-{tag}-{}-{nanos}-{unique}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create temp dir");
        TempDir(dir)
    }

    fn write(&self, name: &str, bytes: impl AsRef<[u8]>) -> PathBuf {
        let path = self.0.join(name);
        std::fs::write(&path, bytes).expect("write temp file");
        path
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The binary buffer of one indexed mesh: u16 indices padded to 4 bytes, then f32 positions.
fn mesh_buffer(positions: &[[f32; 3]], indices: &[u16]) -> Vec<u8> {
    let mut blob: Vec<u8> = indices.iter().flat_map(|i| i.to_le_bytes()).collect();
    while !blob.len().is_multiple_of(4) {
        blob.push(0);
    }
    blob.extend(positions.iter().flatten().flat_map(|c| c.to_le_bytes()));
    blob
}

/// The JSON members (no braces) of one mesh "tri": meshes, buffers, bufferViews, accessors.
/// `uri` is `None` for an embedded data URI. Tests corrupt the result by text replacement, so
/// the layout is fixed: `"byteLength":N` of the buffer comes first.
fn mesh_members(positions: &[[f32; 3]], indices: &[u16], uri: Option<&str>) -> String {
    let blob = mesh_buffer(positions, indices);
    let index_bytes = indices.len() * 2;
    let position_offset = index_bytes.div_ceil(4) * 4;
    let uri = match uri {
        Some(uri) => uri.to_string(),
        None => format!("data:application/octet-stream;base64,{}", base64(&blob)),
    };
    format!(
        r#""buffers":[{{"byteLength":{len},"uri":"{uri}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{index_bytes}}},{{"buffer":0,"byteOffset":{position_offset},"byteLength":{position_bytes}}}],
"accessors":[{{"bufferView":0,"componentType":5123,"count":{index_count},"type":"SCALAR"}},{{"bufferView":1,"componentType":5126,"count":{vertex_count},"type":"VEC3","min":[0,0,0],"max":[1,1,1]}}],
"meshes":[{{"name":"tri","primitives":[{{"attributes":{{"POSITION":1}},"indices":0}}]}}]"#,
        len = blob.len(),
        position_bytes = positions.len() * 12,
        index_count = indices.len(),
        vertex_count = positions.len(),
    )
}

pub(crate) const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// A complete document: the mesh of `mesh_members`, one node using it, one scene.
pub(crate) fn triangle_document(positions: &[[f32; 3]], indices: &[u16]) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
{}}}"#,
        mesh_members(positions, indices, None)
    )
}

/// `triangle_document` with `members` (JSON members: the materials, and any images and textures
/// they use) before its meshes, and material 0 on its triangle.
fn material_document(members: &str) -> String {
    let document = replace_once(&triangle_document(&TRIANGLE, &[0, 1, 2]), r#""meshes":"#, &format!("{members},\"meshes\":"));
    replace_once(&document, r#""indices":0}"#, r#""indices":0,"material":0}"#)
}

/// Replaces exactly one occurrence of `from` (so a test cannot silently corrupt nothing).
fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "{from:?} should occur once in the test document");
    text.replacen(from, to, 1)
}

/// Writes `document` as `name` into a fresh temp dir and loads it; the error must name the file
/// and contain `cause`.
fn expect_error(name: &str, document: impl AsRef<[u8]>, cause: &str) -> String {
    let dir = TempDir::new("bad");
    let path = dir.write(name, document);
    expect_error_at(&path, cause)
}

fn expect_error_at(path: &Path, cause: &str) -> String {
    let message = match load_file(path, None, None) {
        Ok(_) => panic!("{} should fail to load ({cause})", path.display()),
        Err(e) => e.to_string(),
    };
    let file_name = path.file_name().unwrap().to_string_lossy();
    assert!(message.contains(file_name.as_ref()), "error should name the file {file_name}: {message}");
    assert!(message.contains(cause), "error should say {cause:?}: {message}");
    message
}

/// Structural sanity every imported scene must satisfy.
fn check_scene_invariants(scene: &Scene, what: &str) {
    assert!(!scene.triangles.is_empty(), "{what}: no triangles");
    for (i, t) in scene.triangles.iter().enumerate() {
        assert!(t.positions.iter().all(|p| p.is_finite()), "{what}: triangle {i} has non-finite positions");
        assert!(t.area() > 0.0, "{what}: triangle {i} is degenerate");
        for n in t.normals {
            assert!((n.length() - 1.0).abs() < 1e-4, "{what}: triangle {i} has a non-unit normal {n}");
        }
        assert!(t.uvs.iter().all(|uv| uv.is_finite()), "{what}: triangle {i} has non-finite uvs");
        assert!((t.material as usize) < scene.materials.len(), "{what}: triangle {i} material out of range");
    }
    for m in &scene.materials {
        if let Some(t) = m.base_color_texture {
            assert!((t as usize) < scene.textures.len(), "{what}: material {} texture out of range", m.name);
        }
    }
    for t in &scene.textures {
        assert_eq!(t.texels.len(), (t.width * t.height) as usize, "{what}: texture {} size", t.name);
    }
    let c = &scene.camera;
    for (name, v) in [("forward", c.forward), ("up", c.up), ("right", c.right)] {
        assert!((v.length() - 1.0).abs() < 1e-4, "{what}: camera {name} is not unit length: {v}");
    }
    assert!(c.forward.dot(c.up).abs() < 1e-4 && c.forward.dot(c.right).abs() < 1e-4 && c.up.dot(c.right).abs() < 1e-4);
    match c.projection {
        Projection::Perspective { yfov } => assert!(yfov > 0.0 && yfov < std::f32::consts::PI, "{what}: yfov {yfov}"),
        Projection::Orthographic { ymag } => assert!(ymag > 0.0 && ymag.is_finite(), "{what}: ymag {ymag}"),
    }
    assert!(scene.environment == Vec3::ZERO || scene.environment == Vec3::ONE);
}

// ---------------------------------------------------------------------------------------------
// The shared samples
// ---------------------------------------------------------------------------------------------

/// Samples that must fail, with a word of the expected message. valid_full.gltf is the
/// KHR_lights_punctual test file of glTF-Validator: one spot light and no geometry.
const EXPECTED_FAILURES: &[(&str, &str)] = &[("valid_full.gltf", "nothing to render")];

#[test]
fn every_sample_loads_or_fails_as_documented() {
    let mut files = Vec::new();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(samples_dir())
        .expect("the shared glTF samples folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    folders.sort();
    for folder in &folders {
        let mut found: Vec<PathBuf> = std::fs::read_dir(folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "gltf" || e == "glb"))
            .collect();
        assert!(!found.is_empty(), "{} holds no .gltf or .glb file", folder.display());
        found.sort();
        files.extend(found);
    }
    assert!(files.len() >= 20, "expected the 20 shared samples, found {}", files.len());

    let mut failed_as_expected = Vec::new();
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let expected = EXPECTED_FAILURES.iter().find(|(n, _)| *n == name);
        match (load_file(file, None, None), expected) {
            (Ok(loaded), None) => {
                check_scene_invariants(&loaded.scene, &name);
                assert_eq!(loaded.scene.name, file.file_stem().unwrap().to_string_lossy());
                check_normals_face_their_triangles(&loaded.scene, &name);
            }
            (Err(e), Some((_, cause))) => {
                let message = e.to_string();
                assert!(message.contains(&name) && message.contains(cause), "{name}: unexpected error {message}");
                failed_as_expected.push(name);
            }
            (Ok(_), Some((_, cause))) => {
                panic!("{name} loaded, but is listed as failing with {cause:?}")
            }
            (Err(e), None) => panic!("{name} failed to load: {e}"),
        }
    }
    assert_eq!(failed_as_expected.len(), EXPECTED_FAILURES.len(), "every expected failure should be met");
}

/// Shading normals (file normals through the inverse transpose) should mostly agree with the
/// winding (geometric normal), whatever the node transforms: a sign error in either shows up here.
fn check_normals_face_their_triangles(scene: &Scene, what: &str) {
    let agreeing =
        scene.triangles.iter().filter(|t| (t.normals[0] + t.normals[1] + t.normals[2]).dot(t.cross()) > 0.0).count();
    assert!(
        agreeing as f64 >= 0.95 * scene.triangles.len() as f64,
        "{what}: only {agreeing} of {} triangles have normals on their front side",
        scene.triangles.len()
    );
}

#[test]
fn the_glb_and_gltf_containers_both_load() {
    let glb = load_sample("InterpolationTest/InterpolationTest.glb");
    assert_eq!(glb.scene.triangles.len(), 110);
    // Its texture is a JPEG stored in a bufferView of the GLB binary chunk.
    assert_eq!(glb.scene.textures.len(), 1);
    assert_eq!((glb.scene.textures[0].width, glb.scene.textures[0].height), (1000, 100));
    // load_slice reads external files relative to the path it is given.
    let path = sample("Cube/Cube.gltf");
    let bytes = std::fs::read(&path).unwrap();
    let cube = load_slice(&bytes, &path, None, None).unwrap();
    assert_eq!(cube.scene.triangles.len(), 12);
    assert_eq!(cube.scene.textures[0].name, "Cube_BaseColor.png");
}

#[test]
fn box_has_twelve_triangles_with_flat_normals() {
    for file in ["Box/Box.gltf", "BoxInterleaved/BoxInterleaved.gltf"] {
        let scene = load_sample(file).scene;
        assert_eq!(scene.triangles.len(), 12, "{file}");
        let (lo, hi) = scene.bounds();
        assert_close(lo, Vec3::splat(-0.5), 1e-6, file);
        assert_close(hi, Vec3::splat(0.5), 1e-6, file);
        // The parent node's matrix rotates the box; each face's normals must stay its normal.
        for t in &scene.triangles {
            let geometric = t.cross().normalize();
            for n in t.normals {
                assert_close(n, geometric, 1e-5, file);
            }
        }
        assert_eq!(scene.materials.len(), 1);
        assert_close(scene.materials[0].base_color, Vec3::new(0.8, 0.0, 0.0), 1e-6, file);
    }
}

#[test]
fn triangle_without_indices_gets_its_geometric_normal() {
    let scene = load_sample("TriangleWithoutIndices/TriangleWithoutIndices.gltf").scene;
    assert_eq!(scene.triangles.len(), 1);
    let t = &scene.triangles[0];
    assert_eq!(t.positions, [Vec3::ZERO, Vec3::X, Vec3::Y]);
    assert_eq!(t.normals, [Vec3::Z; 3]);
    assert_eq!(t.uvs, [Vec2::ZERO; 3]);
    // No material in the file: one shared default material, glTF's (white, metallic 1, roughness 1).
    assert_eq!(scene.materials.len(), 1);
    assert_eq!(scene.materials[0], strata::scene::Material::gltf_default());
    assert_eq!(load_sample("Triangle/Triangle.gltf").scene.triangles.len(), 1);
}

#[test]
fn mesh_primitive_modes_imports_triangles_and_warns_about_points_and_lines() {
    let loaded = load_sample("MeshPrimitiveModes/MeshPrimitiveModes.gltf");
    let scene = &loaded.scene;
    // TRIANGLES (18 indices) -> 6, TRIANGLE_STRIP (6) -> 4, TRIANGLE_FAN (8) -> 6. The three
    // meshes sit on the row y = -3, at x = -2, 0 and 2.
    assert_eq!(scene.triangles.len(), 16);
    let count_near = |x: f32| {
        scene
            .triangles
            .iter()
            .filter(|t| t.positions.iter().all(|p| (p.x - x).abs() <= 1.0 && (p.y + 3.0).abs() <= 1.0))
            .count()
    };
    assert_eq!((count_near(-2.0), count_near(0.0), count_near(2.0)), (6, 4, 6));
    // None of the primitives has a material: they share one default material.
    assert_eq!(scene.materials, vec![strata::scene::Material::gltf_default()]);
    // Every triangle of every mode faces +z: strips alternate their winding correctly.
    for t in &scene.triangles {
        assert!(t.cross().z > 0.0, "triangle {:?} faces away", t.positions);
    }
    for mode in ["POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"] {
        let warning = loaded.warnings.iter().find(|w| w.contains(&format!("mode {mode} ")));
        let warning = warning.unwrap_or_else(|| panic!("no warning for {mode}: {:?}", loaded.warnings));
        assert!(warning.contains(&format!("\"mesh with {mode}\"")), "the warning should name the mesh: {warning}");
    }
}

#[test]
fn sparse_accessor_values_replace_the_base_positions() {
    let scene = load_sample("SimpleSparseAccessor/SimpleSparseAccessor.gltf").scene;
    assert_eq!(scene.triangles.len(), 12);
    // Sparse indices 8, 10, 12 move (1, 1, 0), (3, 1, 0), (5, 1, 0) to y = 2, 3 and 4.
    for (moved, base) in [
        (Vec3::new(1.0, 2.0, 0.0), Vec3::new(1.0, 1.0, 0.0)),
        (Vec3::new(3.0, 3.0, 0.0), Vec3::new(3.0, 1.0, 0.0)),
        (Vec3::new(5.0, 4.0, 0.0), Vec3::new(5.0, 1.0, 0.0)),
    ] {
        assert!(has_vertex(&scene, moved), "displaced vertex {moved} missing");
        assert!(!has_vertex(&scene, base), "base vertex {base} should have been replaced");
    }
    // Untouched vertices stay where they were.
    assert!(has_vertex(&scene, Vec3::new(2.0, 1.0, 0.0)));
    assert_close(scene.bounds().1, Vec3::new(6.0, 4.0, 0.0), 0.0, "bounds");
}

#[test]
fn node_transforms_move_vertices() {
    // SimpleMeshes: one mesh, instanced at the origin and translated by (1, 0, 0).
    let scene = load_sample("SimpleMeshes/SimpleMeshes.gltf").scene;
    assert_eq!(scene.triangles.len(), 2);
    assert!(has_vertex(&scene, Vec3::new(2.0, 0.0, 0.0)) && has_vertex(&scene, Vec3::new(1.0, 1.0, 0.0)));
    assert!(has_vertex(&scene, Vec3::ZERO));

    // Cameras: the quad is rotated by about -45 degrees around x, so (0, 1, 0) goes to
    // (0, cos 45, -sin 45) and the normal of the quad tilts with it.
    let scene = load_sample("Cameras/Cameras.gltf").scene;
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!(has_vertex_within(&scene, Vec3::new(0.0, s, -s), 1e-3));
    assert!(has_vertex_within(&scene, Vec3::new(1.0, s, -s), 1e-3));
    for t in &scene.triangles {
        assert_close(t.normals[0], Vec3::new(0.0, s, s), 1e-3, "rotated geometric normal");
    }

    // OrientationTest pairs TRS nodes with matrix nodes; the arrows it rotates all load with
    // their normals on the front side (checked for every sample), and its 13 nodes place
    // geometry on all six sides of the base cube.
    let scene = load_sample("OrientationTest/OrientationTest.gltf").scene;
    assert_eq!(scene.triangles.len(), 524);
    let (lo, hi) = scene.bounds();
    assert!(lo.min_element() < -5.0 && hi.max_element() > 5.0, "bounds {lo} {hi}");
}

#[test]
fn rotation_quaternions_are_normalized() {
    // glTF asks for unit quaternions; exporters round. A quaternion of length 2 is the same
    // rotation, not a scale of 4.
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let q = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2) * 2.0;
    let node = format!(r#""nodes":[{{"mesh":0,"rotation":[{},{},{},{}]}}]"#, q.x, q.y, q.z, q.w);
    let rotated = replace_once(&document, r#""nodes":[{"mesh":0}]"#, &node);
    let scene = load_slice(rotated.as_bytes(), Path::new("rotated.gltf"), None, None).unwrap().scene;
    assert!(has_vertex_within(&scene, Vec3::Y, 1e-6), "(1, 0, 0) rotates to (0, 1, 0)");
    assert!(has_vertex_within(&scene, -Vec3::X, 1e-6), "(0, 1, 0) rotates to (-1, 0, 0)");
}

#[test]
fn the_default_scene_is_used_else_the_first() {
    let members = mesh_members(&TRIANGLE, &[0, 1, 2], None);
    let two_scenes = |scene: &str| {
        format!(
            r#"{{"asset":{{"version":"2.0"}},{scene}"scenes":[{{"nodes":[0]}},{{"nodes":[1]}}],
"nodes":[{{"mesh":0}},{{"mesh":0,"translation":[10,0,0]}}],{members}}}"#
        )
    };
    let load = |text: String| load_slice(text.as_bytes(), Path::new("scenes.gltf"), None, None).unwrap().scene;
    assert!(has_vertex(&load(two_scenes(r#""scene":1,"#)), Vec3::new(10.0, 0.0, 0.0)));
    let first = load(two_scenes(""));
    assert!(has_vertex(&first, Vec3::ZERO) && !has_vertex(&first, Vec3::new(10.0, 0.0, 0.0)));
}

#[test]
fn every_index_width_and_triangle_mode_reads_correctly() {
    // A quad (0, 1, 2, 3 counter-clockwise) as two triangles, for each index component type,
    // and as a strip and a fan; all four corners must appear and every triangle face +z.
    let quad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let cases: [(u32, usize, &[u32], u32); 5] = [
        (5121, 1, &[0, 1, 2, 0, 2, 3], 4),
        (5123, 2, &[0, 1, 2, 0, 2, 3], 4),
        (5125, 4, &[0, 1, 2, 0, 2, 3], 4),
        (5125, 4, &[0, 1, 3, 2], 5), // TRIANGLE_STRIP
        (5121, 1, &[0, 1, 2, 3], 6), // TRIANGLE_FAN
    ];
    for (component_type, width, indices, mode) in cases {
        let mut blob: Vec<u8> = indices.iter().flat_map(|&i| i.to_le_bytes()[..width].to_vec()).collect();
        while !blob.len().is_multiple_of(4) {
            blob.push(0);
        }
        let offset = blob.len();
        blob.extend(quad.iter().flatten().flat_map(|c: &f32| c.to_le_bytes()));
        let document = format!(
            r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":{}}},{{"buffer":0,"byteOffset":{offset},"byteLength":48}}],
"accessors":[{{"bufferView":0,"componentType":{component_type},"count":{},"type":"SCALAR"}},
  {{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":1}},"indices":0,"mode":{mode}}}]}}]}}"#,
            blob.len(),
            base64(&blob),
            indices.len() * width,
            indices.len()
        );
        let what = format!("componentType {component_type}, mode {mode}");
        let scene = load_slice(document.as_bytes(), Path::new("quad.gltf"), None, None).unwrap().scene;
        assert_eq!(scene.triangles.len(), 2, "{what}");
        for corner in quad {
            assert!(has_vertex(&scene, Vec3::from(corner)), "{what}: corner {corner:?} missing");
        }
        for t in &scene.triangles {
            assert!(t.cross().z > 0.0, "{what}: triangle {:?} faces away", t.positions);
        }
        assert!((scene.triangles.iter().map(|t| t.area()).sum::<f32>() - 1.0).abs() < 1e-6, "{what}: area");
    }
}

fn has_vertex_within(scene: &Scene, p: Vec3, tolerance: f32) -> bool {
    scene.triangles.iter().any(|t| t.positions.iter().any(|&q| close(q, p, tolerance)))
}

/// One triangle in the xy plane with file normals `normal`, on a node with `scale`.
fn triangle_with_normals(normal: [f32; 3], scale: &str) -> String {
    let mut blob = mesh_buffer(&TRIANGLE, &[0, 1, 2]);
    blob.extend([normal; 3].iter().flatten().flat_map(|c| c.to_le_bytes()));
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"scale":{scale}}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":6}},{{"buffer":0,"byteOffset":8,"byteLength":36}},{{"buffer":0,"byteOffset":44,"byteLength":36}}],
"accessors":[{{"bufferView":0,"componentType":5123,"count":3,"type":"SCALAR"}},
  {{"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
  {{"bufferView":2,"componentType":5126,"count":3,"type":"VEC3"}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":1,"NORMAL":2}},"indices":0}}]}}]}}"#,
        blob.len(),
        base64(&blob)
    )
}

#[test]
fn a_mirroring_node_keeps_the_front_face_in_front() {
    // The triangle faces +z. Scale -1 in x mirrors it; the importer must swap its winding so
    // that the front face stays the front face (the geometric normal agrees with the shading
    // normal, which transforms by the inverse transpose).
    for (scale, moved_x_axis) in [("[-1,1,1]", -Vec3::X), ("[1,1,1]", Vec3::X), ("[-1,-1,1]", -Vec3::X)] {
        let document = replace_once(
            &triangle_document(&TRIANGLE, &[0, 1, 2]),
            r#""nodes":[{"mesh":0}]"#,
            &format!(r#""nodes":[{{"mesh":0,"scale":{scale}}}]"#),
        );
        let scene = load_slice(document.as_bytes(), Path::new("mirror.gltf"), None, None).unwrap().scene;
        let t = &scene.triangles[0];
        assert!(t.cross().z > 0.0, "scale {scale}: the triangle should still face +z, cross {}", t.cross());
        assert!(has_vertex(&scene, moved_x_axis), "scale {scale}: vertex {moved_x_axis} missing");
        assert_eq!(t.normals, [Vec3::Z; 3], "scale {scale}: the geometric normal");
    }
    // With file normals: a mirror in x leaves a +z normal +z; a mirror in z turns both the
    // triangle and its normal to -z; a uniform scale changes neither (normals are renormalized).
    for (scale, expected) in [("[-1,1,1]", Vec3::Z), ("[1,1,-1]", -Vec3::Z), ("[2,2,2]", Vec3::Z), ("[1,3,1]", Vec3::Z)]
    {
        let document = triangle_with_normals([0.0, 0.0, 1.0], scale);
        let scene = load_slice(document.as_bytes(), Path::new("normals.gltf"), None, None).unwrap().scene;
        let t = &scene.triangles[0];
        assert_eq!(t.normals, [expected; 3], "scale {scale}");
        assert!(t.cross().dot(expected) > 0.0, "scale {scale}: winding disagrees with the normal");
    }
    // A sheared normal goes through the inverse transpose: scaling x by 2 turns the normal
    // (1, 0, 1)/sqrt 2 of a plane x + z = c into (1/2, 0, 1), normalized.
    let document =
        triangle_with_normals([std::f32::consts::FRAC_1_SQRT_2, 0.0, std::f32::consts::FRAC_1_SQRT_2], "[2,1,1]");
    let scene = load_slice(document.as_bytes(), Path::new("shear.gltf"), None, None).unwrap().scene;
    assert_close(scene.triangles[0].normals[0], Vec3::new(0.5, 0.0, 1.0).normalize(), 1e-6, "inverse transpose");
    // Degenerate file normals fall back to the geometric normal, with a warning.
    for bad in [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 1.0]] {
        let document = triangle_with_normals(bad, "[1,1,1]");
        let loaded = load_slice(document.as_bytes(), Path::new("bad-normals.gltf"), None, None).unwrap();
        assert_eq!(loaded.scene.triangles[0].normals, [Vec3::Z; 3]);
        assert!(loaded.warnings.iter().any(|w| w.contains("normals are zero or not finite")), "{:?}", loaded.warnings);
    }
}

#[test]
fn emissive_strength_multiplies_the_emissive_factor() {
    let loaded = load_sample("EmissiveStrengthTest/EmissiveStrengthTest.gltf");
    let scene = &loaded.scene;
    let emission = |name: &str| {
        scene.materials.iter().find(|m| m.name == name).unwrap_or_else(|| panic!("material {name}")).emission
    };
    let unit = emission("Emit1");
    assert_close(unit, Vec3::new(0.1, 0.5, 0.9), 1e-6, "Emit1");
    for strength in [2.0, 4.0, 8.0, 16.0] {
        let name = format!("Emit{strength}");
        assert_close(emission(&name), unit * strength, 1e-5, &name);
    }
    // Emissive surfaces light the scene: no white environment.
    assert_eq!(scene.environment, Vec3::ZERO);
    assert!(!loaded.warnings.iter().any(|w| w.contains("no lights")), "{:?}", loaded.warnings);
}

#[test]
fn the_default_cornell_box_has_its_camera_and_light() {
    let loaded = strata::scene::load_default(None).expect("the embedded Cornell box");
    let scene = &loaded.scene;
    assert_eq!(scene.name, "cornell-box");
    assert_close(scene.camera.position, Vec3::new(2.78, 2.73, -8.0), 1e-6, "camera position");
    assert_close(scene.camera.forward, Vec3::Z, 1e-6, "camera forward");
    assert_close(scene.camera.up, Vec3::Y, 1e-6, "camera up");
    let light = scene.materials.iter().find(|m| m.name == "light").expect("the light material");
    assert_close(light.emission, Vec3::new(17.0, 12.0, 4.0), 1e-4, "light emission");
    assert!(scene.triangles.iter().any(|t| scene.materials[t.material as usize].name == "light"));
    assert_eq!(scene.environment, Vec3::ZERO);
    assert!(!loaded.warnings.iter().any(|w| w.contains("camera")), "{:?}", loaded.warnings);
    check_scene_invariants(scene, "cornell-box");
}

#[test]
fn a_scene_without_lights_gets_a_white_environment_and_a_warning() {
    let loaded = load_sample("Box/Box.gltf");
    assert_eq!(loaded.scene.environment, Vec3::ONE);
    assert!(!loaded.scene.has_lights());
    let warning = loaded.warnings.iter().find(|w| w.contains("no lights"));
    assert!(warning.is_some_and(|w| w.contains("uniform white environment")), "{:?}", loaded.warnings);
    // An emissive material that no triangle uses does not count as a light.
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let document =
        replace_once(&document, r#""meshes":"#, r#""materials":[{"name":"lamp","emissiveFactor":[1,1,1]}],"meshes":"#);
    let loaded = load_slice(document.as_bytes(), Path::new("unused-lamp.gltf"), None, None).unwrap();
    assert_eq!(loaded.scene.environment, Vec3::ONE);
    // The same material on the triangle lights the scene.
    let lit = replace_once(&document, r#""indices":0}"#, r#""indices":0,"material":0}"#);
    let loaded = load_slice(lit.as_bytes(), Path::new("lamp.gltf"), None, None).unwrap();
    assert_eq!(loaded.scene.environment, Vec3::ZERO);
    assert_eq!(loaded.scene.materials.len(), 1, "no default material when every primitive has one");
}

// ---------------------------------------------------------------------------------------------
// Lights and cameras
// ---------------------------------------------------------------------------------------------

#[test]
fn khr_lights_punctual_valid_full_gives_its_spot_light() {
    // As shipped the file has no geometry (an expected failure); with a triangle added to its
    // node it must give the spot light it describes.
    let path = sample("KHR_lights_punctual_valid_full/valid_full.gltf");
    expect_error_at(&path, "nothing to render");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = replace_once(
        &text,
        r#""extensions": {
                "KHR_lights_punctual": {
                    "light": 0"#,
        r#""mesh": 0, "extensions": {
                "KHR_lights_punctual": {
                    "light": 0"#,
    );
    let text = replace_once(
        &text,
        "{\n    \"asset\"",
        &format!("{{\n{},\n    \"asset\"", mesh_members(&TRIANGLE, &[0, 1, 2], None)),
    );
    let loaded = load_slice(text.as_bytes(), &path, None, None).unwrap();
    let lights = &loaded.scene.lights;
    assert_eq!(lights.len(), 1);
    let light = &lights[0];
    assert_eq!(light.kind, PunctualLightKind::Spot { inner_cone_angle: 0.2, outer_cone_angle: 1.0 });
    assert_close(light.intensity, Vec3::new(0.75, 0.3, 1.0) * 2.45, 1e-6, "colour times intensity");
    assert_eq!(light.position, Vec3::ZERO);
    assert_eq!(light.direction, -Vec3::Z);
    assert_eq!(loaded.scene.environment, Vec3::ZERO, "a punctual light lights the scene");
}

#[test]
fn punctual_lights_take_their_kind_and_frame_from_their_nodes() {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let document = format!(
        r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_lights_punctual"],
"extensions":{{"KHR_lights_punctual":{{"lights":[
  {{"name":"bulb","type":"point","color":[1,0.5,0.25],"intensity":4,"range":2}},
  {{"name":"cone","type":"spot","spot":{{"innerConeAngle":0.1,"outerConeAngle":0.5}}}},
  {{"name":"sun","type":"directional","intensity":3}}]}}}},
"scene":0,"scenes":[{{"nodes":[0,1,2,3]}}],
"nodes":[{{"mesh":0}},
  {{"translation":[1,2,3],"extensions":{{"KHR_lights_punctual":{{"light":0}}}}}},
  {{"rotation":[{h},0,0,{h}],"translation":[0,1,0],"extensions":{{"KHR_lights_punctual":{{"light":1}}}}}},
  {{"rotation":[0,{h},0,{h}],"scale":[5,5,5],"extensions":{{"KHR_lights_punctual":{{"light":2}}}}}}],
{}}}"#,
        mesh_members(&TRIANGLE, &[0, 1, 2], None)
    );
    let scene = load_slice(document.as_bytes(), Path::new("lights.gltf"), None, None).unwrap().scene;
    let [bulb, cone, sun] = &scene.lights[..] else { panic!("three lights expected: {:?}", scene.lights) };
    assert_eq!((bulb.name.as_str(), bulb.kind), ("bulb", PunctualLightKind::Point));
    assert_eq!(bulb.position, Vec3::new(1.0, 2.0, 3.0));
    assert_close(bulb.intensity, Vec3::new(4.0, 2.0, 1.0), 1e-6, "point intensity");
    assert_eq!(cone.kind, PunctualLightKind::Spot { inner_cone_angle: 0.1, outer_cone_angle: 0.5 });
    // +90 degrees about x turns the local -z axis to +y.
    assert_close(cone.direction, Vec3::Y, 1e-6, "spot direction");
    assert_close(cone.position, Vec3::Y, 1e-6, "spot position");
    assert_close(cone.intensity, Vec3::ONE, 0.0, "default colour and intensity");
    assert_eq!(sun.kind, PunctualLightKind::Directional);
    // +90 degrees about y turns -z to -x; the node's scale does not scale the direction.
    assert_close(sun.direction, -Vec3::X, 1e-6, "directional direction");
    assert_close(sun.intensity, Vec3::splat(3.0), 0.0, "directional intensity");
}

#[test]
fn the_cameras_sample_gives_its_perspective_camera() {
    let loaded = load_sample("Cameras/Cameras.gltf");
    let camera = &loaded.scene.camera;
    assert_close(camera.position, Vec3::new(0.5, 0.5, 3.0), 1e-6, "camera position");
    assert_close(camera.forward, -Vec3::Z, 1e-6, "camera forward");
    assert_close(camera.up, Vec3::Y, 1e-6, "camera up");
    assert_close(camera.right, Vec3::X, 1e-6, "camera right");
    assert_eq!(camera.projection, Projection::Perspective { yfov: 0.7 });
    assert_eq!(camera.aspect_ratio, Some(1.0));
    // The orthographic camera comes after it and is simply not chosen; unnamed, it is chosen as
    // "camera 1", its index.
    assert!(!loaded.warnings.iter().any(|w| w.contains("camera")), "{:?}", loaded.warnings);
    let ortho = load_file(&sample("Cameras/Cameras.gltf"), Some("camera 1"), None).unwrap().scene.camera;
    assert_eq!((ortho.projection, ortho.aspect_ratio), (Projection::Orthographic { ymag: 1.0 }, Some(1.0)));
    let message = load_file(&sample("Cameras/Cameras.gltf"), Some("camera 7"), None).unwrap_err().to_string();
    assert!(message.contains("\"camera 0\" (unnamed, on node 1)") && message.contains("\"camera 1\""), "{message}");
    // A scene without cameras is framed from +z.
    let framed = load_sample("Box/Box.gltf").scene.camera;
    assert_eq!(framed.name, "framing");
    assert_close(framed.forward, -Vec3::Z, 1e-6, "framing camera");
}

/// Nodes, in traversal order: the mesh; "side" with the orthographic camera "Ortho"; "front" with
/// "Wide" (scaled by 2); "top", unnamed camera looking down.
fn cameras_document() -> String {
    let h = std::f32::consts::FRAC_1_SQRT_2;
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,2,1,3]}}],
"cameras":[{{"name":"Wide","type":"perspective","perspective":{{"yfov":1.0,"znear":0.1}}}},
  {{"name":"Ortho","type":"orthographic","orthographic":{{"xmag":1,"ymag":1,"znear":0.1,"zfar":10}}}},
  {{"type":"perspective","perspective":{{"yfov":0.5,"aspectRatio":2.0,"znear":0.1}}}}],
"nodes":[{{"mesh":0}},
  {{"name":"front","camera":0,"translation":[0,0,5],"scale":[2,2,2]}},
  {{"name":"side","camera":1,"translation":[5,0,0]}},
  {{"name":"top","camera":2,"translation":[0,5,0],"rotation":[{},0,0,{h}]}}],
{}}}"#,
        -h,
        mesh_members(&TRIANGLE, &[0, 1, 2], None)
    )
}

#[test]
fn cameras_are_selected_by_camera_or_node_name() {
    let document = cameras_document();
    let load = |name: Option<&str>| load_slice(document.as_bytes(), Path::new("cameras.gltf"), name, None);

    // Default: the first camera in traversal order, the orthographic one (xmag over ymag is its
    // aspect ratio).
    let loaded = load(None).unwrap();
    let camera = &loaded.scene.camera;
    assert_eq!((camera.name.as_str(), camera.projection, camera.aspect_ratio), ("Ortho", Projection::Orthographic { ymag: 1.0 }, Some(1.0)));
    assert_close(camera.position, Vec3::new(5.0, 0.0, 0.0), 0.0, "Ortho position");
    assert!(!loaded.warnings.iter().any(|w| w.contains("camera")), "{:?}", loaded.warnings);

    // By camera name and by node name.
    let wide = load(Some("Wide")).unwrap().scene.camera;
    assert_eq!((wide.projection, wide.aspect_ratio), (Projection::Perspective { yfov: 1.0 }, None));
    assert_close(wide.position, Vec3::new(0.0, 0.0, 5.0), 0.0, "Wide position");
    assert_close(wide.forward, -Vec3::Z, 1e-6, "the node's scale is removed from the frame");
    assert_eq!(load(Some("side")).unwrap().scene.camera.name, "Ortho");
    let top = load(Some("top")).unwrap().scene.camera;
    assert_eq!((top.projection, top.aspect_ratio), (Projection::Perspective { yfov: 0.5 }, Some(2.0)));
    assert_close(top.position, Vec3::new(0.0, 5.0, 0.0), 1e-6, "top position");
    assert_close(top.forward, -Vec3::Y, 1e-6, "top looks down");
    assert_close(top.up, -Vec3::Z, 1e-6, "top up");
    assert_close(top.right, Vec3::X, 1e-6, "top right");

    // An orthographic camera's size must be positive.
    for (xmag, ymag, what) in [("0", "1", "xmag 0"), ("1", "-2", "ymag -2")] {
        let broken = document.replace(r#""xmag":1,"ymag":1"#, &format!(r#""xmag":{xmag},"ymag":{ymag}"#));
        let message = load_slice(broken.as_bytes(), Path::new("cameras.gltf"), None, None).unwrap_err().to_string();
        assert!(message.contains(what) && message.contains("must be positive") && message.contains("(at /cameras/1)"), "{message}");
    }

    // An unknown name lists what there is.
    let message = load(Some("nope")).unwrap_err().to_string();
    for expected in ["cameras.gltf", "\"nope\"", "\"Wide\"", "\"Ortho\"", "\"top\""] {
        assert!(message.contains(expected), "{expected} missing from: {message}");
    }
    // And a file without cameras says so.
    let plain = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let message = load_slice(plain.as_bytes(), Path::new("plain.gltf"), Some("main"), None).unwrap_err().to_string();
    assert!(message.contains("no camera"), "{message}");
}

// ---------------------------------------------------------------------------------------------
// Textures
// ---------------------------------------------------------------------------------------------

fn srgb_to_linear(c: f64) -> f32 {
    (if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }) as f32
}

#[test]
fn box_textured_decodes_its_srgb_texture() {
    let scene = load_sample("BoxTextured/BoxTextured.gltf").scene;
    let material = &scene.materials[0];
    let texture = &scene.textures[material.base_color_texture.expect("a base colour texture") as usize];
    assert_eq!((texture.width, texture.height), (256, 256));
    assert_eq!((texture.wrap_s, texture.wrap_t), (Wrap::Repeat, Wrap::Repeat));
    // Every colour value is the sRGB decoding of some 8-bit value (raw k/255 values would not
    // be), and alpha stays linear (1 for this opaque PNG).
    let lut: Vec<f32> = (0..256).map(|k| srgb_to_linear(k as f64 / 255.0)).collect();
    let mut mid_tones = 0;
    for texel in &texture.texels {
        for &c in &texel[..3] {
            assert!(lut.iter().any(|&v| (v - c).abs() <= 1e-6), "{c} is not an sRGB-decoded 8-bit value");
            mid_tones += (c > 0.05 && c < 0.95) as usize;
        }
        assert_eq!(texel[3], 1.0);
    }
    assert!(mid_tones > 100, "the logo should have anti-aliased edges");
    // Its texture coordinates repeat the logo: u reaches 6.
    let max_u = scene.triangles.iter().flat_map(|t| t.uvs).map(|uv| uv.x).fold(f32::MIN, f32::max);
    assert!((max_u - 6.0).abs() < 1e-4, "max u {max_u}");
}

#[test]
fn each_texture_reads_the_coordinate_set_it_names() {
    // MultiUVTest has TEXCOORD_0 (accessor 4) and TEXCOORD_1 (accessor 5); its base colour
    // texture reads set 0, its emissive texture set 1. Triangles carry both.
    let path = sample("MultiUVTest/MultiUVTest.gltf");
    let text = std::fs::read_to_string(&path).unwrap();
    let load = |text: &str| load_slice(text.as_bytes(), &path, None, None).unwrap();
    let sets = |scene: &strata::scene::Scene| -> Vec<([Vec2; 3], Option<[Vec2; 3]>)> {
        scene.triangles.iter().map(|t| (t.uvs, t.second_uvs)).collect()
    };
    let loaded = load(&text);
    let (scene, material) = (&loaded.scene, &loaded.scene.materials[0]);
    assert!(!loaded.warnings.iter().any(|w| w.contains("TEXCOORD")), "{:?}", loaded.warnings);
    let texture = |t: Option<u32>| &scene.textures[t.unwrap() as usize];
    assert_eq!((texture(material.base_color_texture).uv_set, texture(material.emissive_texture).uv_set), (0, 1));
    let both = sets(scene);
    assert!(both.iter().all(|&(set0, set1)| set1.is_some_and(|set1| set1 != set0)), "the two sets differ on every face");
    // Swapping the accessors swaps the sets.
    let swapped = replace_once(&text, r#""TEXCOORD_0" : 4"#, r#""TEXCOORD_0" : 9"#);
    let swapped = replace_once(&swapped, r#""TEXCOORD_1" : 5"#, r#""TEXCOORD_1" : 4"#);
    let swapped = replace_once(&swapped, r#""TEXCOORD_0" : 9"#, r#""TEXCOORD_0" : 5"#);
    let flipped: Vec<_> = both.iter().map(|&(set0, set1)| (set1.unwrap(), Some(set0))).collect();
    assert_eq!(sets(&load(&swapped).scene), flipped);
    // Where no texture reads set 0, triangles carry set 1 alone; a texture that reads it too
    // shares the image with the base colour but is a texture of its own.
    let only_set1 = replace_once(&text, r#""baseColorTexture" : {"#, r#""baseColorTexture" : { "texCoord" : 1,"#);
    let one = load(&only_set1);
    assert!(sets(&one.scene).iter().zip(&both).all(|(&(set0, set1), &(_, original))| set0 == [Vec2::ZERO; 3] && set1 == original));
    assert!(one.scene.textures.iter().all(|t| t.uv_set == 1));
    // A set beyond the two Strata reads: set 0 instead, with a warning.
    let beyond = replace_once(&text, r#""texCoord" : 1"#, r#""texCoord" : 3"#);
    let loaded = load(&beyond);
    assert!(loaded.scene.textures.iter().all(|t| t.uv_set == 0) && sets(&loaded.scene).iter().all(|(_, set1)| set1.is_none()));
    assert!(loaded.warnings.iter().any(|w| w.contains("TEXCOORD_3")), "{:?}", loaded.warnings);
    // A set the primitive lacks gives zero coordinates and a warning.
    let absent = replace_once(&text, r#""TEXCOORD_1" : 5"#, r#""_TEXCOORD_1" : 5"#);
    let loaded = load(&absent);
    assert!(sets(&loaded.scene).iter().zip(&both).all(|(&(set0, set1), &(original, _))| set0 == original && set1.is_none()));
    assert!(loaded.warnings.iter().any(|w| w.contains("TEXCOORD_1, which the primitive lacks")), "{:?}", loaded.warnings);
}

#[test]
fn sampler_wrap_modes_are_converted() {
    let path = sample("BoxTextured/BoxTextured.gltf");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = replace_once(&text, r#""wrapS": 10497"#, r#""wrapS": 33071"#);
    let text = replace_once(&text, r#""wrapT": 10497"#, r#""wrapT": 33648"#);
    let scene = load_slice(text.as_bytes(), &path, None, None).unwrap().scene;
    assert_eq!((scene.textures[0].wrap_s, scene.textures[0].wrap_t), (Wrap::ClampToEdge, Wrap::MirroredRepeat));
}

/// A minimal PNG encoder (stored, uncompressed deflate blocks), so the tests can make images
/// of any PNG colour type and bit depth without an image crate.
fn png(width: u32, height: u32, bit_depth: u8, colour_type: u8, rows: &[Vec<u8>]) -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut crc = !0u32;
        for &b in bytes {
            crc ^= b as u32;
            for _ in 0..8 {
                crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
            }
        }
        !crc
    }
    fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
        out.extend((data.len() as u32).to_be_bytes());
        let mut body = kind.to_vec();
        body.extend(data);
        out.extend(&body);
        out.extend(crc32(&body).to_be_bytes());
    }
    let raw: Vec<u8> = rows.iter().flat_map(|row| std::iter::once(0u8).chain(row.iter().copied())).collect();
    let (mut a, mut b) = (1u32, 0u32);
    for &byte in &raw {
        a = (a + byte as u32) % 65521;
        b = (b + a) % 65521;
    }
    let mut zlib = vec![0x78, 0x01, 0x01];
    zlib.extend((raw.len() as u16).to_le_bytes());
    zlib.extend((!(raw.len() as u16)).to_le_bytes());
    zlib.extend(&raw);
    zlib.extend((b << 16 | a).to_be_bytes());
    let mut header = Vec::new();
    header.extend(width.to_be_bytes());
    header.extend(height.to_be_bytes());
    header.extend([bit_depth, colour_type, 0, 0, 0]);
    let mut out = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    chunk(&mut out, b"IHDR", &header);
    chunk(&mut out, b"IDAT", &zlib);
    chunk(&mut out, b"IEND", &[]);
    out
}

/// The texels the importer decodes from `png_bytes` used as a base colour texture.
fn import_texture(png_bytes: &[u8]) -> (u32, u32, Vec<[f32; 4]>) {
    let document = material_document(&format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}]"#,
            base64(png_bytes)));
    let scene = load_slice(document.as_bytes(), Path::new("texture.gltf"), None, None).unwrap().scene;
    let texture = &scene.textures[scene.materials[0].base_color_texture.unwrap() as usize];
    (texture.width, texture.height, texture.texels.clone())
}

#[test]
fn every_png_pixel_format_decodes_to_linear_rgba() {
    let s = |v: f64| srgb_to_linear(v);
    // Grey, 8 bit: luminance to all three channels, opaque.
    let (w, h, texels) = import_texture(&png(2, 1, 8, 0, &[vec![0, 128]]));
    assert_eq!((w, h), (2, 1));
    assert_eq!(texels, vec![[0.0, 0.0, 0.0, 1.0], [s(128.0 / 255.0), s(128.0 / 255.0), s(128.0 / 255.0), 1.0]]);
    // Grey and alpha, 8 bit: alpha stays linear.
    let (_, _, texels) = import_texture(&png(1, 1, 8, 4, &[vec![255, 64]]));
    assert_eq!(texels, vec![[1.0, 1.0, 1.0, 64.0 / 255.0]]);
    // RGB and RGBA, 8 bit, two rows: row-major from the top-left texel.
    let (w, h, texels) = import_texture(&png(1, 2, 8, 2, &[vec![255, 0, 10], vec![0, 200, 0]]));
    assert_eq!((w, h), (1, 2));
    assert_eq!(texels, vec![[1.0, 0.0, s(10.0 / 255.0), 1.0], [0.0, s(200.0 / 255.0), 0.0, 1.0]]);
    let (_, _, texels) = import_texture(&png(1, 1, 8, 6, &[vec![30, 60, 90, 128]]));
    assert_eq!(texels, vec![[s(30.0 / 255.0), s(60.0 / 255.0), s(90.0 / 255.0), 128.0 / 255.0]]);
    // 16 bit grey and RGBA (PNG stores 16-bit samples big-endian).
    let (_, _, texels) = import_texture(&png(1, 1, 16, 0, &[vec![0x80, 0x00]]));
    let grey = s(32768.0 / 65535.0);
    assert_eq!(texels, vec![[grey, grey, grey, 1.0]]);
    let (_, _, texels) = import_texture(&png(1, 1, 16, 6, &[vec![0xFF, 0xFF, 0, 0, 0x40, 0x00, 0x80, 0x00]]));
    assert_eq!(texels, vec![[1.0, 0.0, s(16384.0 / 65535.0), (32768.0 / 65535.0) as f32]]);
    // The sRGB curve itself: linear below 0.04045, and 50% grey is about 21% linear.
    assert_eq!(s(0.04), (0.04 / 12.92) as f32);
    assert!((s(0.5) - 0.21404).abs() < 1e-5);
}

// ---------------------------------------------------------------------------------------------
// Broken files
// ---------------------------------------------------------------------------------------------

#[test]
fn a_missing_file_is_an_error() {
    let dir = TempDir::new("missing");
    expect_error_at(&dir.0.join("missing.gltf"), "cannot read");
    expect_error_at(&dir.0.join("missing.glb"), "cannot read");
}

#[test]
fn invalid_json_is_an_error() {
    expect_error("broken.gltf", "{ \"asset\": { \"version\": \"2.0\" }, ", "invalid glTF JSON");
    expect_error("empty.gltf", "", "invalid glTF JSON");
    expect_error("not-gltf.gltf", r#"{"asset": 3}"#, "invalid glTF JSON");
    expect_error("text.glb", "hello", "not a binary glTF");
}

#[test]
fn a_truncated_or_missing_buffer_is_an_error() {
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    // byteLength 44; claim more (also by a non-multiple of four, which padding would hide).
    for claimed in [48, 46] {
        let truncated = replace_once(&document, r#""byteLength":44"#, &format!(r#""byteLength":{claimed}"#));
        expect_error("truncated.gltf", truncated, "truncated");
    }
    // External .bin files: missing, and shorter than byteLength.
    let blob = mesh_buffer(&TRIANGLE, &[0, 1, 2]);
    let external = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],{}}}"#,
        mesh_members(&TRIANGLE, &[0, 1, 2], Some("tri%20data.bin"))
    );
    let dir = TempDir::new("external");
    let path = dir.write("external.gltf", &external);
    let message = expect_error_at(&path, "cannot read");
    assert!(message.contains("tri data.bin"), "the missing file should be named: {message}");
    dir.write("tri data.bin", &blob[..blob.len() - 8]);
    expect_error_at(&path, "truncated");
    dir.write("tri data.bin", &blob);
    assert_eq!(load_file(&path, None, None).unwrap().scene.triangles.len(), 1, "with its .bin the file loads");
    // Malformed data URIs and unsupported schemes.
    let bad_base64 = replace_once(&document, "base64,", "base64,*");
    expect_error("bad-base64.gltf", bad_base64, "malformed base64");
    let http = external.replace("tri%20data.bin", "https://example.com/tri.bin");
    expect_error("http.gltf", http, "unsupported URI scheme");
    // "%FF" decodes to a byte that is not UTF-8: the gltf crate unwraps that decoding.
    let bad_escape = external.replace("tri%20data.bin", "tri%FF.bin");
    expect_error("bad-escape.gltf", bad_escape, "UTF-8");
}

#[test]
fn data_reaching_past_its_buffer_is_an_error() {
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let long_view = replace_once(&document, r#""byteOffset":8,"byteLength":36"#, r#""byteOffset":8,"byteLength":40"#);
    expect_error("long-view.gltf", long_view, "reaches past the end of buffer 0");
    let far_view = replace_once(
        &document,
        r#""byteOffset":8,"byteLength":36"#,
        r#""byteOffset":18446744073709551615,"byteLength":36"#,
    );
    expect_error("far-view.gltf", far_view, "reaches past the end of buffer 0");
    let long_accessor = replace_once(&document, r#""count":3,"type":"VEC3""#, r#""count":4,"type":"VEC3""#);
    expect_error("long-accessor.gltf", long_accessor, "bufferView 1 holds 36");
    let offset_accessor = replace_once(&document, r#""bufferView":1,"#, r#""bufferView":1,"byteOffset":4,"#);
    expect_error("offset-accessor.gltf", offset_accessor, "bufferView 1 holds 36");
    let empty_accessor = replace_once(&document, r#""count":3,"type":"VEC3""#, r#""count":0,"type":"VEC3""#);
    expect_error("empty-accessor.gltf", empty_accessor, "count is zero");
    // A stride shorter than the element: the gltf crate's reader would assert.
    let short_stride = replace_once(&document, r#""byteLength":36}"#, r#""byteLength":36,"byteStride":4}"#);
    expect_error("short-stride.gltf", short_stride, "less than its 12-byte elements");
    // Indices of a float type: the gltf crate's reader would reach unreachable!().
    let float_indices = replace_once(&document, r#""componentType":5123"#, r#""componentType":5126"#);
    expect_error("float-indices.gltf", float_indices, "is not allowed here");
    let vec2_positions = replace_once(&document, r#""type":"VEC3""#, r#""type":"VEC2""#);
    expect_error("vec2-positions.gltf", vec2_positions, "POSITION");
}

#[test]
fn an_index_out_of_range_is_an_error() {
    let document = triangle_document(&TRIANGLE, &[0, 1, 7]);
    let message = expect_error("bad-index.gltf", document, "out of range");
    assert!(message.contains("index 7") && message.contains("3 vertices"), "{message}");
}

#[test]
fn non_finite_positions_are_an_error_naming_the_mesh() {
    for bad in [f32::NAN, f32::INFINITY] {
        let document = triangle_document(&[[0.0, 0.0, 0.0], [1.0, bad, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2]);
        let message = expect_error("nan.gltf", document, "non-finite position");
        assert!(message.contains("mesh 0 \"tri\""), "{message}");
    }
}

#[test]
fn an_unsupported_required_extension_is_an_error() {
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let required = replace_once(
        &document,
        r#""scene":0"#,
        r#""extensionsUsed":["KHR_draco_mesh_compression"],"extensionsRequired":["KHR_draco_mesh_compression"],"scene":0"#,
    );
    let message = expect_error("draco.gltf", required, "KHR_draco_mesh_compression");
    assert!(message.contains("does not support"), "{message}");
    // meshoptimizer's compression names the gltfpack command that writes the file without it.
    let meshopt = replace_once(&document, r#""scene":0"#, r#""extensionsUsed":["EXT_meshopt_compression"],"extensionsRequired":["EXT_meshopt_compression"],"scene":0"#);
    expect_error("meshopt.gltf", meshopt, "`gltfpack -i FILE -o COPY.glb`");
    // Merely used, it is a warning.
    let used = replace_once(&document, r#""scene":0"#, r#""extensionsUsed":["KHR_materials_sheen"],"scene":0"#);
    let loaded = load_slice(used.as_bytes(), Path::new("used.gltf"), None, None).unwrap();
    assert!(loaded.warnings.iter().any(|w| w.contains("KHR_materials_sheen")), "{:?}", loaded.warnings);
    // Required supported extensions are fine.
    let supported = replace_once(
        &document,
        r#""scene":0"#,
        r#""extensionsUsed":["KHR_materials_emissive_strength"],"extensionsRequired":["KHR_materials_emissive_strength"],"scene":0"#,
    );
    assert!(load_slice(supported.as_bytes(), Path::new("supported.gltf"), None, None).is_ok());
}

#[test]
fn malformed_structure_is_an_error_not_a_panic() {
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    // Nothing to render: no mesh on the node, or no scene at all.
    expect_error(
        "no-mesh.gltf",
        replace_once(&document, r#""nodes":[{"mesh":0}]"#, r#""nodes":[{}]"#),
        "nothing to render",
    );
    expect_error("no-scene.gltf", replace_once(&document, r#""scene":0,"scenes":[{"nodes":[0]}],"#, ""), "no scene");
    // Only points.
    expect_error(
        "points.gltf",
        replace_once(&document, r#""indices":0}"#, r#""indices":0,"mode":0}"#),
        "nothing to render",
    );
    // A primitive without POSITION, and one whose POSITION accessor does not exist (the gltf
    // crate's validation would index out of bounds).
    expect_error("no-position.gltf", replace_once(&document, r#""POSITION":1"#, r#""NORMAL":1"#), "no POSITION");
    expect_error(
        "bad-position.gltf",
        replace_once(&document, r#""POSITION":1"#, r#""POSITION":9"#),
        "POSITION refers to accessor 9",
    );
    // Indices the gltf crate validates itself.
    expect_error(
        "bad-node-mesh.gltf",
        replace_once(&document, r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":5}]"#),
        "invalid glTF",
    );
    // A node that is its own child.
    expect_error(
        "cycle.gltf",
        replace_once(&document, r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"children":[0]}]"#),
        "reached twice",
    );
    // A projective node matrix and a zero quaternion.
    let projective = r#""nodes":[{"mesh":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,1,0,0,0,1]}]"#;
    expect_error("projective.gltf", replace_once(&document, r#""nodes":[{"mesh":0}]"#, projective), "projective");
    let zero_rotation = r#""nodes":[{"mesh":0,"rotation":[0,0,0,0]}]"#;
    expect_error("zero-rotation.gltf", replace_once(&document, r#""nodes":[{"mesh":0}]"#, zero_rotation), "quaternion");
    // A camera whose type names parameters it lacks (Camera::projection would unwrap None).
    let camera = r#""cameras":[{"type":"perspective","orthographic":{"xmag":1,"ymag":1,"znear":0.1,"zfar":10}}],"nodes":[{"mesh":0},{"camera":0}]"#;
    let document2 = replace_once(&document, r#""scenes":[{"nodes":[0]}]"#, r#""scenes":[{"nodes":[0,1]}]"#);
    expect_error(
        "camera-type.gltf",
        replace_once(&document2, r#""nodes":[{"mesh":0}]"#, camera),
        "no perspective parameters",
    );
    // An image in a bufferView without mimeType (Image::source would unwrap None).
    let textured = replace_once(
        &document,
        r#""meshes":"#,
        r#""images":[{"bufferView":0}],"textures":[{"source":0}],"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],"meshes":"#,
    );
    let textured = replace_once(&textured, r#""indices":0}"#, r#""indices":0,"material":0}"#);
    expect_error("image-mime.gltf", &textured, "no mimeType");
    // The same image with a mimeType: the bytes are not a PNG.
    let not_png = replace_once(&textured, r#"{"bufferView":0}"#, r#"{"bufferView":0,"mimeType":"image/png"}"#);
    expect_error("not-png.gltf", not_png, "cannot decode");
    // An external image that is missing.
    let missing_image = replace_once(&textured, r#"{"bufferView":0}"#, r#"{"uri":"nowhere.png"}"#);
    expect_error("missing-image.gltf", missing_image, "nowhere.png");
    // An image URI whose %-escape is not UTF-8 (the gltf crate's image loader unwraps that).
    let bad_escape = replace_once(&textured, r#"{"bufferView":0}"#, r#"{"uri":"bad%FF.png"}"#);
    expect_error("image-escape.gltf", bad_escape, "UTF-8");
}

/// Builds a GLB container: 12-byte header, JSON chunk (padded with spaces), BIN chunk.
fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}

fn triangle_glb() -> Vec<u8> {
    let blob = mesh_buffer(&TRIANGLE, &[0, 1, 2]);
    let members = mesh_members(&TRIANGLE, &[0, 1, 2], None);
    let members =
        members.replace(&members[members.find(r#","uri""#).unwrap()..members.find("}],\n\"bufferViews").unwrap()], "");
    let json =
        format!(r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],{members}}}"#);
    glb(&json, &blob)
}

#[test]
fn broken_glb_containers_are_errors() {
    let good = triangle_glb();
    let dir = TempDir::new("glb");
    let path = dir.write("good.glb", &good);
    assert_eq!(load_file(&path, None, None).unwrap().scene.triangles.len(), 1);
    // A header length below 12 (Glb::from_slice would subtract 12 from it unchecked).
    let mut small = good.clone();
    small[8..12].copy_from_slice(&4u32.to_le_bytes());
    expect_error("small.glb", small, "invalid GLB header");
    expect_error("truncated.glb", &good[..good.len() - 8], "truncated GLB");
    expect_error("header-only.glb", &good[..10], "truncated GLB header");
    let mut bad_chunk = good.clone();
    bad_chunk[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
    expect_error("bad-chunk.glb", bad_chunk, "invalid GLB container");
    // No BIN chunk for a buffer without uri.
    let json_only = {
        let mut g = good.clone();
        let json_length = u32::from_le_bytes(g[12..16].try_into().unwrap()) as usize;
        g.truncate(20 + json_length);
        let total = g.len() as u32;
        g[8..12].copy_from_slice(&total.to_le_bytes());
        g
    };
    expect_error("json-only.glb", json_only, "no GLB binary chunk");
}

#[test]
fn more_triangles_than_u32_can_address_is_an_error() {
    // 200 nodes instance a mesh of 2^26 vertices (a sparse accessor over zeros, so the file is
    // tiny): 200 * 2^26 / 3 triangles, more than u32::MAX. The count is checked before anything
    // is built.
    let blob: Vec<u8> = [0u8; 4].into_iter().chain([1.0f32, 0.0, 0.0].iter().flat_map(|c| c.to_le_bytes())).collect();
    let nodes: Vec<String> = (0..200).map(|_| r#"{"mesh":0}"#.to_string()).collect();
    let document = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[{}]}}],"nodes":[{}],
"buffers":[{{"byteLength":16,"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":2}},{{"buffer":0,"byteOffset":4,"byteLength":12}}],
"accessors":[{{"componentType":5126,"count":67108864,"type":"VEC3","min":[0,0,0],"max":[1,0,0],
  "sparse":{{"count":1,"indices":{{"bufferView":0,"componentType":5123}},"values":{{"bufferView":1}}}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#,
        (0..200).map(|i| i.to_string()).collect::<Vec<_>>().join(","),
        nodes.join(","),
        base64(&blob)
    );
    expect_error("bomb.gltf", document, "more than Strata's limit");
}

#[test]
fn a_zero_filled_accessor_larger_than_memory_is_refused_with_the_memory_it_would_need() {
    // A sparse accessor over zeros claims 3e8 vertices (1e8 triangles, fewer than the limit) in a file of a few hundred bytes.
    let blob: Vec<u8> = [0u8; 4].into_iter().chain([1.0f32, 0.0, 0.0].iter().flat_map(|c| c.to_le_bytes())).collect();
    let document = format!(
        r#"{{"asset":{{"version":"2.0"}},"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"buffers":[{{"byteLength":16,"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":2}},{{"buffer":0,"byteOffset":4,"byteLength":12}}],
"accessors":[{{"componentType":5126,"count":300000000,"type":"VEC3","min":[0,0,0],"max":[1,0,0],
  "sparse":{{"count":1,"indices":{{"bufferView":0,"componentType":5123}},"values":{{"bufferView":1}}}}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#,
        base64(&blob)
    );
    let message = expect_error("zeros.gltf", document, "300000000 elements without a bufferView would need 4.5 GiB");
    assert!(message.contains("(at /accessors/0)"), "{message}");
}

// ---------------------------------------------------------------------------------------------
// Robustness: systematic corruption must give Ok or Err, never a panic
// ---------------------------------------------------------------------------------------------

/// Byte ranges of the JSON numbers outside strings.
fn json_numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let bytes = text.as_bytes();
    let (mut ranges, mut i, mut in_string) = (Vec::new(), 0, false);
    while i < bytes.len() {
        let c = bytes[i];
        if in_string {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' {
                in_string = false;
            }
            i += 1;
        } else if c == b'"' {
            in_string = true;
            i += 1;
        } else if c == b'-' || c.is_ascii_digit() {
            let start = i;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || b"+-.eE".contains(&bytes[i])) {
                i += 1;
            }
            ranges.push(start..i);
        } else {
            i += 1;
        }
    }
    ranges
}

#[test]
fn corrupted_numbers_and_types_never_panic() {
    const NUMBERS: &[&str] =
        &["0", "1", "2", "3", "-1", "7", "4.5", "255", "65535", "4294967295", "18446744073709551615", "1e39"];
    const TYPES: &[&str] = &["\"SCALAR\"", "\"VEC2\"", "\"VEC3\"", "\"VEC4\"", "\"MAT4\""];
    let mut loads = 0;
    for file in [
        "Box/Box.gltf",
        "SimpleSparseAccessor/SimpleSparseAccessor.gltf",
        "Cameras/Cameras.gltf",
        "MeshPrimitiveModes/MeshPrimitiveModes.gltf",
        "KHR_lights_punctual_valid_full/valid_full.gltf",
        "BoxTextured/BoxTextured.gltf",
    ] {
        let path = sample(file);
        let text = std::fs::read_to_string(&path).unwrap();
        let mut variants = Vec::new();
        for range in json_numbers(&text) {
            for n in NUMBERS {
                variants.push(format!("{}{n}{}", &text[..range.start], &text[range.end..]));
            }
        }
        for ty in TYPES {
            for (at, found) in text.match_indices(ty) {
                for other in TYPES {
                    variants.push(format!("{}{other}{}", &text[..at], &text[at + found.len()..]));
                }
            }
        }
        for variant in variants {
            // Ok and Err are both fine. catch_unwind only lets the failure name the variant that
            // panicked; a panic fails the test either way.
            let outcome = std::panic::catch_unwind(|| {
                let _ = load_slice(variant.as_bytes(), &path, None, None);
            });
            assert!(outcome.is_ok(), "{file}: a corrupted variant panicked:\n{variant}");
            loads += 1;
        }
    }
    assert!(loads > 1000, "only {loads} variants tried");

    // GLB: every header and chunk-header field, and truncation at many points.
    let path = sample("InterpolationTest/InterpolationTest.glb");
    let glb = std::fs::read(&path).unwrap();
    let json_length = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let bin_header = 20 + json_length;
    let mut variants = Vec::new();
    for field in [4, 8, 12, bin_header] {
        for value in [0u32, 1, 11, 12, 13, 20, (glb.len() - 1) as u32, glb.len() as u32 + 1, u32::MAX] {
            let mut v = glb.clone();
            v[field..field + 4].copy_from_slice(&value.to_le_bytes());
            variants.push(v);
        }
    }
    for cut in (0..glb.len()).step_by(glb.len() / 97) {
        variants.push(glb[..cut].to_vec());
    }
    for variant in variants {
        let outcome = std::panic::catch_unwind(|| {
            let _ = load_slice(&variant, &path, None, None);
        });
        assert!(outcome.is_ok(), "a corrupted GLB of {} bytes panicked", variant.len());
    }
}

#[test]
fn vendored_samples_match_the_shared_folder_where_it_exists() {
    // tests/data/gltf-samples is a copy of ../shared/gltf-samples; where the shared folder is
    // present (the development machines), the two must hold the same files byte for byte.
    let shared = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/gltf-samples");
    if !shared.is_dir() {
        return;
    }
    fn files(root: &Path) -> Vec<PathBuf> {
        let mut out = Vec::new();
        let mut dirs = vec![root.to_path_buf()];
        while let Some(dir) = dirs.pop() {
            for entry in std::fs::read_dir(&dir).unwrap() {
                let path = entry.unwrap().path();
                if path.is_dir() { dirs.push(path) } else { out.push(path.strip_prefix(root).unwrap().to_path_buf()) }
            }
        }
        out.sort();
        out
    }
    let (ours, theirs) = (files(&samples_dir()), files(&shared));
    assert_eq!(ours, theirs, "file lists differ");
    for f in ours {
        assert!(std::fs::read(samples_dir().join(&f)).unwrap() == std::fs::read(shared.join(&f)).unwrap(), "{} differs", f.display());
    }
}

// ---------------------------------------------------------------------------------------------
// Animation: posing at shutter open, keying what moves while the shutter is open
// ---------------------------------------------------------------------------------------------

use strata::scene::Shutter;
use strata::scene::animation::{Interpolation, Track};

fn shutter(open: f32, close: f32, segments: u32) -> Option<Shutter> {
    Some(Shutter { open, close, segments })
}

#[test]
fn keyframe_tracks_interpolate_as_gltf_defines() {
    let times = vec![1.0, 2.0, 4.0];
    let values = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 2.0, 0.0)];
    let step = Track { times: times.clone(), values: values.clone(), interpolation: Interpolation::Step };
    let linear = Track { times: times.clone(), values: values.clone(), interpolation: Interpolation::Linear };
    // Held before the first key and after the last.
    for track in [&step, &linear] {
        assert_eq!(track.sample(0.0), Vec3::ZERO);
        assert_eq!(track.sample(9.0), Vec3::new(1.0, 2.0, 0.0));
    }
    assert_eq!(step.sample(1.99), Vec3::ZERO);
    assert_eq!(step.sample(2.0), Vec3::X);
    assert!(close(linear.sample(1.25), Vec3::X * 0.25, 1e-6));
    assert!(close(linear.sample(3.0), Vec3::new(1.0, 1.0, 0.0), 1e-6));
    // A cubic spline through 0 and 1 with zero tangents: the smoothstep 3 s^2 - 2 s^3; with the
    // tangents of a line (value per second times the key spacing) it is the line itself.
    let spline = |tangent: f32| Track {
        times: vec![0.0, 2.0],
        values: vec![Vec3::X * tangent, Vec3::ZERO, Vec3::X * tangent, Vec3::X * tangent, Vec3::X, Vec3::X * tangent],
        interpolation: Interpolation::CubicSpline,
    };
    for s in [0.0f32, 0.25, 0.5, 0.9, 1.0] {
        assert!(close(spline(0.0).sample(2.0 * s), Vec3::X * (3.0 * s * s - 2.0 * s * s * s), 1e-6), "smoothstep at {s}");
        assert!(close(spline(0.5).sample(2.0 * s), Vec3::X * s, 1e-6), "line at {s}");
    }
    // Rotations: slerp at a constant angular rate, the spline's result renormalized.
    let quarter = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
    let turn = Track { times: vec![0.0, 1.0], values: vec![Quat::IDENTITY, quarter], interpolation: Interpolation::Linear };
    let third = turn.sample(1.0 / 3.0);
    assert!(close(third * Vec3::X, Quat::from_rotation_z(std::f32::consts::FRAC_PI_6) * Vec3::X, 1e-6), "{third}");
    let smooth = Track {
        times: vec![0.0, 1.0],
        values: vec![Quat::IDENTITY, Quat::IDENTITY, Quat::IDENTITY, quarter, quarter, quarter],
        interpolation: Interpolation::CubicSpline,
    };
    assert!((smooth.sample(0.3).length() - 1.0).abs() < 1e-6);
}

#[test]
fn an_animated_rotation_is_keyed_through_the_shutter() {
    // AnimatedTriangle turns about +z at one revolution per second (quaternion keys every
    // quarter second, LINEAR: slerp). Shutter open from 0.1 s to 0.2 s, four segments: the keys
    // are the rest triangle turned by 36, 45, 54, 63 and 72 degrees, and the pose is the first.
    let path = sample("AnimatedTriangle/AnimatedTriangle.gltf");
    let rest = load_file(&path, None, None).unwrap();
    assert!(rest.warnings.iter().any(|w| w.contains("animations are ignored")), "{:?}", rest.warnings);
    assert!(!rest.scene.has_motion());
    let moving = load_file(&path, None, shutter(0.1, 0.2, 4)).unwrap();
    assert!(!moving.warnings.iter().any(|w| w.contains("animations")), "{:?}", moving.warnings);
    let (before, after) = (&rest.scene.triangles[0], &moving.scene.triangles[0]);
    assert_eq!(after.motion.len(), 5);
    for (k, key) in after.motion.iter().enumerate() {
        let turn = Quat::from_rotation_z((36.0 + 9.0 * k as f32).to_radians());
        for corner in 0..3 {
            let expected = turn * before.positions[corner];
            assert!(close(key.positions[corner], expected, 1e-5), "key {k} corner {corner}: {} vs {expected}", key.positions[corner]);
            assert!(close(key.normals[corner], turn * before.normals[corner], 1e-5), "key {k} normal {corner}");
        }
    }
    assert_eq!(after.positions, after.motion[0].positions);
    // A shutter that opens and closes at once poses the scene without motion.
    let posed = load_file(&path, None, shutter(0.125, 0.125, 4)).unwrap().scene;
    assert!(!posed.has_motion());
    let turn = Quat::from_rotation_z(45f32.to_radians());
    assert!(close(posed.triangles[0].positions[1], turn * before.positions[1], 1e-5));
}

/// One triangle instanced by three nodes: node 0 slides along +x (LINEAR, 2 units per second),
/// node 1 (at z = 5) jumps 3 units in +y at 0.5 s (STEP), node 2 stays put. `extra` is spliced into node 0.
fn animated_document(extra: &str, times: [f32; 2]) -> String {
    let mut blob = mesh_buffer(&TRIANGLE, &[0, 1, 2]);
    let animation_offset = blob.len();
    let floats = [times[0], times[1], 0.0, 0.5, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 3.0, 5.0];
    blob.extend(floats.iter().flat_map(|f| f.to_le_bytes()));
    let (view, len) = (animation_offset, blob.len());
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1,2]}}],
"nodes":[{{"mesh":0{extra}}},{{"mesh":0,"translation":[0,0,5]}},{{"mesh":0,"translation":[0,0,-5]}}],
"buffers":[{{"byteLength":{len},"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":6}},{{"buffer":0,"byteOffset":8,"byteLength":36}},
  {{"buffer":0,"byteOffset":{view},"byteLength":8}},{{"buffer":0,"byteOffset":{v1},"byteLength":24}},{{"buffer":0,"byteOffset":{v2},"byteLength":24}},
  {{"buffer":0,"byteOffset":{v3},"byteLength":8}}],
"accessors":[{{"bufferView":0,"componentType":5123,"count":3,"type":"SCALAR"}},
  {{"bufferView":1,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
  {{"bufferView":2,"componentType":5126,"count":2,"type":"SCALAR","min":[{t0}],"max":[{t1}]}},
  {{"bufferView":3,"componentType":5126,"count":2,"type":"VEC3"}},
  {{"bufferView":4,"componentType":5126,"count":2,"type":"VEC3"}},
  {{"bufferView":5,"componentType":5126,"count":2,"type":"SCALAR","min":[0],"max":[0.5]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":1}},"indices":0}}]}}],
"animations":[{{"samplers":[{{"input":2,"output":3,"interpolation":"LINEAR"}},{{"input":5,"output":4,"interpolation":"STEP"}}],
  "channels":[{{"sampler":0,"target":{{"node":0,"path":"translation"}}}},{{"sampler":1,"target":{{"node":1,"path":"translation"}}}}]}}]}}"#,
        base64(&blob),
        v1 = view + 16,
        v2 = view + 40,
        v3 = view + 8,
        t0 = times[0],
        t1 = times[1],
    )
}

#[test]
fn linear_motion_takes_two_keys_a_step_takes_every_key_and_the_rest_stays_put() {
    let text = animated_document("", [0.0, 1.0]);
    let scene = load_slice(text.as_bytes(), Path::new("animated.gltf"), None, shutter(0.25, 0.75, 2)).unwrap().scene;
    let by_z = |z: f32| scene.triangles.iter().find(|t| t.positions[0].z == z).unwrap();
    // Sliding: 0.5 units along x at shutter open, 1.5 at close, exactly linear: two keys.
    let slide = by_z(0.0);
    assert_eq!(slide.motion.len(), 2);
    assert!(close(slide.motion[0].positions[0], Vec3::new(0.5, 0.0, 0.0), 1e-6));
    assert!(close(slide.motion[1].positions[0], Vec3::new(1.5, 0.0, 0.0), 1e-6));
    // The step at 0.5 s: keys at 0.25, 0.5 and 0.75 s hold y = 0, 3, 3.
    let jump = by_z(5.0);
    let ys: Vec<f32> = jump.motion.iter().map(|k| k.positions[0].y).collect();
    assert_eq!(ys, [0.0, 3.0, 3.0]);
    assert!(by_z(-5.0).motion.is_empty());
    // The scene's bounds hold the triangle wherever it goes.
    assert!(scene.bounds().1.x >= 2.5 && scene.bounds().1.y >= 4.0, "{:?}", scene.bounds());
}

#[test]
fn broken_animations_are_errors_that_name_the_channel() {
    let expect = |text: String, needle: &str| {
        let message = load_slice(text.as_bytes(), Path::new("animated.gltf"), None, shutter(0.0, 1.0, 2)).unwrap_err().to_string();
        assert!(message.contains("animated.gltf") && message.contains(needle), "{message}");
    };
    expect(animated_document("", [1.0, 0.5]), "strictly increasing");
    expect(animated_document("", [0.0, f32::NAN]).replace("NaN", "1"), "strictly increasing");
    expect(animated_document(r#","matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]"#, [0.0, 1.0]), "is animated but has a matrix");
}

#[test]
fn animated_samples_load_with_a_shutter() {
    // Real exporters' animations: BoxAnimated (translation and rotation through a three-level
    // hierarchy) and InterpolationTest (STEP, LINEAR and CUBICSPLINE for each of T, R and S).
    for (file, open, close) in [("BoxAnimated/BoxAnimated.gltf", 1.0, 1.5), ("InterpolationTest/InterpolationTest.glb", 0.5, 1.5)] {
        let loaded = load_file(&sample(file), None, shutter(open, close, 8)).unwrap_or_else(|e| panic!("{e}"));
        let scene = &loaded.scene;
        let moving = scene.triangles.iter().filter(|t| !t.motion.is_empty()).count();
        assert!(moving > 0 && moving < scene.triangles.len(), "{file}: {moving} of {} triangles move", scene.triangles.len());
        for t in &scene.triangles {
            assert!(t.swept_positions().all(|p| p.is_finite()), "{file}");
            assert!(t.motion.iter().all(|k| k.normals.iter().all(|n| (n.length() - 1.0).abs() < 1e-4)), "{file}: unit normals");
            assert!(t.motion.is_empty() || t.motion.len() == 2 || t.motion.len() == 9, "{file}: {} keys", t.motion.len());
        }
    }
}

#[test]
fn material_textures_are_decoded_as_colour_or_data_and_scale_the_factors() {
    // One PNG as every texture of a material: the base colour and emissive textures decode it
    // from sRGB, the metallic-roughness (metalness in B, roughness in G) and normal textures
    // read it linear; the shading point takes metallic = factor x B and roughness = factor x G.
    use strata::device_data::scene_data::SceneData;
    let document = material_document(&format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}},"metallicRoughnessTexture":{{"index":0}},"metallicFactor":0.5,"roughnessFactor":0.8}},
  "normalTexture":{{"index":0,"scale":0.5}},"emissiveTexture":{{"index":0}},"emissiveFactor":[1,1,1]}}]"#,
            base64(&png(1, 1, 8, 2, &[vec![10, 128, 204]]))));
    let scene = load_slice(document.as_bytes(), Path::new("metal.gltf"), None, None).unwrap().scene;
    let m = &scene.materials[0];
    let (colour, data) = (&scene.textures[m.base_color_texture.unwrap() as usize], &scene.textures[m.metallic_roughness_texture.unwrap() as usize]);
    assert_eq!(data.texels, vec![[10.0 / 255.0, 128.0 / 255.0, 204.0 / 255.0, 1.0]]);
    assert_eq!(colour.texels[0][1], srgb_to_linear(128.0 / 255.0));
    // The normal map is data (linear), the emissive texture colour (sRGB): the same two textures.
    assert_eq!((m.normal_texture, m.normal_scale, m.emissive_texture), (m.metallic_roughness_texture, 0.5, m.base_color_texture));
    assert_eq!(scene.textures.len(), 2);
    let data = SceneData::new(&scene, 4, 4);
    let s = strata::cpu::surface::surface_at(&data, 0, 0.2, 0.2, -Vec3::Z, 0.0, 0.0);
    assert!((s.bsdf.metallic - 0.5 * 204.0 / 255.0).abs() < 1e-6 && (s.bsdf.roughness - 0.8 * 128.0 / 255.0).abs() < 1e-6, "{:?}", s.bsdf);
    assert!(strata::device_data::features::Features::of(&data).textures && strata::device_data::features::Features::of(&data).glossy);
}

#[test]
fn a_texture_transform_moves_where_the_texture_is_read() {
    // KHR_texture_transform on the base colour texture: scale (2, 3), then a quarter turn, then
    // the offset (0.1, 0.2), as the extension composes them; a texCoord override of 0. Then a
    // lookup through an offset of half the texture: u = 0.1 reads u' = 0.6, 70% of the way from
    // the black texel's centre to the white one's.
    let with_transform = |transform: &str| {
        let document = material_document(&format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],"extensionsUsed":["KHR_texture_transform"],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0,"extensions":{{"KHR_texture_transform":{transform}}}}}}}}}]"#,
                base64(&png(2, 1, 8, 0, &[vec![0, 255]]))));
        load_slice(document.as_bytes(), Path::new("transform.gltf"), None, None).unwrap().scene
    };
    let scene = with_transform(r#"{"offset":[0.1,0.2],"rotation":1.5707963,"scale":[2,3],"texCoord":0}"#);
    let [u, v] = scene.textures[0].transform;
    let expected = [[0.0, -3.0, 0.1], [2.0, 0.0, 0.2]];
    for (row, want) in [u, v].iter().zip(expected) {
        assert!(row.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-6), "{u:?} {v:?}");
    }
    let scene = with_transform(r#"{"offset":[0.5,0]}"#);
    let mut clamped = scene.clone();
    for t in &mut clamped.textures {
        (t.wrap_s, t.wrap_t) = (Wrap::ClampToEdge, Wrap::ClampToEdge);
    }
    let data = strata::device_data::scene_data::SceneData::new(&clamped, 4, 4);
    let texel = strata::cpu::texture::sample_texture(&data, 0, Vec2::new(0.1, 0.5));
    assert!((texel.x - 0.7).abs() < 1e-6, "{texel}");
    // The normal texture's transform too (read from the JSON; the gltf crate has no accessor).
    let document = material_document(&format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],"extensionsUsed":["KHR_texture_transform"],
"materials":[{{"normalTexture":{{"index":0,"extensions":{{"KHR_texture_transform":{{"offset":[0.25,0],"scale":[2,2]}}}}}}}}]"#,
            base64(&png(2, 1, 8, 0, &[vec![0, 255]]))));
    let scene = load_slice(document.as_bytes(), Path::new("normal.gltf"), None, None).unwrap().scene;
    let normal = &scene.textures[scene.materials[0].normal_texture.unwrap() as usize];
    assert_eq!(normal.transform, [[2.0, -0.0, 0.25], [0.0, 2.0, 0.0]]);
}

#[test]
fn alpha_modes_are_imported_with_their_cutoff_and_factor() {
    use strata::scene::AlphaMode;
    for (json, mode) in [
        (r#""alphaMode":"MASK","alphaCutoff":0.3"#, AlphaMode::Mask { cutoff: 0.3 }),
        (r#""alphaMode":"MASK""#, AlphaMode::Mask { cutoff: 0.5 }),
        (r#""alphaMode":"BLEND""#, AlphaMode::Blend),
        (r#""alphaMode":"OPAQUE""#, AlphaMode::Opaque),
    ] {
        let document = material_document(&format!(r#""materials":[{{"pbrMetallicRoughness":{{"baseColorFactor":[1,1,1,0.4]}},{json}}}]"#));
        let scene = load_slice(document.as_bytes(), Path::new("alpha.gltf"), None, None).unwrap().scene;
        assert_eq!((scene.materials[0].alpha_mode, scene.materials[0].alpha), (mode, 0.4), "{json}");
    }
}

#[test]
fn the_index_of_refraction_is_imported_and_checked() {
    let with = |ior: &str| {
        let document = material_document(&format!(r#""extensionsUsed":["KHR_materials_ior"],"materials":[{{"extensions":{{"KHR_materials_ior":{{"ior":{ior}}}}}}}]"#));
        load_slice(document.as_bytes(), Path::new("ior.gltf"), None, None)
    };
    assert_eq!(with("2.0").unwrap().scene.materials[0].ior, 2.0);
    let message = with("0.5").unwrap_err().to_string();
    assert!(message.contains("ior.gltf") && message.contains("ior 0.5"), "{message}");
}

#[test]
fn transmission_and_its_texture_are_imported_and_a_bad_texture_index_is_an_error() {
    let image = format!(r#","images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}]"#, base64(&png(1, 1, 8, 2, &[vec![128, 0, 0]])));
    let with_image = |extension: &str, image: &str| {
        let document = material_document(&format!(r#""extensionsUsed":["KHR_materials_transmission"],"materials":[{{"extensions":{{"KHR_materials_transmission":{extension}}}}}]{image}"#));
        load_slice(document.as_bytes(), Path::new("glass.gltf"), None, None)
    };
    let with = |extension: &str| with_image(extension, "");
    assert_eq!(with(r#"{"transmissionFactor":0.7}"#).unwrap().scene.materials[0].transmission, 0.7);
    // The texture's R, linear, scales the factor at the shading point.
    let scene = with_image(r#"{"transmissionFactor":0.5,"transmissionTexture":{"index":0}}"#, &image).unwrap().scene;
    let data = strata::device_data::scene_data::SceneData::new(&scene, 4, 4);
    let s = strata::cpu::surface::surface_at(&data, 0, 0.2, 0.2, -Vec3::Z, 0.0, 0.0);
    assert!((s.bsdf.transmission - 0.5 * 128.0 / 255.0).abs() < 1e-6, "{:?}", s.bsdf);
    assert!(strata::device_data::features::Features::of(&data).textures);
    let message = with(r#"{"transmissionFactor":1.5}"#).unwrap_err().to_string();
    assert!(message.contains("glass.gltf") && message.contains("transmissionFactor"), "{message}");
    let message = with(r#"{"transmissionFactor":1,"transmissionTexture":{"index":9}}"#).unwrap_err().to_string();
    assert!(message.contains("glass.gltf"), "{message}");
}

#[test]
fn tangents_are_read_from_the_file() {
    // Cube carries a TANGENT attribute: every triangle gets unit tangents orthogonal to its
    // normals, with a bitangent sign of +-1; files without one leave the frame to the
    // texture coordinates.
    let cube = load_sample("Cube/Cube.gltf").scene;
    for t in &cube.triangles {
        let tangents = t.tangents.expect("Cube's TANGENT");
        for (tangent, n) in tangents.iter().zip(t.normals) {
            assert!((tangent.truncate().length() - 1.0).abs() < 1e-5 && tangent.w.abs() == 1.0, "{tangent}");
            assert!(tangent.truncate().dot(n).abs() < 1e-3, "tangent {tangent} against normal {n}");
        }
    }
    assert!(load_sample("BoxTextured/BoxTextured.gltf").scene.triangles.iter().all(|t| t.tangents.is_none()));
}

/// Numbers a file may hold that are finite but hostile: coordinates near f32's limit (whose
/// products overflow), subnormal ones, and transforms that flatten the mesh (a zero scale, whose
/// matrix has no inverse for the normals). Each is an error with a message, or loads and renders
/// an image without NaN or infinity and without a sample left out.
#[test]
fn hostile_numbers_are_refused_or_render_finite_images() {
    use strata::device_data::scene_data::SceneData;
    use strata::render::{Device, RenderSettings, render};
    let big = 1e38f32;
    let tiny = 1e-40f32;
    let cases: Vec<(&str, String)> = vec![
        ("huge coordinates", triangle_document(&[[0.0, 0.0, 0.0], [big, 0.0, 0.0], [0.0, big, 0.0]], &[0, 1, 2])),
        ("huge and negative", triangle_document(&[[-big, -big, 0.0], [big, -big, 0.0], [0.0, big, -big]], &[0, 1, 2])),
        ("subnormal coordinates", triangle_document(&[[0.0, 0.0, 0.0], [tiny, 0.0, 0.0], [0.0, tiny, 0.0]], &[0, 1, 2])),
        ("a zero scale", replace_once(&triangle_document(&TRIANGLE, &[0, 1, 2]), r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"scale":[1,0,1]}]"#)),
        ("an all-zero scale", replace_once(&triangle_document(&TRIANGLE, &[0, 1, 2]), r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"scale":[0,0,0]}]"#)),
        ("a singular matrix", replace_once(&triangle_document(&TRIANGLE, &[0, 1, 2]), r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"matrix":[1,0,0,0, 1,0,0,0, 0,0,1,0, 0,0,0,1]}]"#)),
        // Beside an ordinary triangle, the hostile one is skipped with a warning that counts it.
        ("a huge triangle beside an ordinary one", triangle_document(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [big, 0.0, 0.0], [0.0, big, 0.0]], &[0, 1, 2, 0, 3, 4])),
        ("a huge translation", replace_once(&triangle_document(&TRIANGLE, &[0, 1, 2]), r#""nodes":[{"mesh":0}]"#, r#""nodes":[{"mesh":0,"translation":[3e38,0,0]}]"#)),
    ];
    for (what, document) in cases {
        match load_slice(document.as_bytes(), Path::new("hostile.gltf"), None, None) {
            Err(e) => {
                let message = e.to_string();
                assert!(message.contains("hostile.gltf") && message.contains("no area in 32-bit floats"), "{what}: {message}");
                eprintln!("{what}: refused: {message}");
            }
            Ok(loaded) => {
                let data = SceneData::new(&loaded.scene, 8, 8);
                let out = render(&data, &RenderSettings { width: 8, height: 8, spp: 4, ..Default::default() }, Device::Cpu, None, |_| {}).unwrap();
                assert_eq!(out.dropped_samples, 0, "{what}: samples left out");
                assert!(out.film.iter().all(|p| p.mean.iter().chain(&p.m2).all(|x| x.is_finite())), "{what}: a non-finite pixel");
                assert!(loaded.warnings.iter().any(|w| w.contains("1 degenerate")), "{what}: {:?}", loaded.warnings);
                eprintln!("{what}: loaded ({:?}), rendered finite", loaded.warnings);
            }
        }
    }
}

/// Every input in tests/fuzz-found once crashed the importer: each must now load or be an error
/// (with a shutter open, as the fuzz target loads them), and the ones listed name their cause.
#[test]
fn inputs_the_fuzzer_found_are_errors_not_panics() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz-found");
    let causes = [("animation-target-path.glb", "target path"), ("animation-interpolation.glb", "interpolation")];
    let mut seen = 0;
    for entry in std::fs::read_dir(&dir).unwrap().flatten() {
        let path = entry.path();
        // The glTF and GLB ones (the EXR is an environment map's: tests/cpu/settings.rs).
        if !path.extension().is_some_and(|e| e == "gltf" || e == "glb") {
            continue;
        }
        seen += 1;
        let bytes = std::fs::read(&path).unwrap();
        // Posed with a shutter, as the fuzz target does: the animations are read only then.
        let shutter = strata::scene::Shutter { open: 0.0, close: 1.0, segments: 2 };
        let result = std::panic::catch_unwind(|| load_slice(&bytes, &path, None, Some(shutter)).map(|_| ()));
        let outcome = result.unwrap_or_else(|_| panic!("{} panics", path.display()));
        let name = path.file_name().unwrap().to_str().unwrap();
        if let Some((_, cause)) = causes.iter().find(|(file, _)| *file == name) {
            let message = outcome.expect_err("an error").to_string();
            assert!(message.contains(cause) && message.contains(name), "{name}: {message}");
        }
    }
    assert!(seen >= causes.len(), "the inputs are in {}", dir.display());
}

/// What `--watch` watches of a scene besides its file: the buffers and images it names by
/// relative URI, and nothing embedded.
#[test]
fn a_gltf_names_its_external_files() {
    let samples = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-samples");
    let folder = samples.join("EmissiveStrengthTest");
    let files = strata::scene::gltf::external_files(&folder.join("EmissiveStrengthTest.gltf"));
    assert_eq!(files, [folder.join("EmissiveStrengthTest.bin"), folder.join("PlainGrid.png")]);
    assert!(files.iter().all(|f| f.exists()));
    assert!(strata::scene::gltf::external_files(&samples.join("Box/Box.gltf")).is_empty(), "Box embeds its buffer");
}

#[test]
fn vertex_colours_multiply_the_base_colour_and_its_alpha() {
    use strata::cpu::{alpha::stops_at, surface::surface_at};
    use strata::device_data::scene_data::SceneData;
    // VertexColorTest: its checks mesh carries COLOR_0 (float RGBA), its label mesh none.
    let path = sample("VertexColorTest/VertexColorTest.gltf");
    let scene = load_file(&path, None, None).unwrap().scene;
    let coloured: Vec<[glam::Vec4; 3]> = scene.triangles.iter().filter_map(|t| t.colors).collect();
    assert!(!coloured.is_empty() && coloured.len() < scene.triangles.len(), "{} coloured", coloured.len());
    assert!(coloured.iter().flatten().all(|c| c.min_element() >= 0.0 && c.max_element() <= 1.0 && c.w == 1.0));
    assert!(coloured.iter().flatten().any(|c| c.truncate() != Vec3::ONE), "the checks are coloured");
    // Integer colours must be normalized (glTF's rule), or they are an error naming the accessor.
    let text = std::fs::read_to_string(&path).unwrap();
    let integers = replace_once(&text, "\"bufferView\" : 10,\n            \"componentType\" : 5126,", "\"bufferView\" : 10,\n            \"componentType\" : 5121,");
    let message = load_slice(integers.as_bytes(), &path, None, None).unwrap_err().to_string();
    assert!(message.contains("COLOR_0") && message.contains("normalized"), "{message}");

    // One triangle, red, green and blue at its corners, on a white MASK material whose alpha
    // the colours' alpha takes below the cutoff at the third corner.
    let mut triangle = scene.triangles[0].clone();
    triangle.motion.clear();
    triangle.material = 0;
    triangle.colors = Some([
        glam::Vec4::new(1.0, 0.0, 0.0, 1.0),
        glam::Vec4::new(0.0, 1.0, 0.0, 1.0),
        glam::Vec4::new(0.0, 0.0, 1.0, 0.0),
    ]);
    let material = strata::scene::Material {
        base_color: Vec3::splat(0.5),
        alpha_mode: strata::scene::AlphaMode::Mask { cutoff: 0.5 },
        ..Default::default()
    };
    let plain = Scene { triangles: vec![triangle], materials: vec![material], textures: vec![], ..scene };
    let data = SceneData::new(&plain, 8, 8);
    let [p0, p1, p2] = plain.triangles[0].positions;
    let direction = -plain.triangles[0].cross().normalize();
    for (b1, b2, expected) in [(0.0, 0.0, Vec3::X), (1.0, 0.0, Vec3::Y), (0.0, 1.0, Vec3::Z), (0.25, 0.25, Vec3::new(0.5, 0.25, 0.25))] {
        let base_color = surface_at(&data, 0, b1, b2, direction, 0.0, 0.0).bsdf.base_color;
        assert_close(base_color, 0.5 * expected, 1e-6, &format!("base colour at ({b1}, {b2})"));
        let origin = (1.0 - b1 - b2) * p0 + b1 * p1 + b2 * p2 - direction;
        assert_eq!(stops_at(&data, 0, b1, b2, origin, direction.recip()), b2 < 0.5, "alpha at ({b1}, {b2})");
    }
}

#[test]
fn a_volume_makes_a_solid_that_absorbs_by_its_attenuation() {
    let with = |volume: &str| {
        let document = material_document(&format!(
            r#""extensionsUsed":["KHR_materials_transmission","KHR_materials_volume"],"materials":[{{"extensions":{{"KHR_materials_transmission":{{"transmissionFactor":1}},"KHR_materials_volume":{volume}}}}}]"#
        ));
        load_slice(document.as_bytes(), Path::new("solid.gltf"), None, None).map(|l| l.scene.materials[0].clone())
    };
    // No thickness: the thin wall of glTF's default, clear.
    let thin = with(r#"{"attenuationColor":[0.5,0.5,0.5],"attenuationDistance":2}"#).unwrap();
    assert!(thin.thin_walled && thin.absorption == Vec3::ZERO);
    // A thickness and no attenuation: a clear solid.
    let clear = with(r#"{"thicknessFactor":1}"#).unwrap();
    assert!(!clear.thin_walled && clear.absorption == Vec3::ZERO, "{:?}", clear.absorption);
    // What is left after the attenuation distance is the colour: -ln(c) / d per unit length.
    let tinted = with(r#"{"thicknessFactor":1,"attenuationColor":[0.8,0.5,1],"attenuationDistance":2}"#).unwrap();
    assert_close(tinted.absorption, Vec3::new(-0.8f32.ln() / 2.0, -0.5f32.ln() / 2.0, 0.0), 1e-7, "absorption");
    // A colour of 0 absorbs everything, finitely; bad numbers are errors naming the file.
    let black = with(r#"{"thicknessFactor":1,"attenuationColor":[0,1,1],"attenuationDistance":1}"#).unwrap();
    assert!(black.absorption.x.is_finite() && (-black.absorption.x).exp() == 0.0, "{}", black.absorption);
    for (bad, what) in [(r#"{"thicknessFactor":1,"attenuationDistance":0}"#, "attenuationDistance"), (r#"{"thicknessFactor":1,"attenuationColor":[2,1,1]}"#, "attenuationColor")] {
        let message = with(bad).unwrap_err().to_string();
        assert!(message.contains("solid.gltf") && message.contains(what), "{bad}: {message}");
    }
}

#[test]
fn errors_are_typed_and_point_into_the_json() {
    use strata::scene::SceneError;
    use strata::scene::gltf::GltfError;
    // (file, its document, the JSON pointer of the element at fault; None where the file as a
    // whole is at fault).
    let document = triangle_document(&TRIANGLE, &[0, 1, 2]);
    let projective = r#""nodes":[{"mesh":0,"matrix":[1,0,0,0,0,1,0,0,0,0,1,1,0,0,0,1]}]"#;
    let cases: Vec<(&str, Vec<u8>, Option<&str>)> = vec![
        ("nan.gltf", triangle_document(&[[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2]).into(), Some("/meshes/0/primitives/0/attributes/POSITION")),
        ("bad-index.gltf", triangle_document(&TRIANGLE, &[0, 1, 7]).into(), Some("/meshes/0/primitives/0/indices")),
        ("long-accessor.gltf", replace_once(&document, r#""count":3,"type":"VEC3""#, r#""count":4,"type":"VEC3""#).into(), Some("/bufferViews/1")),
        ("empty-accessor.gltf", replace_once(&document, r#""count":3,"type":"VEC3""#, r#""count":0,"type":"VEC3""#).into(), Some("/accessors/1")),
        ("projective.gltf", replace_once(&document, r#""nodes":[{"mesh":0}]"#, projective).into(), Some("/nodes/0")),
        ("broken.gltf", b"{ \"asset\": ".to_vec(), None),
    ];
    let dir = TempDir::new("typed");
    for (name, bytes, pointer) in cases {
        let path = dir.write(name, &bytes);
        let error = load_file(&path, None, None).err().unwrap_or_else(|| panic!("{name} loads"));
        let message = error.to_string();
        let SceneError::Gltf { path: at, source } = &error else { panic!("{name}: not a glTF error: {error:?}") };
        assert_eq!(at, &path, "{name}");
        assert_eq!(source.pointer(), pointer, "{name}: {message}");
        if let Some(pointer) = pointer {
            assert!(message.ends_with(&format!("(at {pointer})")), "{name}: the message ends with the pointer: {message}");
        } else {
            assert!(matches!(source, GltfError::File(_)), "{name}: {source:?}");
        }
    }
}

#[test]
fn a_buffer_or_image_that_is_no_regular_file_is_refused_by_name() {
    // /dev/zero never ends: read, it would take all memory. A buffer is read up to its byteLength
    // and only from a regular file; an image only from a regular file.
    if !Path::new("/dev/zero").exists() {
        return;
    }
    let document = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
{}}}"#,
        mesh_members(&TRIANGLE, &[0, 1, 2], Some("/dev/zero"))
    );
    let message = expect_error("zero-buffer.gltf", document, "/dev/zero");
    assert!(message.contains("not a regular file") && message.contains("(at /buffers/0)"), "{message}");
    let image = material_document(r#""images":[{"uri":"/dev/zero"}],"textures":[{"source":0}],"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}]"#);
    let message = expect_error("zero-image.gltf", image, "/dev/zero");
    assert!(message.contains("not a regular file") && message.contains("(at /images/0)"), "{message}");
}

#[test]
fn an_image_of_absurd_dimensions_is_refused_at_its_header_with_the_memory_it_would_need() {
    // A PNG whose header claims 100000 x 100000 pixels over a few bytes of data, and a JPEG
    // whose frame header claims 60000 x 60000: both refused before decoding, by name.
    let huge_png = png(100_000, 100_000, 8, 2, &[vec![0; 3]]);
    let mut huge_jpeg = vec![0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x11, 8, 0xEA, 0x60, 0xEA, 0x60, 3];
    for component in 1..=3u8 {
        huge_jpeg.extend([component, 0x11, 0]);
    }
    // The decoder reads headers up to the start of scan.
    huge_jpeg.extend([0xFF, 0xDA, 0x00, 0x0C, 3, 1, 0, 2, 0x11, 3, 0x11, 0, 63, 0, 0xFF, 0xD9]);
    for (name, bytes, mime, size, gib) in [("png", huge_png, "image/png", "100000x100000", "270 GiB"), ("jpeg", huge_jpeg, "image/jpeg", "60000x60000", "97 GiB")] {
        let document = material_document(&format!(r#""images":[{{"uri":"data:{mime};base64,{}"}}],"textures":[{{"source":0}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}]"#, base64(&bytes)));
        let message = expect_error(&format!("huge-{name}.gltf"), document, "image 0");
        assert!(message.contains(size) && message.contains(gib) && message.contains("(at /images/0)"), "{message}");
    }
}

#[test]
fn a_quantized_copy_of_the_duck_decodes_within_half_a_step_of_the_original() {
    use crate::common::quantization::*;
    let (float, quantized, quanta) = load_both();
    check_quantized_vertices_lie_within_half_a_step(&float, &quantized, &quanta);
    // Without the extension declared, its types are refused by name.
    let (undeclared, _) = quantized_duck(false);
    let message = expect_error("undeclared.gltf", undeclared, "needs KHR_mesh_quantization");
    assert!(message.contains("POSITION") && message.contains("(at /meshes/0/primitives/0/attributes/POSITION)"), "{message}");
}

#[test]
fn every_quantized_component_type_decodes_by_the_specs_formula() {
    // One triangle per type: its POSITION components are three raw values, each vertex one of
    // them on x (y and z make the triangle: (v, 0, 0), (v, 1, 0), (v, 0, 1) in raw units), and
    // the decoded x must be the closed form exactly: c / 127 etc. clamped at -1 (normalized),
    // the value itself (not).
    type Case = (u32, bool, [i32; 3], [f32; 3]);
    let cases: [Case; 8] = [
        (5120, true, [-128, -127, 127], [-1.0, -1.0, 1.0]),
        (5121, true, [0, 51, 255], [0.0, 0.2, 1.0]),
        (5122, true, [-32768, 16384, 32767], [-1.0, 16384.0 / 32767.0, 1.0]),
        (5123, true, [0, 13107, 65535], [0.0, 0.2, 1.0]),
        (5120, false, [-128, -3, 127], [-128.0, -3.0, 127.0]),
        (5121, false, [0, 3, 255], [0.0, 3.0, 255.0]),
        (5122, false, [-32768, 300, 32767], [-32768.0, 300.0, 32767.0]),
        (5123, false, [0, 300, 65535], [0.0, 300.0, 65535.0]),
    ];
    for (component_type, normalized, raw, expected) in cases {
        let size = match component_type { 5120 | 5121 => 1, _ => 2 };
        let one = match (component_type, normalized) {
            (_, false) => 1,
            (5120, true) => 127,
            (5121, true) => 255,
            (5122, true) => 32767,
            _ => 65535,
        };
        let mut blob = Vec::new();
        for (k, &v) in raw.iter().enumerate() {
            let vertex = [v, if k == 1 { one } else { 0 }, if k == 2 { one } else { 0 }];
            for c in vertex {
                blob.extend(&c.to_le_bytes()[..size]);
            }
            blob.resize(blob.len().next_multiple_of(4), 0); // elements 4-byte aligned
        }
        let stride = blob.len() / 3;
        let document = format!(
            r#"{{"asset":{{"version":"2.0"}},"extensionsUsed":["KHR_mesh_quantization"],"extensionsRequired":["KHR_mesh_quantization"],
"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],
"bufferViews":[{{"buffer":0,"byteLength":{},"byteStride":{stride}}}],
"accessors":[{{"bufferView":0,"componentType":{component_type},"normalized":{normalized},"count":3,"type":"VEC3","min":[-40000,0,0],"max":[70000,70000,70000]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}]}}"#,
            blob.len(),
            base64(&blob),
            blob.len()
        );
        let scene = load_slice(document.as_bytes(), Path::new("quantized.gltf"), None, None).unwrap_or_else(|e| panic!("type {component_type} normalized {normalized}: {e}")).scene;
        let xs = scene.triangles[0].positions.map(|p| p.x);
        assert_eq!(xs, expected, "type {component_type} normalized {normalized}: raw {raw:?}");
    }
}

#[test]
fn khr_materials_specular_reads_its_factor_and_its_texture() {
    // Its strength is the factor times the texture's alpha (linear; the colour channels are the
    // colour texture's business, not this one's).
    let image = png(1, 1, 8, 6, &[vec![30, 60, 90, 51]]);
    let document = material_document(&format!(
        r#""extensionsUsed":["KHR_materials_specular"],"images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],
"materials":[{{"extensions":{{"KHR_materials_specular":{{"specularFactor":0.5,"specularTexture":{{"index":0}}}}}}}}]"#,
        base64(&image)
    ));
    let scene = load_slice(document.as_bytes(), Path::new("specular.gltf"), None, None).unwrap().scene;
    let material = &scene.materials[scene.triangles[0].material as usize];
    assert_eq!(material.specular, 0.5);
    let texture = &scene.textures[material.specular_texture.expect("the specular texture is read") as usize];
    assert_eq!(texture.texels[0][3], 51.0 / 255.0);
    // Its colour factor (above 1 allowed: glTF clamps F0) and its colour texture, sRGB.
    let coloured = document.replace(r#""specularFactor":0.5"#, r#""specularFactor":0.5,"specularColorFactor":[2,0.5,0.5],"specularColorTexture":{"index":0}"#);
    let scene = load_slice(coloured.as_bytes(), Path::new("specular.gltf"), None, None).unwrap().scene;
    let material = &scene.materials[scene.triangles[0].material as usize];
    assert_eq!(material.specular_color, Vec3::new(2.0, 0.5, 0.5));
    let texture = &scene.textures[material.specular_color_texture.expect("the colour texture is read") as usize];
    assert!((texture.texels[0][0] - 0.012_983).abs() < 1e-5, "sRGB 30 decodes to 0.012983, not {}", texture.texels[0][0]);
    let negative = document.replace(r#""specularFactor":0.5"#, r#""specularFactor":0.5,"specularColorFactor":[1,-0.5,0.5]"#);
    expect_error("specular.gltf", negative, "specularColorFactor [1.0, -0.5, 0.5] must be finite and not negative");
}

#[test]
fn khr_materials_clearcoat_reads_its_factors() {
    let document = material_document(r#""extensionsUsed":["KHR_materials_clearcoat"],
"materials":[{"extensions":{"KHR_materials_clearcoat":{"clearcoatFactor":0.75,"clearcoatRoughnessFactor":0.25}}}]"#);
    let loaded = load_slice(document.as_bytes(), Path::new("clearcoat.gltf"), None, None).unwrap();
    let material = &loaded.scene.materials[loaded.scene.triangles[0].material as usize];
    assert_eq!((material.clearcoat, material.clearcoat_roughness), (0.75, 0.25));
    assert!(!loaded.warnings.iter().any(|w| w.contains("clearcoat")), "{:?}", loaded.warnings);
    // Its textures are not read yet, and say so; a factor outside [0, 1] is an error.
    let textured = document.replace(r#""clearcoatRoughnessFactor":0.25"#, r#""clearcoatRoughnessFactor":0.25,"clearcoatNormalTexture":{"index":0}"#);
    let loaded = load_slice(textured.as_bytes(), Path::new("clearcoat.gltf"), None, None).unwrap();
    assert!(loaded.warnings.iter().any(|w| w.contains("clearcoatNormalTexture") && w.contains("not read")), "{:?}", loaded.warnings);
    // Its factor and roughness textures (R and G, linear).
    let image = png(1, 1, 8, 2, &[vec![51, 102, 0]]);
    let with_textures = document.replace(r#""clearcoatRoughnessFactor":0.25"#, r#""clearcoatRoughnessFactor":0.25,"clearcoatTexture":{"index":0},"clearcoatRoughnessTexture":{"index":0}"#).replacen(
        r#""materials":"#,
        &format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],"materials":"#, base64(&image)),
        1,
    );
    let scene = load_slice(with_textures.as_bytes(), Path::new("clearcoat.gltf"), None, None).unwrap().scene;
    let material = &scene.materials[scene.triangles[0].material as usize];
    let (factor, roughness) = (material.clearcoat_texture.expect("the clearcoat texture"), material.clearcoat_roughness_texture.expect("its roughness texture"));
    assert_eq!((scene.textures[factor as usize].texels[0][0], scene.textures[roughness as usize].texels[0][1]), (0.2, 0.4));
    let message = expect_error("clearcoat.gltf", document.replace("0.75", "1.5"), "clearcoatFactor 1.5 must be a number from 0 to 1");
    assert!(message.contains("(at /materials/0)"), "{message}");
}

#[test]
fn an_image_larger_than_the_memory_left_is_refused_at_its_header() {
    // 16384 x 16384 pixels (2^28, the most an image may have) would need 7.25 GiB of texels;
    // under an address-space limit of 4 GB (`ulimit -v`) the import refuses it by name before
    // decoding, with what it needs and what is left.
    let huge = png(16384, 16384, 8, 2, &[vec![0; 3]]);
    let document = material_document(&format!(r#""images":[{{"uri":"data:image/png;base64,{}"}}],"textures":[{{"source":0}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}]"#, base64(&huge)));
    let dir = TempDir::new("memory");
    let path = dir.write("big-texture.gltf", document);
    let script = format!("ulimit -v 4000000 && exec \"$0\" render \"$1\" --device cpu --width 8 --quiet -o \"$2\"");
    let out = std::process::Command::new("sh")
        .args(["-c", &script, env!("CARGO_BIN_EXE_strata"), path.to_str().unwrap(), dir.0.join("out.exr").to_str().unwrap()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && !stderr.contains("panicked"), "{stderr}");
    assert!(stderr.contains("big-texture.gltf") && stderr.contains("16384x16384 pixels would need 7.2 GiB") && stderr.contains("this process may still take") && stderr.contains("(at /images/0)"), "{stderr}");
}
