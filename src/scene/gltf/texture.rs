//! Images: read (PNG, JPEG) after the checks the `gltf` crate's loader skips, their size checked
//! at the header, decoded to linear texels.

use super::*;

/// A decoded image: its size and its pixels as the decoder gave them.
pub(super) struct DecodedImage {
    pub width: u32,
    pub height: u32,
    pub pixels: image::DynamicImage,
}

/// Reads an image's encoded bytes (from its bufferView, its data URI or its file, each checked
/// first), reads its size from the header, and decodes it only if its texels fit
/// (`MAX_IMAGE_PIXELS`, and the memory the host has left); the refusal names the memory they
/// would need.
pub(super) fn load_image(image: &gltf::Image, document: &gltf::Document, base: &Path, buffers: &[gltf::buffer::Data]) -> Result<DecodedImage> {
    let json = &document.as_json().images[image.index()];
    let mut label = image_element(image);
    let mime_type = json.mime_type.as_ref().map(|m| m.0.as_str());
    let owned;
    let (bytes, named): (&[u8], Option<&str>) = match (&json.buffer_view, &json.uri) {
        (Some(view), _) => {
            if mime_type.is_none() {
                return Err(label.error(format!("{label} is stored in bufferView {} but has no mimeType", view.value())));
            }
            let view = document.views().nth(view.value()).ok_or_else(|| label.problem("no such bufferView"))?;
            let range = view_range(&view, buffers).map_err(|e| e.within(&label))?;
            (&buffers[view.buffer().index()][range], None)
        }
        (None, Some(uri)) => {
            if !uri.starts_with("data:") {
                label = Element::new(format!("{label} ({})", uri_label(uri)), label.pointer.clone());
            }
            owned = match resolve_uri(uri, base).map_err(|e| e.within(&label))? {
                UriSource::Data(data) => data,
                UriSource::File(file) => read_image_file(&file, &label)?,
            };
            let data_type = uri.strip_prefix("data:").and_then(|rest| rest.split_once(';')).map(|(mime, _)| mime);
            (&owned, data_type.or(Some(uri.rsplit('.').next().unwrap_or_default())))
        }
        (None, None) => return Err(label.error(format!("{label} has neither a uri nor a bufferView"))),
    };
    let format = match mime_type.or(named) {
        Some("image/png" | "png") => image::ImageFormat::Png,
        Some("image/jpeg" | "jpg" | "jpeg") => image::ImageFormat::Jpeg,
        _ => match image::guess_format(bytes) {
            Ok(format @ (image::ImageFormat::Png | image::ImageFormat::Jpeg)) => format,
            _ => return Err(label.problem("unsupported image encoding (Strata reads PNG and JPEG, named by mimeType or extension)")),
        },
    };
    decode_image(bytes, format).map_err(|e| e.within(&label))
}

/// Bytes a texel takes on the host: its linear RGBA (16), a third more for its mipmaps, and the
/// decoder's copy (at most 8).
const HOST_BYTES_PER_TEXEL: u64 = 16 + 16 / 3 + 8;

/// Decodes PNG or JPEG bytes after reading the size their header claims.
pub(super) fn decode_image(bytes: &[u8], format: image::ImageFormat) -> Result<DecodedImage> {
    let reader = || image::ImageReader::with_format(std::io::Cursor::new(bytes), format);
    let cannot = |e: image::ImageError| file_error(format!("cannot decode: {e}"));
    let (width, height) = reader().into_dimensions().map_err(cannot)?;
    let texels = width as u64 * height as u64;
    let needed = texels * HOST_BYTES_PER_TEXEL;
    let gib = |bytes: u64| bytes as f64 / (1u64 << 30) as f64;
    if texels > crate::image::MAX_IMAGE_PIXELS as u64 {
        return Err(file_error(format!(
            "its header claims {width}x{height} pixels, whose texels would need {:.0} GiB of memory \
             ({HOST_BYTES_PER_TEXEL} bytes a texel); Strata reads images of up to 2^28 pixels",
            gib(needed)
        )));
    }
    if let Some(available) = crate::host::available().filter(|&a| needed > a) {
        return Err(file_error(format!(
            "its {width}x{height} pixels would need {:.1} GiB of memory ({HOST_BYTES_PER_TEXEL} bytes a texel), \
             more than the {:.1} GiB this process may still take",
            gib(needed),
            gib(available)
        )));
    }
    let mut reader = reader();
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(crate::image::MAX_IMAGE_PIXELS as u64 * 8 + (64 << 20));
    reader.limits(limits);
    let pixels = reader.decode().map_err(cannot)?;
    Ok(DecodedImage { width, height, pixels })
}

/// An image file's bytes: from a regular file only, and at most `MAX_IMAGE_FILE_BYTES`.
fn read_image_file(file: &Path, label: &Element) -> Result<Vec<u8>> {
    let metadata = std::fs::metadata(file).map_err(|e| label.problem(format!("cannot read {}: {e}", file.display())))?;
    if !metadata.is_file() {
        return Err(label.problem(format!("{} is not a regular file (a device, a pipe or a folder)", file.display())));
    }
    if metadata.len() > MAX_IMAGE_FILE_BYTES {
        return Err(label.problem(format!("{} holds {} bytes, more than an image file may ({MAX_IMAGE_FILE_BYTES})", file.display(), metadata.len())));
    }
    std::fs::read(file).map_err(|e| label.problem(format!("cannot read {}: {e}", file.display())))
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
pub(super) fn decode_texels(image: &DecodedImage, srgb: bool) -> Result<Vec<[f32; 4]>> {
    use image::DynamicImage as D;
    let (channels, bytes_per_channel, pixels): (usize, usize, &[u8]) = match &image.pixels {
        D::ImageLuma8(p) => (1, 1, p.as_raw()),
        D::ImageLumaA8(p) => (2, 1, p.as_raw()),
        D::ImageRgb8(p) => (3, 1, p.as_raw()),
        D::ImageRgba8(p) => (4, 1, p.as_raw()),
        D::ImageLuma16(p) => (1, 2, bytemuck::cast_slice(p.as_raw())),
        D::ImageLumaA16(p) => (2, 2, bytemuck::cast_slice(p.as_raw())),
        D::ImageRgb16(p) => (3, 2, bytemuck::cast_slice(p.as_raw())),
        D::ImageRgba16(p) => (4, 2, bytemuck::cast_slice(p.as_raw())),
        D::ImageRgb32F(p) => (3, 4, bytemuck::cast_slice(p.as_raw())),
        D::ImageRgba32F(p) => (4, 4, bytemuck::cast_slice(p.as_raw())),
        other => return Err(file_error(format!("decoded to {:?}, a pixel layout Strata does not read", other.color()))),
    };
    let texel_count = (image.width as usize).checked_mul(image.height as usize);
    let expected = texel_count.and_then(|n| n.checked_mul(channels * bytes_per_channel));
    let Some(texel_count) = texel_count.filter(|&n| n > 0 && expected == Some(pixels.len())) else {
        return Err(file_error(format!(
            "decoded {}x{} {:?} image holds {} bytes, which does not match its size",
            image.width,
            image.height,
            image.pixels.color(),
            pixels.len()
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
    for texel in pixels.chunks_exact(texel_bytes) {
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
