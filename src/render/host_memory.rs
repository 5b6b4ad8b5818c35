//! The host's memory a render will take (what the system lets this process take, and what it
//! took, are `crate::host`'s). An image larger than what is left is refused before its film is
//! allocated.

pub use crate::host::{available, peak};

use super::RenderSettings;
use super::adaptive::AdaptiveMode;
use crate::device_data::layouts::FilmPixel;

/// Host bytes a render takes for each pixel at most: the film twice (80 bytes each: the film
/// and the image written from it, or an unbiased adaptive mode's judged copy of it) and the
/// adaptive decision's per-pixel arrays (ratios 8, the active pixels 4 and their list 8, 1 more).
pub const HOST_BYTES_PER_PIXEL: u64 = 2 * size_of::<FilmPixel>() as u64 + 21;
/// The process besides what grows with the image: the driver, its compiled shaders, and on
/// lavapipe the GPU's own buffers (a film tile and its two staging copies, the path slots).
pub const PROCESS_BYTES: u64 = 512 << 20;
/// The refining modes' structures, above a uniform render's: Whitted's squares and its corners
/// (an entry of the hash map of corners each, at the map's peak as it grows), Kajiya's trees and
/// their samples, and the samples a round lists and traces. All of them are measured by
/// `strata bench --only memory`, which prints each mode's peak beside this estimate.
pub const WHITTED_BYTES_PER_PIXEL: u64 = 300;
pub const WHITTED_BYTES_PER_CORNER: u64 = 176;
pub const BYTES_PER_TRACED_SAMPLE: u64 = 48;
pub const KAJIYA_BYTES_PER_PIXEL: u64 = 400;
pub const KAJIYA_BYTES_PER_SAMPLE: u64 = 64;

/// The most host memory a render of `settings` takes, and what it is for. Kajiya's at its cap
/// of samples; Whitted's through its first round (each later round's corners are checked as
/// they come, `whitted_round_bytes`).
pub fn render_bytes(settings: &RenderSettings) -> (u64, String) {
    let pixels = settings.width as u64 * settings.height as u64;
    let a = settings.adaptive;
    let base = PROCESS_BYTES + pixels * HOST_BYTES_PER_PIXEL;
    let film = format!("{HOST_BYTES_PER_PIXEL} bytes a pixel for the film and the image");
    match a.mode {
        AdaptiveMode::Whitted => {
            let corners = (settings.width as u64 + 1) * (settings.height as u64 + 1);
            let bytes = base + pixels * WHITTED_BYTES_PER_PIXEL + whitted_round_bytes(corners, a.min_spp);
            (bytes, format!("{film}, {WHITTED_BYTES_PER_PIXEL} for the whitted mode's squares, and {} for each of its first {corners} corners", whitted_round_bytes(1, a.min_spp)))
        }
        AdaptiveMode::Kajiya => {
            let bytes = base + pixels * (KAJIYA_BYTES_PER_PIXEL + KAJIYA_BYTES_PER_SAMPLE * settings.spp as u64);
            (bytes, format!("{film}, and {KAJIYA_BYTES_PER_PIXEL} for the kajiya mode's trees with {KAJIYA_BYTES_PER_SAMPLE} for each of their up to --spp {} samples", settings.spp))
        }
        _ => (base, film),
    }
}

/// Host bytes a Whitted round of `corners` new corners of `samples_per_corner` paths each adds.
pub fn whitted_round_bytes(corners: u64, samples_per_corner: u32) -> u64 {
    corners * (WHITTED_BYTES_PER_CORNER + BYTES_PER_TRACED_SAMPLE * samples_per_corner as u64)
}
