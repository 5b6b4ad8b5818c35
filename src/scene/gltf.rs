//! Minimal interim glTF import (replaced by the full importer).
use super::*;
use glam::{Mat4, Quat};

pub fn load_file(path: &Path, camera: Option<&str>) -> Result<LoadedScene, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::new(path, e.to_string()))?;
    load_slice(&bytes, path, camera)
}

pub fn load_slice(bytes: &[u8], path: &Path, _camera: Option<&str>) -> Result<LoadedScene, SceneError> {
    let (doc, buffers, _images) = ::gltf::import_slice(bytes).map_err(|e| SceneError::new(path, e.to_string()))?;
    let mut materials: Vec<Material> = doc
        .materials()
        .map(|m| {
            let pbr = m.pbr_metallic_roughness();
            let c = pbr.base_color_factor();
            Material {
                name: m.name().unwrap_or("").into(),
                base_color: Vec3::new(c[0], c[1], c[2]),
                base_color_texture: None,
                emission: Vec3::from(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0),
                double_sided: m.double_sided(),
            }
        })
        .collect();
    let default_material = materials.len() as u32;
    materials.push(Material::default());
    let mut triangles = Vec::new();
    let mut cam = None;
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| SceneError::new(path, "no scene"))?;
    let mut stack: Vec<(::gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let (Some(c), None) = (node.camera(), &cam) {
            if let ::gltf::camera::Projection::Perspective(p) = c.projection() {
                let (_, rotation, translation): (Vec3, Quat, Vec3) = world.to_scale_rotation_translation();
                cam = Some(Camera {
                    name: c.name().unwrap_or("").into(),
                    position: translation,
                    forward: rotation * -Vec3::Z,
                    up: rotation * Vec3::Y,
                    right: rotation * Vec3::X,
                    yfov: p.yfov(),
                    aspect_ratio: p.aspect_ratio(),
                });
            }
        }
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let reader = prim.reader(|b| Some(&buffers[b.index()]));
                let positions: Vec<Vec3> = reader.read_positions().unwrap().map(|p| world.transform_point3(Vec3::from(p))).collect();
                let indices: Vec<u32> = match reader.read_indices() {
                    Some(i) => i.into_u32().collect(),
                    None => (0..positions.len() as u32).collect(),
                };
                let material = prim.material().index().map_or(default_material, |i| i as u32);
                for t in indices.chunks_exact(3) {
                    let p = [positions[t[0] as usize], positions[t[1] as usize], positions[t[2] as usize]];
                    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
                    triangles.push(Triangle { positions: p, normals: [n; 3], uvs: [Vec2::ZERO; 3], material });
                }
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    let mut scene = Scene {
        name: path.file_stem().unwrap_or_default().to_string_lossy().into(),
        triangles,
        materials,
        textures: Vec::new(),
        lights: Vec::new(),
        camera: Camera::framing(Vec3::ZERO, Vec3::ZERO),
        environment: Vec3::ZERO,
    };
    let (lo, hi) = scene.bounds();
    scene.camera = cam.unwrap_or_else(|| Camera::framing(lo, hi));
    let mut warnings = Vec::new();
    if !scene.has_lights() {
        scene.environment = Vec3::ONE;
        warnings.push("no lights: uniform white environment".into());
    }
    Ok(LoadedScene { scene, warnings })
}
