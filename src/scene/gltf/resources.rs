//! Buffers and URIs (data, file and relative), and the accessor checks the `gltf` crate's reader
//! assumes.

use super::*;

/// Where a URI's bytes come from.
pub(super) enum UriSource {
    /// A `data:` URI, already decoded.
    Data(Vec<u8>),
    File(PathBuf),
}

/// Resolves a URI the way `gltf::import` does: `data:...;base64,`, `file:`, or a path relative to
/// `base` with `%`-escapes decoded. Other schemes (http, ...) are refused.
pub(super) fn resolve_uri(uri: &str, base: &Path) -> Result<UriSource> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) = rest.split_once(";base64,").ok_or_else(|| file_error("only base64 data URIs are supported"))?;
        return decode_base64(data).map(UriSource::Data);
    }
    if uri.contains(':') {
        if let Some(file) = uri.strip_prefix("file://").or_else(|| uri.strip_prefix("file:")) {
            return Ok(UriSource::File(PathBuf::from(file)));
        }
        return Err(file_error(format!("unsupported URI scheme in {uri:?} (Strata reads data: URIs and local files)")));
    }
    let decoded =
        String::from_utf8(percent_decode(uri)).map_err(|_| file_error(format!("URI {uri:?} does not decode to UTF-8 text")))?;
    Ok(UriSource::File(base.join(decoded)))
}

/// Lenient percent-decoding, as the `urlencoding` crate that `gltf` uses does it: `%XX` becomes a
/// byte, any other `%` stays as it is.
pub(super) fn percent_decode(text: &str) -> Vec<u8> {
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
pub(super) fn decode_base64(text: &str) -> Result<Vec<u8>> {
    let digits = text.trim_end_matches('=').as_bytes();
    if text.len() - digits.len() > 2 || digits.len() % 4 == 1 {
        return Err(file_error("malformed base64 data (its length is impossible)"));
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
                return Err(file_error(format!("malformed base64 data: byte {c:#04x} at offset {i}")));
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

/// At most `limit` bytes of `file`, which must be a regular file: a device, a pipe or a folder
/// is refused (/dev/zero would be read until memory runs out).
pub(super) fn read_regular_file(file: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    use std::io::Read;
    let metadata = std::fs::metadata(file)?;
    if !metadata.is_file() {
        return Err(std::io::Error::other("not a regular file (a device, a pipe or a folder)"));
    }
    let mut data = Vec::with_capacity(limit.min(metadata.len()) as usize);
    std::fs::File::open(file)?.take(limit).read_to_end(&mut data)?;
    Ok(data)
}

/// A short description of a URI for messages (data URIs can be megabytes long).
pub(super) fn uri_label(uri: &str) -> String {
    if uri.starts_with("data:") { "embedded data URI".into() } else { format!("{uri:?}") }
}

/// Reads every buffer; each ends up exactly `byteLength` bytes long, so that every range check
/// below is a check against the declared length.
pub(super) fn load_buffers(document: &gltf::Document, base: &Path, mut blob: Option<Vec<u8>>) -> Result<Vec<gltf::buffer::Data>> {
    let mut buffers = Vec::with_capacity(document.buffers().len());
    for buffer in document.buffers() {
        let pointer = format!("/buffers/{}", buffer.index());
        let (label, mut data) = match buffer.source() {
            gltf::buffer::Source::Bin => {
                let label = Element::new(format!("buffer {} (the GLB binary chunk)", buffer.index()), pointer);
                let data = blob.take().ok_or_else(|| {
                    label.error(format!("buffer {} has no uri and the file has no GLB binary chunk", buffer.index()))
                })?;
                (label, data)
            }
            gltf::buffer::Source::Uri(uri) => {
                let label = Element::new(format!("buffer {} ({})", buffer.index(), uri_label(uri)), pointer);
                let data = match resolve_uri(uri, base).map_err(|e| e.within(&label))? {
                    UriSource::Data(data) => data,
                    UriSource::File(file) => {
                        read_regular_file(&file, buffer.length() as u64).map_err(|e| label.problem(format!("cannot read {}: {e}", file.display())))?
                    }
                };
                (label, data)
            }
        };
        if data.len() < buffer.length() {
            return Err(label.error(format!(
                "{label} is truncated: it holds {} bytes but its byteLength is {}",
                data.len(),
                buffer.length()
            )));
        }
        data.truncate(buffer.length());
        buffers.push(gltf::buffer::Data(data));
    }
    Ok(buffers)
}

/// The byte range of a buffer view, checked against its buffer.
pub(super) fn view_range(view: &gltf::buffer::View, buffers: &[gltf::buffer::Data]) -> Result<std::ops::Range<usize>> {
    let element = view_element(view);
    let buffer =
        buffers.get(view.buffer().index()).ok_or_else(|| element.error(format!("bufferView {} has no buffer", view.index())))?;
    let end = view.offset().checked_add(view.length());
    match end {
        Some(end) if end <= buffer.len() => Ok(view.offset()..end),
        _ => Err(element.error(format!(
            "bufferView {} (bytes {} to {}) reaches past the end of buffer {} ({} bytes)",
            view.index(),
            view.offset(),
            view.offset() as u128 + view.length() as u128,
            view.buffer().index(),
            buffer.len()
        ))),
    }
}

fn view_element(view: &gltf::buffer::View) -> Element {
    Element::new(format!("bufferView {}", view.index()), format!("/bufferViews/{}", view.index()))
}

/// Checks that `count` elements of `size` bytes, `stride` apart from `offset`, lie inside `view`.
pub(super) fn check_elements_in_view(
    view: &gltf::buffer::View,
    buffers: &[gltf::buffer::Data],
    offset: usize,
    count: usize,
    size: usize,
) -> Result<()> {
    let range = view_range(view, buffers)?;
    if count == 0 {
        return Err(file_error("count is zero"));
    }
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(view_element(view).error(format!("bufferView {} has byteStride {stride}, less than its {size}-byte elements", view.index())));
    }
    let end = (count as u128 - 1) * stride as u128 + size as u128 + offset as u128;
    if end > range.len() as u128 {
        return Err(view_element(view).error(format!(
            "{count} elements of {size} bytes (stride {stride}, offset {offset}) need {end} bytes, \
             but bufferView {} holds {}",
            view.index(),
            range.len()
        )));
    }
    Ok(())
}

/// Everything the `gltf` crate's accessor reader assumes but does not check: the element type it
/// will read, a count of at least one, and every byte it will touch inside its buffer.
pub(super) fn check_accessor(
    accessor: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    role: &Element,
    allowed: &[(DataType, Dimensions)],
) -> Result<()> {
    let what = Element::new(format!("{role} (accessor {})", accessor.index()), format!("/accessors/{}", accessor.index()));
    let ty = (accessor.data_type(), accessor.dimensions());
    if !allowed.contains(&ty) {
        let names: Vec<String> = allowed.iter().map(|(d, n)| format!("{n:?} of {d:?}")).collect();
        return Err(what.problem(format!("{:?} of {:?} is not allowed here (expected {})", ty.1, ty.0, names.join(" or "))));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(what.problem("count is zero"));
    }
    if count > u32::MAX as usize {
        return Err(what.problem(format!("{count} elements, more than Strata's limit of {}", u32::MAX)));
    }
    let size = accessor.size();
    match accessor.view() {
        Some(view) => check_elements_in_view(&view, buffers, accessor.offset(), count, size)
            .map_err(|e| e.within(&what))?,
        None if count > MAX_ZERO_FILLED_ELEMENTS => {
            // Read as f32 vectors of up to four: 16 bytes an element.
            let gib = count as f64 * 16.0 / (1u64 << 30) as f64;
            return Err(what.problem(format!(
                "{count} elements without a bufferView would need {gib:.1} GiB of memory (at most {MAX_ZERO_FILLED_ELEMENTS} elements)"
            )));
        }
        None => {}
    }
    if let Some(sparse) = accessor.sparse() {
        let sparse_count = sparse.count();
        if sparse_count == 0 || sparse_count > count {
            return Err(what.problem(format!("sparse count {sparse_count} must lie in 1..={count}")));
        }
        let indices = sparse.indices();
        check_elements_in_view(&indices.view(), buffers, indices.offset(), sparse_count, indices.index_type().size())
            .map_err(|e| e.within(&what.child("sparse indices", "sparse/indices")))?;
        let values = sparse.values();
        check_elements_in_view(&values.view(), buffers, values.offset(), sparse_count, size)
            .map_err(|e| e.within(&what.child("sparse values", "sparse/values")))?;
    }
    Ok(())
}

/// An accessor's elements as f32 vectors, each component decoded as glTF defines its type (the
/// core's and KHR_mesh_quantization's): floats as they are; normalized integers by the spec's
/// formulas, c / (2^b - 1) unsigned and max(c / (2^(b-1) - 1), -1) signed (correctly rounded
/// in f32); other integers as their values. Sparse accessors are read with their substitutions.
pub(super) fn read_vectors<const N: usize>(accessor: &gltf::Accessor, buffers: &[gltf::buffer::Data], what: &Element) -> Result<Vec<[f32; N]>>
where
    [f32; N]: gltf::accessor::Item,
    [i8; N]: gltf::accessor::Item,
    [u8; N]: gltf::accessor::Item,
    [i16; N]: gltf::accessor::Item,
    [u16; N]: gltf::accessor::Item,
{
    fn decode<T, const N: usize>(accessor: &gltf::Accessor, buffers: &[gltf::buffer::Data], to_f32: fn(T) -> f32) -> Option<Vec<[f32; N]>>
    where
        [T; N]: gltf::accessor::Item,
        T: Copy,
    {
        let data = |buffer: gltf::Buffer| buffers.get(buffer.index()).map(|d| d.0.as_slice());
        Some(gltf::accessor::Iter::<[T; N]>::new(accessor.clone(), data)?.map(|v| v.map(to_f32)).collect())
    }
    let values = match (accessor.data_type(), accessor.normalized()) {
        (DataType::F32, _) => decode::<f32, N>(accessor, buffers, |c| c),
        (DataType::I8, true) => decode::<i8, N>(accessor, buffers, |c| (c as f32 / 127.0).max(-1.0)),
        (DataType::U8, true) => decode::<u8, N>(accessor, buffers, |c| c as f32 / 255.0),
        (DataType::I16, true) => decode::<i16, N>(accessor, buffers, |c| (c as f32 / 32767.0).max(-1.0)),
        (DataType::U16, true) => decode::<u16, N>(accessor, buffers, |c| c as f32 / 65535.0),
        (DataType::I8, false) => decode::<i8, N>(accessor, buffers, |c| c as f32),
        (DataType::U8, false) => decode::<u8, N>(accessor, buffers, |c| c as f32),
        (DataType::I16, false) => decode::<i16, N>(accessor, buffers, |c| c as f32),
        (DataType::U16, false) => decode::<u16, N>(accessor, buffers, |c| c as f32),
        (DataType::U32, _) => return Err(what.problem("32-bit integers are not an attribute type")),
    };
    collect_exact(values.map(Vec::into_iter), accessor.count(), what, |v| v)
}

/// Collects what an accessor reader yields, insisting on exactly `count` elements.
pub(super) fn collect_exact<T, U>(
    iter: Option<impl Iterator<Item = T>>,
    count: usize,
    what: &Element,
    f: impl Fn(T) -> U,
) -> Result<Vec<U>> {
    let iter = iter.ok_or_else(|| what.problem("the accessor data cannot be read"))?;
    let values: Vec<U> = iter.map(f).collect();
    if values.len() != count {
        return Err(what.problem(format!("read {} elements, expected {count}", values.len())));
    }
    Ok(values)
}
