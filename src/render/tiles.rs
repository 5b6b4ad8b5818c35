//! The film in tiles: runs of consecutive pixels in row-major order (bands of rows), each small
//! enough for the device to hold. The whole film lives on the host; a pass renders every tile in
//! turn, so the image after any pass is whole (never half rendered), and a pixel's samples, their
//! order and their merges into the film do not depend on which tile holds it: a render in several
//! tiles is the one-tile render, bit for bit.
//!
//! Pixel filters are importance sampled (`shaders/lib/filter.wgsl`): a sample adds to its own
//! pixel only, so a filter's footprint crossing a tile edge needs neither splatting nor a border.

use crate::gpu::layouts::FilmPixel;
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

/// Host bytes a render takes for each pixel at most: the film twice (80 bytes each: the film
/// and the image written from it, or an unbiased adaptive mode's judged copy of it) and the
/// adaptive decision's per-pixel arrays (ratios 8, the active pixels 4 and their list 8, 1 more).
/// Measured at 3840x2160: 102 bytes a pixel on the CPU, 164 with `--adaptive confidence
/// --unbiased` (README, "Any image size").
pub const HOST_BYTES_PER_PIXEL: u64 = 2 * size_of::<FilmPixel>() as u64 + 21;

/// The memory this process may still take, where the system says: the least of Linux's
/// MemAvailable, what a cgroup v2 memory limit leaves and what the address-space limit (`ulimit
/// -v`) leaves. None where none of them is known.
pub fn host_memory_available() -> Option<u64> {
    let read = |path: &str| std::fs::read_to_string(path).ok();
    let kib = |text: &str, key: &str| -> Option<u64> { Some(text.lines().find_map(|l| l.strip_prefix(key))?.trim().strip_suffix("kB")?.trim().parse::<u64>().ok()? * 1024) };
    let number = |text: String| text.trim().parse::<u64>().ok();
    let mut known = Vec::new();
    known.extend(read("/proc/meminfo").and_then(|m| kib(&m, "MemAvailable:")));
    if let (Some(limit), Some(used)) = (read("/sys/fs/cgroup/memory.max").and_then(number), read("/sys/fs/cgroup/memory.current").and_then(number)) {
        known.push(limit.saturating_sub(used));
    }
    let address_space = read("/proc/self/limits").and_then(|l| l.lines().find_map(|l| l.strip_prefix("Max address space")?.split_whitespace().next()?.parse::<u64>().ok()));
    if let (Some(limit), Some(used)) = (address_space, read("/proc/self/status").and_then(|s| kib(&s, "VmSize:"))) {
        known.push(limit.saturating_sub(used));
    }
    known.into_iter().min()
}
