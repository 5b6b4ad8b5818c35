//! Images: decoded (PNG, JPEG) after the checks the `gltf` crate's loader skips, to linear texels.

use super::*;

/// Decodes an image with the `gltf` crate (PNG or JPEG), after checking what its loader would
/// otherwise unwrap or slice unchecked.
pub(super) fn load_image(
    image: &gltf::Image,
    document: &gltf::Document,
    base: &Path,
    buffers: &[gltf::buffer::Data],
) -> Result<gltf::image::Data> {
    check_image(image, document, base, buffers)?;
    let label = match document.as_json().images[image.index()].uri.as_deref() {
        Some(uri) => Element::new(format!("image {} ({})", image.index(), uri_label(uri)), format!("/images/{}", image.index())),
        None => image_element(image),
    };
    gltf::image::Data::from_source(image.source(), Some(base), buffers).map_err(|e| match e {
        gltf::Error::UnsupportedImageEncoding => {
            label.problem("unsupported image encoding (Strata reads PNG and JPEG, named by mimeType or extension)")
        }
        e => label.problem(format!("cannot decode: {e}")),
    })
}

/// `Image::source` unwraps `mimeType` when the image lives in a buffer view and `uri` otherwise;
/// the loader slices the view without a range check and unwraps the UTF-8 decoding of a relative
/// URI. Checking a file's presence here also gives a message that names it.
pub(super) fn check_image(
    image: &gltf::Image,
    document: &gltf::Document,
    base: &Path,
    buffers: &[gltf::buffer::Data],
) -> Result<()> {
    let json = &document.as_json().images[image.index()];
    let label = image_element(image);
    match (&json.buffer_view, &json.uri) {
        (Some(view), _) => {
            if json.mime_type.is_none() {
                return Err(label.error(format!("{label} is stored in bufferView {} but has no mimeType", view.value())));
            }
            let view = document.views().nth(view.value()).ok_or_else(|| label.problem("no such bufferView"))?;
            view_range(&view, buffers).map_err(|e| e.within(&label))?;
        }
        (None, Some(uri)) if !uri.starts_with("data:") => {
            let label = Element::new(format!("{label} ({})", uri_label(uri)), label.pointer.clone());
            if let UriSource::File(file) = resolve_uri(uri, base).map_err(|e| e.within(&label))? {
                let metadata = std::fs::metadata(&file).map_err(|e| label.problem(format!("cannot read {}: {e}", file.display())))?;
                if !metadata.is_file() {
                    return Err(label.problem(format!("{} is not a regular file (a device, a pipe or a folder)", file.display())));
                }
                if metadata.len() > MAX_IMAGE_FILE_BYTES {
                    return Err(label.problem(format!("{} holds {} bytes, more than an image file may ({MAX_IMAGE_FILE_BYTES})", file.display(), metadata.len())));
                }
            }
        }
        (None, Some(_)) => {}
        (None, None) => return Err(label.error(format!("{label} has neither a uri nor a bufferView"))),
    }
    Ok(())
}

/// The largest image file read (512 MiB): far above any texture a renderer needs, well below what
/// would exhaust memory once decoded.
const MAX_IMAGE_FILE_BYTES: u64 = 512 << 20;

pub(super) fn image_element(image: &gltf::Image) -> Element {
    Element::new(format!("image {}", image.index()), format!("/images/{}", image.index()))
}

/// The sRGB electro-optical transfer function (IEC 61966-2-1), exact piecewise form.
pub(super) fn srgb_to_linear(c: f64) -> f32 {
    (if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }) as f32
}

/// Converts decoded pixels to linear RGBA: colour channels through the sRGB EOTF (glTF base
/// colour textures are sRGB), alpha unchanged. One channel is luminance, two are luminance and
/// alpha (what the image decoder produces for grey PNGs). Float images are taken as linear.
pub(super) fn decode_texels(image: &gltf::image::Data, srgb: bool) -> Result<Vec<[f32; 4]>> {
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
        return Err(file_error(format!(
            "decoded {}x{} {:?} image holds {} bytes, which does not match its size",
            image.width,
            image.height,
            image.format,
            image.pixels.len()
        )));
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
