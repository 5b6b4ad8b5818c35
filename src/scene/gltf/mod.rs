//! glTF 2.0 import (.gltf with embedded or external resources, and .glb).
//!
//! The `gltf` crate parses and validates the JSON; this module turns the default scene into a
//! [`Scene`]: world-space triangles (posed rigidly, by morph targets or by skins, and keyed
//! through a shutter), the glTF materials and their decoded textures, punctual lights and the
//! camera.
//!
//! Malformed files must give a [`SceneError`], never a panic, and the `gltf` crate does not
//! guarantee that on its own. Where it would panic, this module checks first:
//! - its validation indexes `accessors[POSITION]` before checking that index
//!   (`check_before_validation`);
//! - `Glb::from_slice` subtracts 12 from the header's length field without checking it
//!   (`check_glb_header`);
//! - its accessor reader computes `count - 1`, asserts that a strided element holds the type it
//!   reads, `debug_assert`s the component type and hits `unreachable!` on index or texture
//!   coordinate accessors of the wrong type (`check_accessor` runs first, for every accessor
//!   this module reads);
//! - its image loader slices a buffer view without a range check, unwraps a missing `mimeType`
//!   and the UTF-8 decoding of `%`-escapes, and decodes before it looks at the size (images are
//!   read and decoded here, `load_image`);
//! - `Camera::projection` unwraps the object its `type` names (cameras are read from the JSON).
//!
//! Materials and textures are converted when a triangle first uses them: `Scene::materials` holds
//! the glTF materials in order of first use (plus one default material where a primitive has
//! none), and an unused material's broken texture does not stop the import.
//!
//! Buffers and images are read here rather than by `gltf::import`, so that an error names the file that is
//! missing, and a buffer a few bytes short of its `byteLength` is caught (the crate pads every
//! buffer to a multiple of four bytes before it compares the lengths).
//!
//! One file per concept: `parse` (the document and its validation), `resources` (buffers, URIs,
//! accessor checks, the attribute decoder), `graph` (nodes, animation), `lights_cameras`,
//! `material`, `texture` (image reading and decoding), `mesh` (primitives and their instances) and
//! `pose` (morph targets and skins at each time key).

use super::animation::{Interpolation, NodeAnimation, Track};
use super::{
    AlphaMode, Camera, IDENTITY_TRANSFORM, LoadedScene, Material, Projection, PunctualLight, PunctualLightKind, Scene, SceneError, Shutter,
    Texture, Triangle, TriangleKey, Wrap,
};
use glam::{Affine3A, Mat3A, Mat4, Quat, Vec2, Vec3, Vec3A};
use gltf::accessor::{DataType, Dimensions};
use gltf::json::validation::Checked;
use gltf::mesh::{Mode, Semantic};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

mod graph;
mod lights_cameras;
mod material;
mod mesh;
mod parse;
mod pose;
mod resources;
mod texture;
use graph::*;
use lights_cameras::*;
use mesh::*;
use parse::*;
use pose::*;
use resources::*;
use texture::*;

/// Extensions Strata implements; a file that requires any other one is refused.
const SUPPORTED_EXTENSIONS: &[&str] =
    &["KHR_lights_punctual", "KHR_materials_clearcoat", "KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_transmission", "KHR_materials_volume", "KHR_mesh_quantization", "KHR_texture_transform"];

/// The most triangles a scene may hold: the BVH's leaves address their first triangle in 27 bits
/// (`bvh::wide::LEAF_FIRST_BITS`; tests/cpu/bvh.rs holds the two equal).
pub const MAX_TRIANGLES: u64 = 1 << 27;

/// A sparse accessor without a bufferView is zeros plus its sparse values: its `count` is not
/// backed by any data, so a hostile file could ask for any amount of memory. Real files never
/// come near this (64 Mi elements).
const MAX_ZERO_FILLED_ELEMENTS: usize = 1 << 26;

/// How many validation errors of the `gltf` crate a message lists before it says "and N more".
const MAX_LISTED_ERRORS: usize = 8;

type Result<T> = std::result::Result<T, GltfError>;

/// An element of a glTF file: what a reader calls it ("mesh 0 \"Cube\" primitive 1") and its
/// JSON pointer (RFC 6901: "/meshes/0/primitives/1").
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Element {
    pub name: String,
    pub pointer: String,
}

impl Element {
    pub fn new(name: impl Into<String>, pointer: impl Into<String>) -> Element {
        Element { name: name.into(), pointer: pointer.into() }
    }

    /// A part of this element: "POSITION" of a primitive, at ".../attributes/POSITION".
    pub fn child(&self, name: &str, pointer: &str) -> Element {
        Element { name: format!("{} {name}", self.name), pointer: format!("{}/{pointer}", self.pointer) }
    }

    /// The import fails here; `message` says why (naming the element as the reader knows it).
    pub fn error(&self, message: impl Into<String>) -> GltfError {
        GltfError::Element { element: self.clone(), message: message.into() }
    }

    /// The import fails here for `problem`, said after the element's name: "mesh 0: ...".
    pub fn problem(&self, problem: impl std::fmt::Display) -> GltfError {
        self.error(format!("{self}: {problem}"))
    }
}

impl std::fmt::Display for Element {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name)
    }
}

/// Why a glTF file cannot be imported. `SceneError` adds the file's path.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// An element is invalid, or asks for what Strata does not do; the message ends with where
    /// it is in the file's JSON.
    #[error("{message} (at {})", element.pointer)]
    Element { element: Element, message: String },
    /// The file as a whole: its bytes, its JSON, its scene.
    #[error("{0}")]
    File(String),
}

impl GltfError {
    /// The same failure seen from `outer`, which holds what failed: its name leads the message;
    /// the innermost element that failed keeps its place.
    pub fn within(self, outer: &Element) -> GltfError {
        match self {
            GltfError::File(message) => outer.problem(message),
            GltfError::Element { element, message } => GltfError::Element { element, message: format!("{outer}: {message}") },
        }
    }

    /// The JSON pointer of the element the import failed at, where it failed at one.
    pub fn pointer(&self) -> Option<&str> {
        match self {
            GltfError::Element { element, .. } => Some(&element.pointer),
            GltfError::File(_) => None,
        }
    }
}

fn file_error(message: impl Into<String>) -> GltfError {
    GltfError::File(message.into())
}

/// Loads a .gltf or .glb file; external buffers and images are read relative to its folder.
pub fn load_file(
    path: &Path,
    camera: Option<&str>,
    shutter: Option<Shutter>,
) -> std::result::Result<LoadedScene, SceneError> {
    let bytes = std::fs::read(path).map_err(|e| SceneError::new(path, format!("cannot read the file: {e}")))?;
    load_slice(&bytes, path, camera, shutter)
}

/// The files a .gltf file reads besides itself: its buffers' and images' relative URIs (not
/// data: URIs), resolved against its folder. Empty for a .glb or a file that does not parse (the
/// load reports what is wrong with it).
pub fn external_files(path: &Path) -> Vec<PathBuf> {
    let Ok(bytes) = std::fs::read(path) else { return Vec::new() };
    let Ok(gltf) = gltf::Gltf::from_slice_without_validation(&bytes) else { return Vec::new() };
    let json = gltf.document.as_json();
    let folder = path.parent().unwrap_or(Path::new(""));
    let uris = json.buffers.iter().filter_map(|b| b.uri.as_deref()).chain(json.images.iter().filter_map(|i| i.uri.as_deref()));
    uris.filter(|uri| !uri.starts_with("data:") && !uri.contains("://")).map(|uri| folder.join(String::from_utf8_lossy(&percent_decode(uri)).into_owned())).collect()
}

/// Loads a .gltf or .glb held in memory. `path` names the file in messages and its folder is the
/// base for relative URIs. `camera` selects a camera by its name or its node's name. Without a
/// shutter the animations are ignored (the rest pose); with one, the scene is posed at shutter
/// open and what the animations move while it is open is keyed for motion blur.
pub fn load_slice(
    bytes: &[u8],
    path: &Path,
    camera: Option<&str>,
    shutter: Option<Shutter>,
) -> std::result::Result<LoadedScene, SceneError> {
    import(bytes, path, camera, shutter).map_err(|source| SceneError::gltf(path, source))
}

fn import(bytes: &[u8], path: &Path, camera_name: Option<&str>, shutter: Option<Shutter>) -> Result<LoadedScene> {
    let mut warnings = Vec::new();
    let (document, blob) = parse_document(bytes, path)?;
    warn_about_used_extensions(&document, &mut warnings);

    let base = match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let buffers = load_buffers(&document, &base, blob)?;

    let gltf_scene = document
        .default_scene()
        .or_else(|| document.scenes().next())
        .ok_or_else(|| file_error("the file defines no scene: nothing to render"))?;
    let animation_count = document.animations().len();
    let (animations, times) = match shutter {
        Some(shutter) if animation_count > 0 => {
            (read_animations(&document, &buffers)?, (0..=shutter.segments).map(|k| shutter.key_time(k)).collect())
        }
        _ => (HashMap::new(), vec![]),
    };
    let graph = traverse(&gltf_scene, &document, &animations, &times, &mut warnings)?;
    check_triangle_limit(&graph, &document)?;

    let mut builder = Builder {
        document: &document,
        buffers: &buffers,
        base: &base,
        materials: Vec::new(),
        material_ids: HashMap::new(),
        textures: Vec::new(),
        texture_ids: HashMap::new(),
        meshes: HashMap::new(),
        animations: &animations,
        times: &times,
        triangles: Vec::new(),
        degenerate_triangles: 0,
        skipped_primitives: 0,
        warnings: &mut warnings,
    };
    for instance in &graph.instances {
        builder.instantiate(instance, &graph.node_worlds)?;
    }
    let Builder { materials, textures, triangles, degenerate_triangles, skipped_primitives, .. } = builder;

    if degenerate_triangles > 0 {
        warnings.push(format!("{degenerate_triangles} degenerate (zero-area) triangles were skipped"));
    }
    if triangles.is_empty() {
        let mut message = String::from("the scene has no triangles: nothing to render");
        if skipped_primitives > 0 {
            let _ = write!(message, " ({skipped_primitives} point or line primitives were skipped)");
        }
        if degenerate_triangles > 0 {
            let _ = write!(message, " ({degenerate_triangles} triangles have no area in 32-bit floats once placed: too small, too large, or flattened by their transform)");
        }
        if !graph.lights.is_empty() {
            let _ = write!(message, " (it holds {} punctual lights but no surfaces)", graph.lights.len());
        }
        return Err(file_error(message));
    }

    let mut scene = Scene {
        environment_map: None,
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        triangles,
        materials,
        textures,
        lights: graph.lights,
        camera: Camera::framing(Vec3::ZERO, Vec3::ZERO),
        environment: Vec3::ZERO,
    };
    scene.camera = match select_camera(&document, &graph.cameras, camera_name)? {
        Some(camera) => camera,
        None => {
            let (lo, hi) = scene.bounds();
            Camera::framing(lo, hi)
        }
    };
    if !scene.has_lights() {
        scene.environment = Vec3::ONE;
        warnings.push(
            "the scene has no lights (no emissive surface, no punctual light): it is lit by a uniform white \
             environment, as glTF viewers do"
                .into(),
        );
    }
    if animation_count > 0 && shutter.is_none() {
        warnings.push(format!(
            "{animation_count} animations are ignored: the scene is imported in its rest pose (a [shutter] in \
             the settings poses it at shutter open and blurs what moves while the shutter is open)"
        ));
    }
    Ok(LoadedScene { scene, warnings })
}

// What the stages below share: the node walk's findings and the builder of the scene's triangles.

struct MeshInstance {
    mesh: usize,
    node: usize,
    /// The world transform at shutter open, then at each later key while it moves (one entry
    /// for an instance that stays put).
    world: Vec<Affine3A>,
}

struct CameraInstance {
    camera: usize,
    node: usize,
    world: Affine3A,
}

/// What a walk through the scene's node trees finds, in depth-first order.
struct SceneGraph {
    instances: Vec<MeshInstance>,
    cameras: Vec<CameraInstance>,
    lights: Vec<PunctualLight>,
    /// Every visited node's world transform, as `MeshInstance::world` (empty for nodes outside
    /// the scene): where a skin's joints are.
    node_worlds: Vec<Vec<Affine3A>>,
}

/// A primitive read once, in its mesh's local space, and instanced by every node that uses it.
struct PreparedPrimitive {
    label: Element,
    positions: Vec<Vec3>,
    /// The file's normals; entries may be degenerate (zero, NaN), replaced per triangle.
    normals: Option<Vec<Vec3>>,
    /// TEXCOORD_0 and TEXCOORD_1, where the material's textures read them.
    uvs: [Option<Vec<Vec2>>; 2],
    /// The file's TANGENT attribute (xyz, and w the bitangent's sign).
    tangents: Option<Vec<glam::Vec4>>,
    /// The file's COLOR_0 (linear RGBA; alpha 1 where it has three components).
    colors: Option<Vec<glam::Vec4>>,
    triangles: Vec<[u32; 3]>,
    material: u32,
    targets: Vec<MorphTarget>,
    /// Each vertex's joints and weights, where the primitive has JOINTS_0 and WEIGHTS_0.
    influences: Option<Influences>,
}

/// Builds the scene's triangles, converting materials, textures and meshes the first time a
/// triangle uses them (an unused material's broken texture does not stop the import).
struct Builder<'a> {
    document: &'a gltf::Document,
    buffers: &'a [gltf::buffer::Data],
    base: &'a Path,
    materials: Vec<Material>,
    /// glTF material index (`None`: the default material) -> (Scene material, the coordinate
    /// sets its textures read, as bits 1 << set).
    material_ids: HashMap<Option<usize>, (u32, u32)>,
    textures: Vec<Texture>,
    /// (glTF texture index, whether it holds sRGB colour, its transform's bits, its coordinate
    /// set) -> Scene texture.
    texture_ids: HashMap<(usize, bool, [u32; 6], u32), u32>,
    meshes: HashMap<usize, Vec<PreparedPrimitive>>,
    /// The node animations and the shutter's key times (none without a shutter).
    animations: &'a HashMap<usize, NodeAnimation>,
    times: &'a [f32],
    triangles: Vec<Triangle>,
    degenerate_triangles: usize,
    skipped_primitives: usize,
    warnings: &'a mut Vec<String>,
}
