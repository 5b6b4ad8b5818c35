//! The film in tiles: runs of consecutive pixels in row-major order (bands of rows), each small
//! enough for the device to hold. The whole film lives on the host; a pass renders every tile in
//! turn, so the image after any pass is whole (never half rendered), and a pixel's samples, their
//! order and their merges into the film do not depend on which tile holds it: a render in several
//! tiles is the one-tile render, bit for bit.
//!
//! Pixel filters are importance sampled (`shaders/lib/filter.wgsl`): a sample adds to its own
//! pixel only, so a filter's footprint crossing a tile edge needs neither splatting nor a border.

use std::ops::Range;

/// Pixels `first_pixel .. first_pixel + pixel_count` of the image, row-major.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tile {
    pub first_pixel: u32,
    pub pixel_count: u32,
}

impl Tile {
    pub fn end(&self) -> u32 {
        self.first_pixel + self.pixel_count
    }

    pub fn contains(&self, pixel: u32) -> bool {
        (self.first_pixel..self.end()).contains(&pixel)
    }

    /// The tile's pixels as indices into the whole film.
    pub fn range(&self) -> Range<usize> {
        self.first_pixel as usize..self.end() as usize
    }
}

/// `pixel_count` pixels in as few tiles of at most `most_pixels` as there can be, of equal size
/// but for the last (so a pass's batches are alike).
pub fn film_tiles(pixel_count: u32, most_pixels: u32) -> Vec<Tile> {
    let size = pixel_count.div_ceil(pixel_count.div_ceil(most_pixels.max(1)).max(1)).max(1);
    (0..pixel_count).step_by(size as usize).map(|first_pixel| Tile { first_pixel, pixel_count: size.min(pixel_count - first_pixel) }).collect()
}

/// Bytes of the film of `pixel_count` pixels (on the host, where it is in several tiles).
pub fn film_bytes(pixel_count: u64) -> u64 {
    pixel_count * size_of::<crate::device_data::layouts::FilmPixel>() as u64
}
