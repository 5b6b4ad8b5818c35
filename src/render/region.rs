//! What the refining schemes (`whitted`, `kajiya`) cut a pixel's square into, the film pixel an
//! estimate over one becomes, and a picture of them.

use crate::device_data::layouts::{FilmPixel, REGION_UNITS};
use glam::{DVec3, Vec3};

/// A rectangle of a pixel's square, in 1/REGION_UNITS of a pixel from its lower corner.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Region {
    pub pixel: u32,
    pub lo: [u32; 2],
    pub hi: [u32; 2],
}

/// The share of the pixel's area between corners `lo` and `hi` (in 1/REGION_UNITS of a pixel).
pub fn area(lo: [u32; 2], hi: [u32; 2]) -> f64 {
    let units = REGION_UNITS as f64;
    (hi[0] - lo[0]) as f64 * (hi[1] - lo[1]) as f64 / (units * units)
}

/// A film pixel from an estimate of its mean and of that mean's variance (per channel and of
/// the luminance), with the M2 sums that make the statistics layers read that variance.
pub fn pixel_estimate_film(mean: DVec3, variance: DVec3, luminance_variance: f64, samples: u32, dropped: u32) -> FilmPixel {
    let n = samples as f64;
    let scale = n * (n - 1.0).max(0.0);
    FilmPixel {
        mean: mean.as_vec3().to_array(),
        sample_count: samples,
        m2: (variance * scale).as_vec3().to_array(),
        luminance_m2: (luminance_variance * scale) as f32,
        dropped,
        ..Default::default()
    }
}

/// The image enlarged `scale` times (nearest pixel), with each region's outline drawn over it:
/// sRGB bytes, row-major from the top row.
pub fn draw_regions(film: &[FilmPixel], width: u32, height: u32, regions: &[Region], scale: u32) -> Vec<u8> {
    let (w, h) = ((width * scale) as usize, (height * scale) as usize);
    let mut rgb = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            let p = &film[(y / scale as usize) * width as usize + x / scale as usize];
            let value = Vec3::from(p.mean);
            // Darkened a little so the outlines read on white.
            for c in 0..3 {
                rgb[(y * w + x) * 3 + c] = crate::image::srgb_byte(value[c] * 0.8);
            }
        }
    }
    // Outlines mostly over the image: yellow on dark pixels, blue on bright ones.
    let mut mark = |x: usize, y: usize| {
        let at = (y * w + x) * 3;
        let bright = rgb[at..at + 3].iter().map(|&c| c as u32).sum::<u32>() > 3 * 128;
        let line = if bright { [0u32, 60, 220] } else { [255, 200, 0] };
        for c in 0..3 {
            rgb[at + c] = ((3 * rgb[at + c] as u32 + 7 * line[c]) / 10) as u8;
        }
    };
    let to_map = |pixel_corner: u32, units: u32| ((pixel_corner * REGION_UNITS + units) as u64 * scale as u64 / REGION_UNITS as u64) as usize;
    for r in regions {
        let (px, py) = (r.pixel % width, r.pixel / width);
        let (x0, x1) = (to_map(px, r.lo[0]), to_map(px, r.hi[0]).saturating_sub(1).min(w - 1));
        let (y0, y1) = (to_map(py, r.lo[1]), to_map(py, r.hi[1]).saturating_sub(1).min(h - 1));
        // The lower and left edges only: the neighbours' draw the rest, and no line is drawn twice.
        for x in x0..=x1 {
            mark(x, y0);
        }
        for y in y0 + 1..=y1 {
            mark(x0, y);
        }
    }
    rgb
}
