//! Parsing and validation: the JSON or GLB container, required extensions, and what the `gltf`
//! crate's own validation would index unchecked.

use super::*;

/// Parses the JSON (or the GLB container), refuses unsupported required extensions and runs the
/// `gltf` crate's validation. Returns the document and the GLB binary chunk, if any.
pub(super) fn parse_document(bytes: &[u8], path: &Path) -> Result<(gltf::Document, Option<Vec<u8>>)> {
    let is_glb = bytes.starts_with(b"glTF");
    if is_glb {
        check_glb_header(bytes)?;
    } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb")) {
        return Err(file_error("not a binary glTF file: it does not start with the 'glTF' magic"));
    }
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| match e {
        gltf::Error::Deserialize(e) => file_error(format!("invalid glTF JSON: {e}")),
        gltf::Error::Binary(e) => file_error(format!("invalid GLB container: {e}")),
        e => file_error(format!("cannot parse the file: {e}")),
    })?;
    let mut json = document.into_json();
    check_required_extensions(&json)?;
    // The crate's validation refuses required extensions it does not know, though Strata reads
    // them itself (KHR_mesh_quantization); they stay listed in extensionsUsed.
    json.extensions_required.retain(|e| gltf::json::extensions::ENABLED_EXTENSIONS.contains(&e.as_str()));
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
            file_error(message)
        }
        e => file_error(format!("invalid glTF: {e}")),
    })?;
    Ok((document, blob))
}

/// `Glb::from_slice` computes `header.length - 12` unchecked (a panic in debug builds).
pub(super) fn check_glb_header(bytes: &[u8]) -> Result<()> {
    let Some(length) = bytes.get(8..12) else {
        return Err(file_error("truncated GLB header (shorter than 12 bytes)"));
    };
    let length = u32::from_le_bytes([length[0], length[1], length[2], length[3]]) as usize;
    if length < 12 {
        return Err(file_error(format!("invalid GLB header: total length {length} is smaller than the header itself")));
    }
    if length > bytes.len() {
        return Err(file_error(format!("truncated GLB file: the header says {length} bytes, the file has {}", bytes.len())));
    }
    Ok(())
}

pub(super) fn check_required_extensions(json: &gltf::json::Root) -> Result<()> {
    let unsupported: Vec<&str> =
        json.extensions_required.iter().map(String::as_str).filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if unsupported.is_empty() {
        return Ok(());
    }
    // No maintained pure-Rust decoder of meshoptimizer's codec exists; gltfpack writes the same
    // file uncompressed (it compresses only when asked to with -c or -cc).
    if unsupported.contains(&"EXT_meshopt_compression") {
        return Err(file_error(
            "the file is compressed with EXT_meshopt_compression, which Strata does not decode; \
             write an uncompressed copy with `gltfpack -i FILE -o COPY.glb` (without -c or -cc: its \
             quantization, KHR_mesh_quantization, Strata reads)",
        ));
    }
    Err(file_error(format!(
        "the file requires the glTF extension{} {}, which Strata does not support (supported: {})",
        if unsupported.len() > 1 { "s" } else { "" },
        unsupported.join(", "),
        SUPPORTED_EXTENSIONS.join(", ")
    )))
}

/// Checks what the `gltf` crate's own validation would index without checking: its primitive
/// hook reads `accessors[POSITION]` before the index has been validated.
pub(super) fn check_before_validation(json: &gltf::json::Root) -> Result<()> {
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let what = primitive_element(m, mesh.name.as_deref(), p);
            match primitive.attributes.get(&Checked::Valid(Semantic::Positions)) {
                None => return Err(what.error(format!("{what} has no POSITION attribute"))),
                Some(index) if index.value() >= json.accessors.len() => {
                    return Err(what.problem(format!(
                        "POSITION refers to accessor {}, but the file has {} accessors",
                        index.value(),
                        json.accessors.len()
                    )));
                }
                Some(_) => {}
            }
        }
    }
    Ok(())
}

pub(super) fn warn_about_used_extensions(document: &gltf::Document, warnings: &mut Vec<String>) {
    let ignored: Vec<&str> = document.extensions_used().filter(|e| !SUPPORTED_EXTENSIONS.contains(e)).collect();
    if !ignored.is_empty() {
        warnings.push(format!("ignoring unsupported glTF extensions: {}", ignored.join(", ")));
    }
}
