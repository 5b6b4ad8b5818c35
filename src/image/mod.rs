//! Output: EXR with linear RGB in f32, and a PNG preview (sRGB, clamped). Files are written to a
//! temporary name and renamed, so an interrupted write never leaves half an image behind.

pub mod plot;

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct ImageError {
    pub path: PathBuf,
    pub message: String,
}

/// Linear RGB, row-major from the top-left pixel.
pub struct RgbImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 3]>,
}

impl RgbImage {
    pub fn mean(&self) -> [f64; 3] {
        let mut sum = [0.0f64; 3];
        for p in &self.pixels {
            for c in 0..3 {
                sum[c] += p[c] as f64;
            }
        }
        sum.map(|s| s / self.pixels.len().max(1) as f64)
    }
}

fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes through `write` to a temporary name beside `path` (its folder made if need be), then
/// renames it over `path`: readers never see half a file, and a crash keeps the previous one.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> Result<(), ImageError> {
    let error = |message: String| ImageError { path: path.to_path_buf(), message };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| error(format!("cannot create the folder: {e}")))?;
    }
    let temporary = temporary_path(path);
    write(&temporary).map_err(|e| error(e.to_string()))?;
    // On disk before the rename, so a power cut cannot leave the new name on an empty file.
    std::fs::File::open(&temporary).and_then(|f| f.sync_all()).map_err(|e| error(format!("cannot flush the file to disk: {e}")))?;
    std::fs::rename(&temporary, path).map_err(|e| error(format!("cannot move the finished file into place: {e}")))
}

pub fn write_exr(path: &Path, image: &RgbImage) -> Result<(), ImageError> {
    write_exr_layers(path, image, &[], &[])
}

/// A channel beside R, G and B, one f32 per pixel; a name "layer.X" puts it in a layer, as
/// OpenEXR viewers group channels.
pub struct Channel {
    pub name: String,
    pub values: Vec<f32>,
}

/// The image's R, G and B with `extra` channels in the same part, and `attributes` as text
/// attributes of the header (what made the image: samples per pixel, sample range, ...).
pub fn write_exr_layers(path: &Path, image: &RgbImage, extra: &[Channel], attributes: &[(&str, String)]) -> Result<(), ImageError> {
    use exr::prelude::*;
    write_atomically(path, |temporary| {
        let rgb = ["R", "G", "B"].iter().enumerate().map(|(c, name)| AnyChannel::new(*name, FlatSamples::F32(image.pixels.iter().map(|p| p[c]).collect())));
        let others = extra.iter().map(|e| AnyChannel::new(e.name.as_str(), FlatSamples::F32(e.values.clone())));
        let channels = AnyChannels::sort(rgb.chain(others).collect());
        let mut exr = Image::from_channels((image.width as usize, image.height as usize), channels);
        for (name, value) in attributes {
            exr.layer_data.attributes.other.insert(Text::from(*name), AttributeValue::Text(Text::from(value.as_str())));
        }
        exr.write().to_file(temporary).map_err(std::io::Error::other)
    })
}

/// The most pixels an image that is read (an EXR, a glTF texture) may hold (2^28, the largest
/// film): a header that claims more (a damaged or hostile file) is refused before anything is
/// allocated.
pub const MAX_IMAGE_PIXELS: usize = 1 << 28;

/// Reads the headers alone, and refuses a part larger than `MAX_IMAGE_PIXELS`.
fn check_exr_size(path: &Path) -> Result<(), ImageError> {
    let error = |message: String| ImageError { path: path.to_path_buf(), message };
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| error(e.to_string()))?;
    for header in &meta.headers {
        let (width, height) = (header.layer_size.width(), header.layer_size.height());
        if width.checked_mul(height).is_none_or(|n| n > MAX_IMAGE_PIXELS) {
            return Err(error(format!("its data window is {width}x{height} pixels, more than an image Strata reads may hold (2^28)")));
        }
    }
    Ok(())
}

pub fn read_exr(path: &Path) -> Result<RgbImage, ImageError> {
    use exr::prelude::*;
    check_exr_size(path)?;
    let image = read_first_rgba_layer_from_file(
        path,
        |resolution, _| (resolution.width(), vec![[0.0f32; 3]; resolution.width() * resolution.height()]),
        |(width, pixels), position, (r, g, b, _a): (f32, f32, f32, f32)| {
            pixels[position.y() * *width + position.x()] = [r, g, b];
        },
    )
    .map_err(|e| ImageError { path: path.to_path_buf(), message: e.to_string() })?;
    let size = image.layer_data.size;
    Ok(RgbImage { width: size.width() as u32, height: size.height() as u32, pixels: image.layer_data.channel_data.pixels.1 })
}

/// An EXR's R, G and B with its other channels (as `write_exr_layers` writes them), from its
/// first part.
pub fn read_exr_layers(path: &Path) -> Result<(RgbImage, Vec<Channel>), ImageError> {
    use exr::prelude::*;
    let error = |message: String| ImageError { path: path.to_path_buf(), message };
    check_exr_size(path)?;
    let image = read_all_flat_layers_from_file(path).map_err(|e| error(e.to_string()))?;
    let layer = image.layer_data.first().ok_or_else(|| error("no image in the file".into()))?;
    let (width, height) = (layer.size.width(), layer.size.height());
    let mut channels: Vec<Channel> =
        layer.channel_data.list.iter().map(|c| Channel { name: c.name.to_string(), values: c.sample_data.values_as_f32().collect() }).collect();
    let mut take = |name: &str| {
        let i = channels.iter().position(|c| c.name == name).ok_or_else(|| error(format!("no {name} channel")))?;
        Ok::<_, ImageError>(channels.remove(i).values)
    };
    let (r, g, b) = (take("R")?, take("G")?, take("B")?);
    let pixels = (0..width * height).map(|i| [r[i], g[i], b[i]]).collect();
    Ok((RgbImage { width: width as u32, height: height as u32, pixels }, channels))
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to [0, 1].
pub fn linear_to_srgb(x: f32) -> f32 {
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    if x <= 0.003_130_8 { 12.92 * x } else { 1.055 * x.powf(1.0 / 2.4) - 0.055 }
}

/// A linear value as an 8-bit sRGB code.
pub fn srgb_byte(x: f32) -> u8 {
    (linear_to_srgb(x) * 255.0 + 0.5) as u8
}

/// The PNG preview: linear values clamped to [0, 1] and sRGB-encoded.
pub fn write_png(path: &Path, image: &RgbImage) -> Result<(), ImageError> {
    let bytes: Vec<u8> = image.pixels.iter().flat_map(|p| p.map(srgb_byte)).collect();
    write_png_bytes(path, image.width, image.height, &bytes)
}

/// An 8-bit sRGB RGB PNG from its bytes, row-major from the top-left.
pub fn write_png_bytes(path: &Path, width: u32, height: u32, bytes: &[u8]) -> Result<(), ImageError> {
    write_atomically(path, |temporary| {
        let file = std::fs::File::create(temporary)?;
        let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
        let mut writer = encoder.write_header().map_err(std::io::Error::other)?;
        writer.write_image_data(bytes).map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}
