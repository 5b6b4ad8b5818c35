//! glTF 2.0 import (.gltf with embedded or external resources, and .glb).
//!
//! The `gltf` crate parses and validates the JSON; this module turns the default scene into a
//! [`Scene`]: world-space triangles, Lambertian materials, decoded base colour textures, punctual
//! lights and the camera.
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
//! - its image loader slices a buffer view without a range check and unwraps a missing
//!   `mimeType`, and its URI parser unwraps the UTF-8 decoding of `%`-escapes (`check_image`);
//! - `Camera::projection` unwraps the object its `type` names (cameras are read from the JSON).
//!
//! Materials and textures are converted when a triangle first uses them: `Scene::materials` holds
//! the glTF materials in order of first use (plus one default material where a primitive has
//! none), and an unused material's broken texture does not stop the import.
//!
//! Buffers are read here rather than by `gltf::import`, so that an error names the file that is
//! missing, and a buffer a few bytes short of its `byteLength` is caught (the crate pads every
//! buffer to a multiple of four bytes before it compares the lengths).

use super::animation::{Interpolation, NodeAnimation, Track};
use super::{
    AlphaMode, Camera, IDENTITY_TRANSFORM, LoadedScene, Material, PunctualLight, PunctualLightKind, Scene, SceneError, Shutter,
    Texture, Triangle, TriangleKey, Wrap,
};
use glam::{Affine3A, Mat3A, Mat4, Quat, Vec2, Vec3, Vec3A};
use gltf::accessor::{DataType, Dimensions};
use gltf::json::validation::Checked;
use gltf::mesh::{Mode, Semantic};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Extensions Strata implements; a file that requires any other one is refused.
const SUPPORTED_EXTENSIONS: &[&str] =
    &["KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_specular", "KHR_materials_transmission", "KHR_materials_volume", "KHR_texture_transform"];

/// Triangles are addressed by u32 on the GPU.
const MAX_TRIANGLES: u64 = u32::MAX as u64;

/// A sparse accessor without a bufferView is zeros plus its sparse values: its `count` is not
/// backed by any data, so a hostile file could ask for any amount of memory. Real files never
/// come near this (64 Mi elements).
const MAX_ZERO_FILLED_ELEMENTS: usize = 1 << 26;

/// How many validation errors of the `gltf` crate a message lists before it says "and N more".
const MAX_LISTED_ERRORS: usize = 8;

type Result<T> = std::result::Result<T, String>;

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
    import(bytes, path, camera, shutter).map_err(|message| SceneError::new(path, message))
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
        .ok_or("the file defines no scene: nothing to render")?;
    let animation_count = document.animations().len();
    let (animations, times) = match shutter {
        Some(shutter) if animation_count > 0 => {
            (read_animations(&document, &buffers, &mut warnings)?, (0..=shutter.segments).map(|k| shutter.key_time(k)).collect())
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
        triangles: Vec::new(),
        degenerate_triangles: 0,
        skipped_primitives: 0,
        warnings: &mut warnings,
    };
    for instance in &graph.instances {
        builder.instantiate(instance)?;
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
        return Err(message);
    }

    let mut scene = Scene {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        triangles,
        materials,
        textures,
        lights: graph.lights,
        camera: Camera::framing(Vec3::ZERO, Vec3::ZERO),
        environment: Vec3::ZERO,
    };
    scene.camera = match select_camera(&document, &graph.cameras, camera_name, &mut warnings)? {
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

// ---------------------------------------------------------------------------------------------
// Parsing and validation
// ---------------------------------------------------------------------------------------------

/// Parses the JSON (or the GLB container), refuses unsupported required extensions and runs the
/// `gltf` crate's validation. Returns the document and the GLB binary chunk, if any.
fn parse_document(bytes: &[u8], path: &Path) -> Result<(gltf::Document, Option<Vec<u8>>)> {
    let is_glb = bytes.starts_with(b"glTF");
    if is_glb {
        check_glb_header(bytes)?;
    } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb")) {
        return Err("not a binary glTF file: it does not start with the 'glTF' magic".into());
    }
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| match e {
        gltf::Error::Deserialize(e) => format!("invalid glTF JSON: {e}"),
        gltf::Error::Binary(e) => format!("invalid GLB container: {e}"),
        e => format!("cannot parse the file: {e}"),
    })?;
    let json = document.into_json();
    check_required_extensions(&json)?;
    check_before_validation(&json)?;
    let document = gltf::Document::from_json(json).map_err(|e| match e {
        gltf::Error::Validation(errors) => {
            let mut message = String::from("invalid glTF:");
            for (path, error) in errors.iter().take(MAX_LISTED_ERRORS) {
                let _ = write!(message, " {path}: {error};");
            }
            if errors.len() > MAX_LISTED_ERRORS {
                let _ = write!(message, " and {} more", errors.len() - MAX_LISTED_ERRORS);
            }
            message
        }
        e => format!("invalid glTF: {e}"),
    })?;
    Ok((document, blob))
}

/// `Glb::from_slice` computes `header.length - 12` unchecked (a panic in debug builds).
fn check_glb_header(bytes: &[u8]) -> Result<()> {
    let Some(length) = bytes.get(8..12) else {
        return Err("truncated GLB header (shorter than 12 bytes)".into());
    };
    let length = u32::from_le_bytes([length[0], length[1], length[2], length[3]]) as usize;
    if length < 12 {
        return Err(format!("invalid GLB header: total length {length} is smaller than the header itself"));
    }
    if length > bytes.len() {
        return Err(format!("truncated GLB file: the header says {length} bytes, the file has {}", bytes.len()));
    }
    Ok(())
}

fn check_required_extensions(json: &gltf::json::Root) -> Result<()> {
    let unsupported: Vec<&str> =
        json.extensions_required.iter().map(String::as_str).filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if unsupported.is_empty() {
        return Ok(());
    }
    Err(format!(
        "the file requires the glTF extension{} {}, which Strata does not support (supported: {})",
        if unsupported.len() > 1 { "s" } else { "" },
        unsupported.join(", "),
        SUPPORTED_EXTENSIONS.join(", ")
    ))
}

/// Checks what the `gltf` crate's own validation would index without checking: its primitive
/// hook reads `accessors[POSITION]` before the index has been validated.
fn check_before_validation(json: &gltf::json::Root) -> Result<()> {
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let what = || format!("{} primitive {p}", mesh_label(m, mesh.name.as_deref()));
            match primitive.attributes.get(&Checked::Valid(Semantic::Positions)) {
                None => return Err(format!("{} has no POSITION attribute", what())),
                Some(index) if index.value() >= json.accessors.len() => {
                    return Err(format!(
                        "{}: POSITION refers to accessor {}, but the file has {} accessors",
                        what(),
                        index.value(),
                        json.accessors.len()
                    ));
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

fn warn_about_used_extensions(document: &gltf::Document, warnings: &mut Vec<String>) {
    let ignored: Vec<&str> = document.extensions_used().filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if !ignored.is_empty() {
        warnings.push(format!("ignoring unsupported glTF extensions: {}", ignored.join(", ")));
    }
}

// ---------------------------------------------------------------------------------------------
// Buffers and URIs
// ---------------------------------------------------------------------------------------------

/// Where a URI's bytes come from.
enum UriSource {
    /// A `data:` URI, already decoded.
    Data(Vec<u8>),
    File(PathBuf),
}

/// Resolves a URI the way `gltf::import` does: `data:...;base64,`, `file:`, or a path relative to
/// `base` with `%`-escapes decoded. Other schemes (http, ...) are refused.
fn resolve_uri(uri: &str, base: &Path) -> Result<UriSource> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or("only base64 data URIs are supported")?;
        return decode_base64(data).map(UriSource::Data);
    }
    if uri.contains(':') {
        if let Some(file) = uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
            return Ok(UriSource::File(PathBuf::from(file)));
        }
        return Err(format!("unsupported URI scheme in {uri:?} (Strata reads data: URIs and local files)"));
    }
    let decoded =
        String::from_utf8(percent_decode(uri)).map_err(|_| format!("URI {uri:?} does not decode to UTF-8 text"))?;
    Ok(UriSource::File(base.join(decoded)))
}

/// Lenient percent-decoding, as the `urlencoding` crate that `gltf` uses does it: `%XX` becomes a
/// byte, any other `%` stays as it is.
fn percent_decode(text: &str) -> Vec<u8> {
    let bytes = text.as_bytes();
    let hex = |c: u8| (c as char).to_digit(16).map(|d| d as u8);
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(hi), Some(lo)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push(hi << 4 | lo);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    out
}

/// Standard base64 (RFC 4648 alphabet), padding optional.
fn decode_base64(text: &str) -> Result<Vec<u8>> {
    let digits = text.trim_end_matches('=').as_bytes();
    if text.len() - digits.len() > 2 || digits.len() % 4 == 1 {
        return Err("malformed base64 data (its length is impossible)".into());
    }
    let mut out = Vec::with_capacity(digits.len() / 4 * 3 + 2);
    let (mut acc, mut bits) = (0u32, 0u32);
    for (i, &c) in digits.iter().enumerate() {
        let value = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => {
                return Err(format!("malformed base64 data: byte {c:#04x} at offset {i}"));
            }
        };
        acc = (acc << 6) | value as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Ok(out)
}

/// A short description of a URI for messages (data URIs can be megabytes long).
fn uri_label(uri: &str) -> String {
    if uri.starts_with("data:") { "embedded data URI".into() } else { format!("{uri:?}") }
}

/// Reads every buffer; each ends up exactly `byteLength` bytes long, so that every range check
/// below is a check against the declared length.
fn load_buffers(document: &gltf::Document, base: &Path, mut blob: Option<Vec<u8>>) -> Result<Vec<gltf::buffer::Data>> {
    let mut buffers = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let (label, mut data) = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let label = format!("buffer {} (the GLB binary chunk)", buffer.index());
                let data = blob.take().ok_or_else(|| {
                    format!("buffer {} has no uri and the file has no GLB binary chunk", buffer.index())
                })?;
                (label, data)
            }
            gltf::buffer::Source::Uri(uri) => {
                let label = format!("buffer {} ({})", buffer.index(), uri_label(uri));
                let data = match resolve_uri(uri, base).map_err(|e| format!("{label}: {e}"))? {
                    UriSource::Data(data) => data,
                    UriSource::File(file) => {
                        std::fs::read(&file).map_err(|e| format!("{label}: cannot read {}: {e}", file.display()))?
                    }
                };
                (label, data)
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "{label} is truncated: it holds {} bytes but its byteLength is {}",
                data.len(),
                buffer.length()
            ));
        }
        data.truncate(buffer.length());
        buffers.push(gltf::buffer::Data(data));
    }
    Ok(buffers)
}

/// The byte range of a buffer view, checked against its buffer.
fn view_range(view: &gltf::buffer::View, buffers: &[gltf::buffer::Data]) -> Result<std::ops::Range<usize>> {
    let buffer =
        buffers.get(view.buffer().index()).ok_or_else(|| format!("bufferView {} has no buffer", view.index()))?;
    let end = view.offset().checked_add(view.length());
    match end {
        Some(end) if end <= buffer.len() => Ok(view.offset()..end),
        _ => Err(format!(
            "bufferView {} (bytes {} to {}) reaches past the end of buffer {} ({} bytes)",
            view.index(),
            view.offset(),
            view.offset() as u128 + view.length() as u128,
            view.buffer().index(),
            buffer.len()
        )),
    }
}

/// Checks that `count` elements of `size` bytes, `stride` apart from `offset`, lie inside `view`.
fn check_elements_in_view(
    view: &gltf::buffer::View,
    buffers: &[gltf::buffer::Data],
    offset: usize,
    count: usize,
    size: usize,
) -> Result<()> {
    let range = view_range(view, buffers)?;
    if count == 0 {
        return Err("count is zero".into());
    }
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!("bufferView {} has byteStride {stride}, less than its {size}-byte elements", view.index()));
    }
    let end = (count as u128 - 1) * stride as u128 + size as u128 + offset as u128;
    if end > range.len() as u128 {
        return Err(format!(
            "{count} elements of {size} bytes (stride {stride}, offset {offset}) need {end} bytes, \
             but bufferView {} holds {}",
            view.index(),
            range.len()
        ));
    }
    Ok(())
}

/// Everything the `gltf` crate's accessor reader assumes but does not check: the element type it
/// will read, a count of at least one, and every byte it will touch inside its buffer.
fn check_accessor(
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    role: &str,
    allowed: &[(DataType, Dimensions)],
) -> Result<()> {
    let what = || format!("{role} (accessor {})", accessor.index());
    let ty = (accessor.data_type(), accessor.dimensions());
    if !allowed.contains(&ty) {
        let names: Vec<String> = allowed.iter().map(|(d, n)| format!("{n:?} of {d:?}")).collect();
        return Err(format!(
            "{}: {:?} of {:?} is not allowed here (expected {})",
            what(),
            ty.1,
            ty.0,
            names.join(" or ")
        ));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!("{}: count is zero", what()));
    }
    if count > u32::MAX as usize {
        return Err(format!("{}: {count} elements, more than Strata's limit of {}", what(), u32::MAX));
    }
    let size = accessor.size();
    match accessor.view() {
        Some(view) => check_elements_in_view(&view, buffers, accessor.offset(), count, size)
            .map_err(|e| format!("{}: {e}", what()))?,
        None if count > MAX_ZERO_FILLED_ELEMENTS => {
            return Err(format!(
                "{}: {count} elements without a bufferView (at most {MAX_ZERO_FILLED_ELEMENTS})",
                what()
            ));
        }
        None => {}
    }
    if let Some(sparse) = accessor.sparse() {
        let sparse_count = sparse.count();
        if sparse_count == 0 || sparse_count > count {
            return Err(format!("{}: sparse count {sparse_count} must lie in 1..={count}", what()));
        }
        let indices = sparse.indices();
        check_elements_in_view(&indices.view(), buffers, indices.offset(), sparse_count, indices.index_type().size())
            .map_err(|e| format!("{} sparse indices: {e}", what()))?;
        let values = sparse.values();
        check_elements_in_view(&values.view(), buffers, values.offset(), sparse_count, size)
            .map_err(|e| format!("{} sparse values: {e}", what()))?;
    }
    Ok(())
}

/// Collects what an accessor reader yields, insisting on exactly `count` elements.
fn collect_exact<T, U>(
    iter: Option<impl Iterator<Item = T>>,
    count: usize,
    what: &str,
    f: impl Fn(T) -> U,
) -> Result<Vec<U>> {
    let iter = iter.ok_or_else(|| format!("{what}: the accessor data cannot be read"))?;
    let values: Vec<U> = iter.map(f).collect();
    if values.len() != count {
        return Err(format!("{what}: read {} elements, expected {count}", values.len()));
    }
    Ok(values)
}

// ---------------------------------------------------------------------------------------------
// Node hierarchy
// ---------------------------------------------------------------------------------------------

struct MeshInstance {
    mesh: usize,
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
}

fn mesh_label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("mesh {index} {name:?}"),
        None => format!("mesh {index}"),
    }
}

fn node_label(node: &gltf::Node) -> String {
    match node.name() {
        Some(name) => format!("node {} {name:?}", node.index()),
        None => format!("node {}", node.index()),
    }
}

/// The node's local transform. A matrix must be affine; a quaternion is normalized (glTF asks
/// for unit quaternions, exporters round).
fn local_transform(node: &gltf::Node) -> Result<Affine3A> {
    let matrix = match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            if !m.is_finite() {
                return Err(format!("{} has a non-finite matrix", node_label(node)));
            }
            if (m.row(3) - glam::Vec4::W).abs().max_element() > 1e-5 {
                return Err(format!("{} has a projective matrix (last row {})", node_label(node), m.row(3)));
            }
            m
        }
        gltf::scene::Transform::Decomposed { translation, rotation, scale } => {
            let q = Quat::from_array(rotation);
            let length = q.length();
            if !(length.is_finite() && length > 1e-6) {
                return Err(format!("{} has an invalid rotation quaternion {rotation:?}", node_label(node)));
            }
            let (t, s) = (Vec3::from(translation), Vec3::from(scale));
            if !t.is_finite() || !s.is_finite() {
                return Err(format!("{} has a non-finite translation or scale", node_label(node)));
            }
            Mat4::from_scale_rotation_translation(s, q / length, t)
        }
    };
    Ok(Affine3A::from_mat4(matrix))
}

/// The node's local transform at each of `times` (its rest pose, once, where it has no
/// animation or there are no times).
fn local_transforms(node: &gltf::Node, animation: Option<&NodeAnimation>, times: &[f32]) -> Result<Vec<Affine3A>> {
    let Some(animation) = animation.filter(|_| !times.is_empty()) else {
        return Ok(vec![local_transform(node)?]);
    };
    let gltf::scene::Transform::Decomposed { translation, rotation, scale } = node.transform() else {
        return Err(format!("{} is animated but has a matrix: glTF animates translation, rotation and scale only", node_label(node)));
    };
    local_transform(node)?; // checks the rest pose
    let rotation = Quat::from_array(rotation).normalize();
    let transforms: Vec<Affine3A> =
        times.iter().map(|&t| animation.transform_at(t, translation.into(), rotation, scale.into())).collect();
    if !transforms.iter().all(|m| m.is_finite()) {
        return Err(format!("{}: its animated transform is not finite", node_label(node)));
    }
    Ok(transforms)
}

/// The transforms of a child: the parent's at each key times the child's own (a single entry
/// on either side holds at every key).
fn compose(parent: &[Affine3A], local: &[Affine3A]) -> Vec<Affine3A> {
    let keys = parent.len().max(local.len());
    let at = |m: &[Affine3A], k: usize| m[if m.len() == 1 { 0 } else { k }];
    let world: Vec<Affine3A> = (0..keys).map(|k| at(parent, k) * at(local, k)).collect();
    // A transform that does not change over the shutter is kept once: its instance stays put.
    if world.iter().all(|m| *m == world[0]) { vec![world[0]] } else { world }
}

/// Walks the scene's node trees depth-first, accumulating world transforms (at each key time
/// of the shutter, for what the animations move). The walk is iterative (a deep hierarchy
/// cannot overflow the stack) and visits each node once: glTF requires the hierarchy to be
/// disjoint trees, and a cycle would otherwise never end. Cameras and lights are posed at
/// shutter open; their own motion is not simulated.
fn traverse(
    scene: &gltf::Scene,
    document: &gltf::Document,
    animations: &HashMap<usize, NodeAnimation>,
    times: &[f32],
    warnings: &mut Vec<String>,
) -> Result<SceneGraph> {
    let mut graph = SceneGraph { instances: Vec::new(), cameras: Vec::new(), lights: Vec::new() };
    let mut visited = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, Vec<Affine3A>)> = scene.nodes().map(|n| (n, vec![Affine3A::IDENTITY])).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(format!(
                "{} is reached twice in the node hierarchy (a cycle, or a node with two parents); \
                 glTF requires disjoint trees",
                node_label(&node)
            ));
        }
        let world = compose(&parent, &local_transforms(&node, animations.get(&node.index()), times)?);
        if let Some(mesh) = node.mesh() {
            graph.instances.push(MeshInstance { mesh: mesh.index(), world: world.clone() });
        }
        let moving = world.len() > 1;
        if let Some(camera) = node.camera() {
            if moving {
                warnings.push(format!("{} moves while the shutter is open: camera motion is not simulated (it stays where it is at shutter open)", node_label(&node)));
            }
            graph.cameras.push(CameraInstance { camera: camera.index(), node: node.index(), world: world[0] });
        }
        if let Some(light) = node.light() {
            if moving {
                warnings.push(format!("{} moves while the shutter is open: light motion is not simulated (it stays where it is at shutter open)", node_label(&node)));
            }
            graph.lights.push(convert_light(&light, &node, &world[0])?);
        }
        let first_child = stack.len();
        stack.extend(node.children().map(|child| (child, world.clone())));
        stack[first_child..].reverse();
    }
    Ok(graph)
}

/// The transforms a moving instance is keyed at: every key, or only the first and last where
/// the transform moves linearly (then its vertices do too, and one segment is exact).
fn motion_keys(world: &[Affine3A]) -> Vec<Affine3A> {
    let last = world.len() - 1;
    if last == 0 {
        return world.to_vec();
    }
    let (first, end) = (Mat4::from(world[0]), Mat4::from(world[last]));
    let scale = first.abs().to_cols_array().into_iter().chain(end.abs().to_cols_array()).fold(1.0f32, f32::max);
    let linear = world.iter().enumerate().all(|(k, m)| {
        let s = k as f32 / last as f32;
        let expected = first * (1.0 - s) + end * s;
        (Mat4::from(*m) - expected).abs().to_cols_array().into_iter().all(|d| d <= 1e-6 * scale)
    });
    if linear { vec![world[0], world[last]] } else { world.to_vec() }
}

const ANIMATION_INPUT: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Scalar)];
const ROTATION_TYPES: &[(DataType, Dimensions)] = &[
    (DataType::F32, Dimensions::Vec4),
    (DataType::I8, Dimensions::Vec4),
    (DataType::U8, Dimensions::Vec4),
    (DataType::I16, Dimensions::Vec4),
    (DataType::U16, Dimensions::Vec4),
];

/// The file's node animations, all played together on one timeline (glTF viewers that play
/// every animation at once show the same). Morph target weights are ignored.
fn read_animations(
    document: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    warnings: &mut Vec<String>,
) -> Result<HashMap<usize, NodeAnimation>> {
    let mut animations: HashMap<usize, NodeAnimation> = HashMap::new();
    let mut morphs = 0;
    for animation in document.animations() {
        for channel in animation.channels() {
            let label = format!("animation {} channel {}", animation.index(), channel.index());
            // The gltf crate's validation passes unknown target paths and interpolations, and
            // its accessors unwrap them: they are read from the JSON here.
            let json = &document.as_json().animations[animation.index()];
            let Checked::Valid(property) = json.channels[channel.index()].target.path else {
                return Err(format!("{label}: the target path is not one glTF knows (translation, rotation, scale or weights)"));
            };
            if property == gltf::animation::Property::MorphTargetWeights {
                morphs += 1;
                continue;
            }
            let sampler = channel.sampler();
            let (input, output) = (sampler.input(), sampler.output());
            check_accessor(&input, buffers, &format!("{label} input"), ANIMATION_INPUT)?;
            let output_types = if property == gltf::animation::Property::Rotation { ROTATION_TYPES } else { FLOAT_VEC3 };
            check_accessor(&output, buffers, &format!("{label} output"), output_types)?;
            if output.data_type() != DataType::F32 && !output.normalized() {
                return Err(format!("{label} output: integer rotations must be normalized"));
            }
            let interpolation = match json.samplers.get(sampler.index()).map(|s| s.interpolation) {
                Some(Checked::Valid(gltf::animation::Interpolation::Step)) => Interpolation::Step,
                Some(Checked::Valid(gltf::animation::Interpolation::Linear)) => Interpolation::Linear,
                Some(Checked::Valid(gltf::animation::Interpolation::CubicSpline)) => Interpolation::CubicSpline,
                _ => return Err(format!("{label}: the sampler's interpolation is not one glTF knows (STEP, LINEAR or CUBICSPLINE)")),
            };
            let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
            let reader = channel.reader(|buffer| buffers.get(buffer.index()).map(|data| data.0.as_slice()));
            let times = collect_exact(reader.read_inputs(), input.count(), &format!("{label} input"), |t| t)?;
            if !times.iter().all(|t| t.is_finite()) || !times.windows(2).all(|w| w[0] < w[1]) {
                return Err(format!("{label}: key times must be finite and strictly increasing"));
            }
            if output.count() != per_key * times.len() {
                return Err(format!(
                    "{label}: {} output values for {} keys ({per_key} per key expected)",
                    output.count(),
                    times.len()
                ));
            }
            let what = format!("{label} output");
            let entry = animations.entry(channel.target().node().index()).or_default();
            use gltf::animation::util::ReadOutputs;
            let finite = |ok: bool| if ok { Ok(()) } else { Err(format!("{what}: values must be finite")) };
            match reader.read_outputs() {
                Some(ReadOutputs::Translations(values)) => {
                    let values = collect_exact(Some(values), output.count(), &what, Vec3::from)?;
                    finite(values.iter().all(|v| v.is_finite()))?;
                    entry.translation = Some(Track { times, values, interpolation });
                }
                Some(ReadOutputs::Scales(values)) => {
                    let values = collect_exact(Some(values), output.count(), &what, Vec3::from)?;
                    finite(values.iter().all(|v| v.is_finite()))?;
                    entry.scale = Some(Track { times, values, interpolation });
                }
                Some(ReadOutputs::Rotations(values)) => {
                    let mut values = collect_exact(Some(values.into_f32()), output.count(), &what, Quat::from_array)?;
                    finite(values.iter().all(|q| q.is_finite()))?;
                    // Unit quaternions, as glTF asks (exporters round): slerp between
                    // unnormalized keys turns at the wrong rate. Spline tangents stay as given.
                    for (i, q) in values.iter_mut().enumerate() {
                        if per_key == 1 || i % 3 == 1 {
                            let v = glam::Vec4::from(*q).try_normalize();
                            let v = v.ok_or_else(|| format!("{what}: rotation key {} is a zero quaternion", i / per_key))?;
                            *q = Quat::from_vec4(v);
                        }
                    }
                    entry.rotation = Some(Track { times, values, interpolation });
                }
                _ => return Err(format!("{what}: the accessor data cannot be read")),
            }
        }
    }
    if morphs > 0 {
        warnings.push(format!("{morphs} animation channels of morph target weights are ignored"));
    }
    Ok(animations)
}

fn triangle_count(mode: Mode, elements: usize) -> usize {
    match mode {
        Mode::Triangles => elements / 3,
        Mode::TriangleStrip | Mode::TriangleFan => elements.saturating_sub(2),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => 0,
    }
}

/// Counts the triangles the scene would produce before any of them is built, so that an
/// instancing bomb fails at once instead of exhausting memory.
fn check_triangle_limit(graph: &SceneGraph, document: &gltf::Document) -> Result<()> {
    let mut total: u64 = 0;
    for instance in &graph.instances {
        let Some(mesh) = document.meshes().nth(instance.mesh) else {
            continue;
        };
        for primitive in mesh.primitives() {
            let elements = match primitive.indices() {
                Some(indices) => indices.count(),
                None => primitive.get(&Semantic::Positions).map_or(0, |a| a.count()),
            };
            total = total.saturating_add(triangle_count(primitive.mode(), elements) as u64);
        }
    }
    if total > MAX_TRIANGLES {
        return Err(format!("the scene has {total} triangles, more than Strata's limit of {MAX_TRIANGLES}"));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Lights and cameras
// ---------------------------------------------------------------------------------------------

fn light_label(light: &gltf::khr_lights_punctual::Light) -> String {
    match light.name() {
        Some(name) => format!("light {} {name:?}", light.index()),
        None => format!("light {}", light.index()),
    }
}

/// KHR_lights_punctual: the light sits at the node's origin and points along its local -Z.
///
/// `range` is ignored: Strata's point and spot lights fall off with the physically based inverse
/// square law, and the extension allows a renderer to ignore the range (it exists to let
/// real-time engines cull lights, at the price of a non-physical cut-off).
fn convert_light(
    light: &gltf::khr_lights_punctual::Light,
    node: &gltf::Node,
    world: &Affine3A,
) -> Result<PunctualLight> {
    let what = || format!("{} on {}", light_label(light), node_label(node));
    let color = Vec3::from(light.color());
    let intensity = light.intensity();
    if !color.is_finite() || color.min_element() < 0.0 || !intensity.is_finite() || intensity < 0.0 {
        return Err(format!("{}: colour and intensity must be finite and non-negative", what()));
    }
    let direction = Vec3::from(world.transform_vector3a(-Vec3A::Z))
        .try_normalize()
        .ok_or_else(|| format!("{}: the node's transform is degenerate (no direction)", what()))?;
    let kind = match light.kind() {
        gltf::khr_lights_punctual::Kind::Point => PunctualLightKind::Point,
        gltf::khr_lights_punctual::Kind::Directional => PunctualLightKind::Directional,
        gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } => {
            let valid = inner_cone_angle >= 0.0
                && inner_cone_angle <= outer_cone_angle
                && outer_cone_angle <= std::f32::consts::FRAC_PI_2;
            if !valid {
                return Err(format!(
                    "{}: spot cone angles must satisfy 0 <= inner <= outer <= pi/2 (inner {inner_cone_angle}, \
                     outer {outer_cone_angle})",
                    what()
                ));
            }
            PunctualLightKind::Spot { inner_cone_angle, outer_cone_angle }
        }
    };
    Ok(PunctualLight {
        name: light.name().map_or_else(|| format!("light {}", light.index()), str::to_owned),
        kind,
        position: Vec3::from(world.translation),
        direction,
        intensity: color * intensity,
    })
}

/// Picks the camera: the one whose camera or node name is `name`, else the first perspective
/// camera in traversal order. `None` means the caller should frame the scene.
fn select_camera(
    document: &gltf::Document,
    cameras: &[CameraInstance],
    name: Option<&str>,
    warnings: &mut Vec<String>,
) -> Result<Option<Camera>> {
    let json = document.as_json();
    let camera_name = |c: &CameraInstance| json.cameras[c.camera].name.as_deref();
    let node_name = |c: &CameraInstance| json.nodes[c.node].name.as_deref();
    let is_perspective = |c: &CameraInstance| {
        matches!(json.cameras[c.camera].type_, Checked::Valid(gltf::json::camera::Type::Perspective))
    };

    let chosen = match name {
        Some(name) => {
            let found = cameras.iter().find(|c| camera_name(c) == Some(name) || node_name(c) == Some(name));
            match found {
                Some(c) => c,
                None => {
                    let available: Vec<String> = cameras
                        .iter()
                        .map(|c| match (camera_name(c), node_name(c)) {
                            (Some(cam), Some(node)) => format!("{cam:?} (node {node:?})"),
                            (Some(cam), None) => format!("{cam:?}"),
                            (None, Some(node)) => format!("{node:?} (node name)"),
                            (None, None) => {
                                format!("<unnamed camera {} on node {}>", c.camera, c.node)
                            }
                        })
                        .collect();
                    return Err(if available.is_empty() {
                        format!("no camera named {name:?}: the scene has no cameras")
                    } else {
                        format!("no camera named {name:?}; available: {}", available.join(", "))
                    });
                }
            }
        }
        None => match cameras.iter().find(|c| is_perspective(c)) {
            Some(c) => c,
            None => {
                if !cameras.is_empty() {
                    warnings.push(format!(
                        "the scene has only orthographic cameras ({}), which Strata does not support; \
                         using a camera that frames the scene",
                        cameras.len()
                    ));
                }
                return Ok(None);
            }
        },
    };
    if name.is_none() && cameras.iter().take_while(|c| !std::ptr::eq(*c, chosen)).any(|c| !is_perspective(c)) {
        warnings.push("orthographic cameras are not supported and were skipped".into());
    }
    convert_camera(&json.cameras[chosen.camera], chosen).map(Some)
}

/// A perspective camera looking along the node's local -Z with +Y up; the node's scale (and any
/// shear) is removed so the frame is orthonormal.
fn convert_camera(json: &gltf::json::Camera, instance: &CameraInstance) -> Result<Camera> {
    let label = match &json.name {
        Some(name) => format!("camera {} {name:?}", instance.camera),
        None => format!("camera {}", instance.camera),
    };
    let perspective = match (&json.type_, &json.perspective) {
        (Checked::Valid(gltf::json::camera::Type::Perspective), Some(p)) => p,
        (Checked::Valid(gltf::json::camera::Type::Perspective), None) => {
            return Err(format!("{label} is of type perspective but has no perspective parameters"));
        }
        _ => {
            return Err(format!(
                "{label} is orthographic, which Strata does not support (choose a perspective camera)"
            ));
        }
    };
    let yfov = perspective.yfov;
    if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
        return Err(format!("{label}: yfov {yfov} must lie strictly between 0 and pi"));
    }
    let aspect_ratio = perspective.aspect_ratio;
    if let Some(aspect) = aspect_ratio {
        if !(aspect > 0.0 && aspect.is_finite()) {
            return Err(format!("{label}: aspectRatio {aspect} must be positive"));
        }
    }
    let m = &instance.world;
    let forward = Vec3::from(m.transform_vector3a(-Vec3A::Z)).try_normalize();
    let up = Vec3::from(m.transform_vector3a(Vec3A::Y));
    let frame = forward.and_then(|f| Some((f, f.cross(up).try_normalize()?)));
    let Some((forward, right)) = frame else {
        return Err(format!("{label}: the transform of node {} is degenerate", instance.node));
    };
    Ok(Camera {
        name: json.name.clone().unwrap_or_else(|| format!("camera {}", instance.camera)),
        position: Vec3::from(m.translation),
        forward,
        up: right.cross(forward),
        right,
        yfov,
        aspect_ratio,
    })
}

// ---------------------------------------------------------------------------------------------
// Materials and textures
// ---------------------------------------------------------------------------------------------

/// A primitive read once, in its mesh's local space, and instanced by every node that uses it.
struct PreparedPrimitive {
    label: String,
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
    triangles: Vec<Triangle>,
    degenerate_triangles: usize,
    skipped_primitives: usize,
    warnings: &'a mut Vec<String>,
}

impl Builder<'_> {
    /// The material's id and the coordinate sets its textures read (bits 1 << set).
    fn material(&mut self, material: gltf::Material) -> Result<(u32, u32)> {
        if let Some(&ids) = self.material_ids.get(&material.index()) {
            return Ok(ids);
        }
        let converted = match material.index() {
            None => Material::gltf_default(),
            Some(index) => self.convert_material(&material, index)?,
        };
        let textures = [
            converted.base_color_texture,
            converted.metallic_roughness_texture,
            converted.normal_texture,
            converted.emissive_texture,
            converted.transmission_texture,
        ];
        let uv_sets = textures.iter().flatten().fold(0, |sets, &t| sets | 1 << self.textures[t as usize].uv_set);
        let id = self.materials.len() as u32;
        self.materials.push(converted);
        self.material_ids.insert(material.index(), (id, uv_sets));
        Ok((id, uv_sets))
    }

    fn convert_material(&mut self, material: &gltf::Material, index: usize) -> Result<Material> {
        let label = match material.name() {
            Some(name) => format!("material {index} {name:?}"),
            None => format!("material {index}"),
        };
        let pbr = material.pbr_metallic_roughness();
        let [r, g, b, alpha] = pbr.base_color_factor();
        let base_color = Vec3::new(r, g, b);
        if !base_color.is_finite() {
            return Err(format!("{label}: baseColorFactor is not finite"));
        }
        let clamped = base_color.clamp(Vec3::ZERO, Vec3::ONE);
        if clamped != base_color {
            self.warnings.push(format!("{label}: baseColorFactor {base_color} clamped to [0, 1]"));
        }
        // KHR_materials_emissive_strength scales emissiveFactor (which glTF caps at 1).
        let strength = material.emissive_strength().unwrap_or(1.0);
        let emission = Vec3::from(material.emissive_factor()) * strength;
        if !emission.is_finite() || emission.min_element() < 0.0 {
            return Err(format!("{label}: emissiveFactor times emissiveStrength must be finite and non-negative"));
        }
        let unit = |name: &str, x: f32| {
            if x.is_finite() && (0.0..=1.0).contains(&x) { Ok(x) } else { Err(format!("{label}: {name} {x} must lie in [0, 1]")) }
        };
        let metallic = unit("metallicFactor", pbr.metallic_factor())?;
        let alpha = unit("baseColorFactor alpha", alpha)?;
        let alpha_mode = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => {
                let cutoff = material.alpha_cutoff().unwrap_or(0.5);
                if !(cutoff.is_finite() && cutoff >= 0.0) {
                    return Err(format!("{label}: alphaCutoff {cutoff} must be 0 or more"));
                }
                AlphaMode::Mask { cutoff }
            }
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let roughness = unit("roughnessFactor", pbr.roughness_factor())?;
        // KHR_materials_specular's strength only (its colour and textures are not read).
        // KHR_materials_ior: 1 (no coat reflection) or more; glTF's default is 1.5.
        let ior = material.ior().unwrap_or(1.5);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(format!("{label}: KHR_materials_ior ior {ior} must be 1 or more"));
        }
        let (transmission, transmission_texture) = match material.transmission() {
            Some(t) => (
                unit("KHR_materials_transmission transmissionFactor", t.transmission_factor())?,
                // The share transmitted in R, linear.
                match t.transmission_texture() {
                    Some(info) => Some(self.texture_reference(&info, false, &label)?),
                    None => None,
                },
            ),
            None => (0.0, None),
        };
        // KHR_materials_volume: a thickness makes the surface the boundary of a solid, which
        // refracts and absorbs along the path inside (Beer-Lambert: the attenuation colour is
        // what is left after the attenuation distance).
        let (thin_walled, absorption) = match material.volume() {
            Some(v) if v.thickness_factor() > 0.0 => {
                let distance = v.attenuation_distance();
                if distance.is_nan() || distance <= 0.0 {
                    return Err(format!("{label}: KHR_materials_volume attenuationDistance is {distance}, not positive"));
                }
                let colour = v.attenuation_color();
                let mut absorption = [0.0f32; 3];
                for (a, c) in absorption.iter_mut().zip(colour) {
                    let c = unit("KHR_materials_volume attenuationColor", c)?;
                    // glTF's default distance, infinite, absorbs nothing; a colour of 0 absorbs
                    // everything (the largest finite coefficient).
                    if distance.is_finite() && c < 1.0 {
                        *a = (-(c as f64).ln() / distance as f64).min(f32::MAX as f64) as f32;
                    }
                }
                (false, Vec3::from(absorption))
            }
            _ => (true, Vec3::ZERO),
        };
        let specular = match material.specular() {
            Some(s) => unit("KHR_materials_specular specularFactor", s.specular_factor())?,
            None => 1.0,
        };
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => Some(self.texture_reference(&info, true, &label)?),
            None => None,
        };
        // Metalness in B, roughness in G, linear.
        let metallic_roughness_texture = match pbr.metallic_roughness_texture() {
            Some(info) => Some(self.texture_reference(&info, false, &label)?),
            None => None,
        };
        let (normal_texture, normal_scale) = match material.normal_texture() {
            Some(info) if info.scale().is_finite() => {
                // The gltf crate has no accessor for a normal texture's KHR_texture_transform:
                // read it from the JSON.
                let json = self.document.as_json().materials[index].normal_texture.as_ref();
                let raw = json.and_then(|t| t.extensions.as_ref()).and_then(|e| e.others.get("KHR_texture_transform"));
                let (transform, tex_coord) = match raw {
                    None => (IDENTITY_TRANSFORM, info.tex_coord()),
                    Some(value) => {
                        let t: gltf::json::extensions::texture::TextureTransform = gltf::json::deserialize::from_value(value.clone())
                            .map_err(|e| format!("{label}: normalTexture's KHR_texture_transform: {e}"))?;
                        (uv_transform(t.offset.0, t.rotation.0, t.scale.0, &label)?, t.tex_coord.unwrap_or(info.tex_coord()))
                    }
                };
                (Some(self.texture(&info.texture(), false, transform, tex_coord, &label)?), info.scale())
            }
            Some(info) => return Err(format!("{label}: normalTexture scale {} is not finite", info.scale())),
            None => (None, 1.0),
        };
        // An emissive texture matters only where the factor is not black.
        let emissive_texture = match material.emissive_texture() {
            Some(info) if emission != Vec3::ZERO => Some(self.texture_reference(&info, true, &label)?),
            _ => None,
        };
        Ok(Material {
            name: material.name().map_or_else(|| format!("material {index}"), str::to_owned),
            base_color: clamped,
            base_color_texture,
            metallic,
            metallic_roughness_texture,
            roughness,
            specular,
            ior,
            transmission,
            transmission_texture,
            thin_walled,
            absorption,
            emission,
            emissive_texture,
            normal_texture,
            normal_scale,
            alpha_mode,
            alpha,
            double_sided: material.double_sided(),
        })
    }

    /// A material's texture, with its KHR_texture_transform (offset, rotation and scale as the
    /// extension composes them: scale, then rotate, then offset) and the coordinate set it reads.
    fn texture_reference(&mut self, info: &gltf::texture::Info, srgb: bool, label: &str) -> Result<u32> {
        let (transform, tex_coord) = match info.texture_transform() {
            None => (IDENTITY_TRANSFORM, info.tex_coord()),
            Some(t) => (uv_transform(t.offset(), t.rotation(), t.scale(), label)?, t.tex_coord().unwrap_or(info.tex_coord())),
        };
        self.texture(&info.texture(), srgb, transform, tex_coord, label)
    }

    /// A texture decoded to linear values: from sRGB where it holds colour (base colour), as
    /// stored where it holds data (metallic and roughness).
    fn texture(&mut self, texture: &gltf::Texture, srgb: bool, transform: [[f32; 3]; 2], tex_coord: u32, label: &str) -> Result<u32> {
        // Triangles carry two coordinate sets, TEXCOORD_0 and TEXCOORD_1.
        let uv_set = if tex_coord > 1 {
            self.warnings.push(format!(
                "{label}: texture {} reads TEXCOORD_{tex_coord}; Strata reads two sets, and reads TEXCOORD_0 there",
                texture.index()
            ));
            0
        } else {
            tex_coord
        };
        let key = (texture.index(), srgb, bytemuck::cast::<[[f32; 3]; 2], [u32; 6]>(transform), uv_set);
        if let Some(&id) = self.texture_ids.get(&key) {
            return Ok(id);
        }
        let image = texture.source();
        let data = load_image(&image, self.document, self.base, self.buffers)?;
        let texels = decode_texels(&data, srgb).map_err(|e| format!("image {}: {e}", image.index()))?;
        let sampler = texture.sampler();
        let uri = match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => Some(uri),
            _ => None,
        };
        let name = texture
            .name()
            .or(image.name())
            .or(uri)
            .map_or_else(|| format!("texture {}", texture.index()), str::to_owned);
        let id = self.textures.len() as u32;
        self.textures.push(Texture {
            name,
            width: data.width,
            height: data.height,
            texels,
            wrap_s: convert_wrap(sampler.wrap_s()),
            wrap_t: convert_wrap(sampler.wrap_t()),
            transform,
            uv_set,
        });
        self.texture_ids.insert(key, id);
        Ok(id)
    }
}

/// KHR_texture_transform's matrix: scale, then rotate, then offset, as the extension composes
/// them (its rotation matrix has columns (cos, sin) and (-sin, cos)).
fn uv_transform([ox, oy]: [f32; 2], rotation: f32, [sx, sy]: [f32; 2], label: &str) -> Result<[[f32; 3]; 2]> {
    if ![ox, oy, rotation, sx, sy].iter().all(|x| x.is_finite()) {
        return Err(format!("{label}: KHR_texture_transform values must be finite"));
    }
    let (sin, cos) = rotation.sin_cos();
    Ok([[cos * sx, -sin * sy, ox], [sin * sx, cos * sy, oy]])
}

fn convert_wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    }
}

/// Decodes an image with the `gltf` crate (PNG or JPEG), after checking what its loader would
/// otherwise unwrap or slice unchecked.
fn load_image(
    image: &gltf::Image,
    document: &gltf::Document,
    base: &Path,
    buffers: &[gltf::buffer::Data],
) -> Result<gltf::image::Data> {
    check_image(image, document, base, buffers)?;
    let label = match document.as_json().images[image.index()].uri.as_deref() {
        Some(uri) => format!("image {} ({})", image.index(), uri_label(uri)),
        None => format!("image {}", image.index()),
    };
    gltf::image::Data::from_source(image.source(), Some(base), buffers).map_err(|e| match e {
        gltf::Error::UnsupportedImageEncoding => {
            format!("{label}: unsupported image encoding (Strata reads PNG and JPEG, named by mimeType or extension)")
        }
        e => format!("{label}: cannot decode: {e}"),
    })
}

/// `Image::source` unwraps `mimeType` when the image lives in a buffer view and `uri` otherwise;
/// the loader slices the view without a range check and unwraps the UTF-8 decoding of a relative
/// URI. Checking a file's presence here also gives a message that names it.
fn check_image(
    image: &gltf::Image,
    document: &gltf::Document,
    base: &Path,
    buffers: &[gltf::buffer::Data],
) -> Result<()> {
    let json = &document.as_json().images[image.index()];
    let label = format!("image {}", image.index());
    match (&json.buffer_view, &json.uri) {
        (Some(view), _) => {
            if json.mime_type.is_none() {
                return Err(format!("{label} is stored in bufferView {} but has no mimeType", view.value()));
            }
            let view = document.views().nth(view.value()).ok_or_else(|| format!("{label}: no such bufferView"))?;
            view_range(&view, buffers).map_err(|e| format!("{label}: {e}"))?;
        }
        (None, Some(uri)) if !uri.starts_with("data:") => {
            let label = format!("{label} ({})", uri_label(uri));
            if let UriSource::File(file) = resolve_uri(uri, base).map_err(|e| format!("{label}: {e}"))? {
                std::fs::metadata(&file).map_err(|e| format!("{label}: cannot read {}: {e}", file.display()))?;
            }
        }
        (None, Some(_)) => {}
        (None, None) => return Err(format!("{label} has neither a uri nor a bufferView")),
    }
    Ok(())
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1), exact piecewise form.
fn srgb_to_linear(c: f64) -> f32 {
    (if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }) as f32
}

/// Converts decoded pixels to linear RGBA: colour channels through the sRGB EOTF (glTF base
/// colour textures are sRGB), alpha unchanged. One channel is luminance, two are luminance and
/// alpha (what the image decoder produces for grey PNGs). Float images are taken as linear.
fn decode_texels(image: &gltf::image::Data, srgb: bool) -> Result<Vec<[f32; 4]>> {
    use gltf::image::Format;
    let (channels, bytes_per_channel) = match image.format {
        Format::R8 => (1, 1),
        Format::R8G8 => (2, 1),
        Format::R8G8B8 => (3, 1),
        Format::R8G8B8A8 => (4, 1),
        Format::R16 => (1, 2),
        Format::R16G16 => (2, 2),
        Format::R16G16B16 => (3, 2),
        Format::R16G16B16A16 => (4, 2),
        Format::R32G32B32FLOAT => (3, 4),
        Format::R32G32B32A32FLOAT => (4, 4),
    };
    let texel_count = (image.width as usize).checked_mul(image.height as usize);
    let expected = texel_count.and_then(|n| n.checked_mul(channels * bytes_per_channel));
    let Some(texel_count) = texel_count.filter(|&n| n > 0 && expected == Some(image.pixels.len())) else {
        return Err(format!(
            "decoded {}x{} {:?} image holds {} bytes, which does not match its size",
            image.width,
            image.height,
            image.format,
            image.pixels.len()
        ));
    };
    let lut: Vec<f32> = (0..256).map(|v| srgb_to_linear(v as f64 / 255.0)).collect();
    let is_float = bytes_per_channel == 4;
    // Channel k of a texel: (value in [0, 1] or the float itself, value as an 8-bit LUT index).
    let read = |bytes: &[u8]| -> (f64, Option<u8>) {
        match bytes_per_channel {
            1 => (bytes[0] as f64 / 255.0, Some(bytes[0])),
            // The image crate hands 16-bit and float samples over in native byte order.
            2 => (u16::from_ne_bytes([bytes[0], bytes[1]]) as f64 / 65535.0, None),
            _ => (f32::from_ne_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f64, None),
        }
    };
    let colour = |bytes: &[u8]| -> f32 {
        match read(bytes) {
            (value, _) if !srgb => value as f32,
            (_, Some(byte)) => lut[byte as usize],
            (value, None) if is_float => value as f32,
            (value, None) => srgb_to_linear(value),
        }
    };
    let alpha = |bytes: &[u8]| read(bytes).0 as f32;
    let texel_bytes = channels * bytes_per_channel;
    let mut texels = Vec::with_capacity(texel_count);
    for texel in image.pixels.chunks_exact(texel_bytes) {
        let ch = |k: usize| &texel[k * bytes_per_channel..(k + 1) * bytes_per_channel];
        texels.push(match channels {
            1 => {
                let l = colour(ch(0));
                [l, l, l, 1.0]
            }
            2 => {
                let l = colour(ch(0));
                [l, l, l, alpha(ch(1))]
            }
            3 => [colour(ch(0)), colour(ch(1)), colour(ch(2)), 1.0],
            _ => [colour(ch(0)), colour(ch(1)), colour(ch(2)), alpha(ch(3))],
        });
    }
    Ok(texels)
}

// ---------------------------------------------------------------------------------------------
// Meshes
// ---------------------------------------------------------------------------------------------

fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

const FLOAT_VEC3: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Vec3)];
const FLOAT_VEC4: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Vec4)];
const TEXCOORD_TYPES: &[(DataType, Dimensions)] =
    &[(DataType::F32, Dimensions::Vec2), (DataType::U8, Dimensions::Vec2), (DataType::U16, Dimensions::Vec2)];
const COLOR_TYPES: &[(DataType, Dimensions)] = &[
    (DataType::F32, Dimensions::Vec3),
    (DataType::U8, Dimensions::Vec3),
    (DataType::U16, Dimensions::Vec3),
    (DataType::F32, Dimensions::Vec4),
    (DataType::U8, Dimensions::Vec4),
    (DataType::U16, Dimensions::Vec4),
];
const INDEX_TYPES: &[(DataType, Dimensions)] =
    &[(DataType::U8, Dimensions::Scalar), (DataType::U16, Dimensions::Scalar), (DataType::U32, Dimensions::Scalar)];

impl Builder<'_> {
    /// Adds the world-space triangles of one mesh instance: posed at shutter open, and keyed
    /// through the shutter interval where the instance moves.
    fn instantiate(&mut self, instance: &MeshInstance) -> Result<()> {
        if !self.meshes.contains_key(&instance.mesh) {
            let mesh = self.document.meshes().nth(instance.mesh).ok_or("a node refers to a missing mesh")?;
            let prepared = self.prepare_mesh(&mesh)?;
            self.meshes.insert(instance.mesh, prepared);
        }
        let keys = motion_keys(&instance.world);
        // Normals transform by the inverse transpose. A mirroring transform (negative
        // determinant) turns counter-clockwise triangles clockwise: swapping two vertices keeps
        // the front face in front (the sign at shutter open decides for the whole shutter).
        let normal_matrix = |m: &Affine3A| {
            let linear = m.matrix3;
            if linear.determinant() != 0.0 { linear.inverse().transpose() } else { Mat3A::ZERO }
        };
        let normal_matrices: Vec<Mat3A> = keys.iter().map(normal_matrix).collect();
        let flip = keys[0].matrix3.determinant() < 0.0;
        for primitive in &self.meshes[&instance.mesh] {
            for &[a, b, c] in &primitive.triangles {
                let corners = if flip { [a, c, b] } else { [a, b, c] };
                let mut pose = Vec::with_capacity(keys.len());
                let mut seen_area = false;
                for (world, normal_matrix) in keys.iter().zip(&normal_matrices) {
                    let positions =
                        corners.map(|i| Vec3::from(world.transform_point3a(primitive.positions[i as usize].into())));
                    if !positions.iter().all(|p| p.is_finite()) {
                        return Err(format!("{}: a transformed position is not finite (overflow)", primitive.label));
                    }
                    // A key where the triangle has no area (scaled to nothing) keeps a unit
                    // normal; the triangle is skipped only if it never has an area.
                    let geometric = (positions[1] - positions[0]).cross(positions[2] - positions[0]).try_normalize();
                    seen_area |= geometric.is_some();
                    let geometric = geometric.unwrap_or(Vec3::Z);
                    let normals = corners.map(|i| {
                        primitive
                            .normals
                            .as_ref()
                            .and_then(|n| Vec3::from(*normal_matrix * Vec3A::from(n[i as usize])).try_normalize())
                            .unwrap_or(geometric)
                    });
                    pose.push(TriangleKey { positions, normals });
                }
                if !seen_area {
                    self.degenerate_triangles += 1;
                    continue;
                }
                let [uvs, second_uvs] = primitive.uvs.each_ref().map(|set| set.as_ref().map(|uv| corners.map(|i| uv[i as usize])));
                // Tangents are vectors of the surface: they transform by the matrix itself; a
                // mirroring transform flips the bitangent's sign.
                let tangents = primitive.tangents.as_ref().and_then(|file| {
                    let sign = if flip { -1.0 } else { 1.0 };
                    let one = |i: u32| {
                        let t = file[i as usize];
                        let xyz = Vec3::from(keys[0].transform_vector3a(t.truncate().into())).try_normalize()?;
                        (t.w.is_finite() && t.w != 0.0).then(|| xyz.extend(sign * t.w.signum()))
                    };
                    Some([one(corners[0])?, one(corners[1])?, one(corners[2])?])
                });
                let TriangleKey { positions, normals } = pose[0];
                let motion = if pose.len() > 1 { pose } else { Vec::new() };
                let colors = primitive.colors.as_ref().map(|file| corners.map(|i| file[i as usize]));
                self.triangles.push(Triangle {
                    positions,
                    normals,
                    uvs: uvs.unwrap_or_default(),
                    second_uvs,
                    material: primitive.material,
                    tangents,
                    colors,
                    motion,
                });
            }
        }
        Ok(())
    }

    fn prepare_mesh(&mut self, mesh: &gltf::Mesh) -> Result<Vec<PreparedPrimitive>> {
        let mesh_name = mesh_label(mesh.index(), mesh.name());
        let mut prepared = Vec::new();
        for primitive in mesh.primitives() {
            let label = format!("{mesh_name} primitive {}", primitive.index());
            let mode = primitive.mode();
            if triangle_count(mode, 3) == 0 {
                self.warnings.push(format!("{label}: mode {} is not a surface; skipped", mode_name(mode)));
                self.skipped_primitives += 1;
                continue;
            }
            if primitive.morph_targets().len() > 0 {
                self.warnings.push(format!("{label}: morph targets are ignored (the base shape is used)"));
            }
            let (material, uv_sets) = self.material(primitive.material())?;
            prepared.push(self.prepare_primitive(&primitive, label, mode, material, uv_sets)?);
        }
        Ok(prepared)
    }

    fn prepare_primitive(
        &mut self,
        primitive: &gltf::Primitive,
        label: String,
        mode: Mode,
        material: u32,
        uv_sets: u32,
    ) -> Result<PreparedPrimitive> {
        let buffers = self.buffers;
        let reader = primitive.reader(|buffer| buffers.get(buffer.index()).map(|data| data.0.as_slice()));
        let what = |attribute: &str| format!("{label} {attribute}");

        let position_accessor =
            primitive.get(&Semantic::Positions).ok_or_else(|| format!("{label} has no POSITION"))?;
        check_accessor(&position_accessor, buffers, &what("POSITION"), FLOAT_VEC3)?;
        let vertex_count = position_accessor.count();
        let positions = collect_exact(reader.read_positions(), vertex_count, &what("POSITION"), Vec3::from)?;
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(format!("{label}: vertex {i} has a non-finite position {p}"));
        }

        let normals = match primitive.get(&Semantic::Normals) {
            Some(accessor) => {
                check_accessor(&accessor, buffers, &what("NORMAL"), FLOAT_VEC3)?;
                check_same_count(&accessor, vertex_count, &what("NORMAL"))?;
                let normals = collect_exact(reader.read_normals(), vertex_count, &what("NORMAL"), Vec3::from)?;
                let degenerate = normals.iter().filter(|n| n.try_normalize().is_none()).count();
                if degenerate > 0 {
                    self.warnings.push(format!(
                        "{label}: {degenerate} normals are zero or not finite; those corners use the geometric normal"
                    ));
                }
                Some(normals)
            }
            None => None,
        };

        let tangents = match primitive.get(&Semantic::Tangents) {
            Some(accessor) => {
                check_accessor(&accessor, buffers, &what("TANGENT"), FLOAT_VEC4)?;
                check_same_count(&accessor, vertex_count, &what("TANGENT"))?;
                let tangents = collect_exact(reader.read_tangents(), vertex_count, &what("TANGENT"), glam::Vec4::from)?;
                // Unusable ones (zero, not finite) leave their triangles to the coordinates' frame.
                Some(tangents)
            }
            None => None,
        };
        let colors = match primitive.get(&Semantic::Colors(0)) {
            Some(accessor) => {
                let name = what("COLOR_0");
                check_accessor(&accessor, buffers, &name, COLOR_TYPES)?;
                check_same_count(&accessor, vertex_count, &name)?;
                if accessor.data_type() != DataType::F32 && !accessor.normalized() {
                    return Err(format!("{name}: integer colours must be normalized"));
                }
                let colors =
                    collect_exact(reader.read_colors(0).map(|c| c.into_rgba_f32()), vertex_count, &name, glam::Vec4::from)?;
                if let Some((i, c)) = colors.iter().enumerate().find(|(_, c)| !(c.is_finite() && c.min_element() >= 0.0)) {
                    return Err(format!("{name}: vertex {i} has the colour {c}, not finite and non-negative"));
                }
                Some(colors)
            }
            None => None,
        };
        let mut read_uvs = |set: u32| -> Result<Option<Vec<Vec2>>> {
            if uv_sets & 1 << set == 0 {
                return Ok(None);
            }
            let name = what(&format!("TEXCOORD_{set}"));
            let Some(accessor) = primitive.get(&Semantic::TexCoords(set)) else {
                self.warnings.push(format!(
                    "{label}: its material's textures read TEXCOORD_{set}, which the primitive lacks; those \
                     coordinates are zero"
                ));
                return Ok(None);
            };
            check_accessor(&accessor, buffers, &name, TEXCOORD_TYPES)?;
            check_same_count(&accessor, vertex_count, &name)?;
            if accessor.data_type() != DataType::F32 && !accessor.normalized() {
                return Err(format!("{name}: integer texture coordinates must be normalized"));
            }
            let uvs = collect_exact(reader.read_tex_coords(set).map(|t| t.into_f32()), vertex_count, &name, Vec2::from)?;
            if uvs.iter().any(|uv| !uv.is_finite()) {
                return Err(format!("{name}: texture coordinates are not finite"));
            }
            Ok(Some(uvs))
        };
        let uvs = [read_uvs(0)?, read_uvs(1)?];

        let indices: Vec<u32> = match primitive.indices() {
            Some(accessor) => {
                check_accessor(&accessor, buffers, &what("indices"), INDEX_TYPES)?;
                let indices = collect_exact(
                    reader.read_indices().map(|i| i.into_u32()),
                    accessor.count(),
                    &what("indices"),
                    |i| i,
                )?;
                if let Some((k, i)) = indices.iter().enumerate().find(|(_, i)| **i as usize >= vertex_count) {
                    return Err(format!(
                        "{label}: index {i} (entry {k}) is out of range: the primitive has {vertex_count} vertices"
                    ));
                }
                indices
            }
            // check_accessor bounds vertex_count by u32::MAX.
            None => (0..vertex_count as u32).collect(),
        };

        let triangles: Vec<[u32; 3]> = match mode {
            Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
                .map(|i| {
                    // Every other triangle of a strip is wound the other way round; glTF's
                    // definition keeps them all counter-clockwise.
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i], indices[i + 2], indices[i + 1]]
                    }
                })
                .collect(),
            Mode::TriangleFan => {
                (1..indices.len().saturating_sub(1)).map(|i| [indices[i], indices[i + 1], indices[0]]).collect()
            }
            _ => {
                if !indices.len().is_multiple_of(3) {
                    self.warnings.push(format!(
                        "{label}: {} vertex references are not a multiple of three; the last {} are ignored",
                        indices.len(),
                        indices.len() % 3
                    ));
                }
                indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
            }
        };
        Ok(PreparedPrimitive { label, positions, normals, uvs, tangents, colors, triangles, material })
    }
}

/// glTF requires every attribute of a primitive to have the same count.
fn check_same_count(accessor: &gltf::Accessor, vertex_count: usize, what: &str) -> Result<()> {
    if accessor.count() != vertex_count {
        return Err(format!("{what}: {} elements, but POSITION has {vertex_count}", accessor.count()));
    }
    Ok(())
}
