//! A render's film on disk with what made it (`OUT.strata` beside `OUT.exr`): a checkpoint to
//! resume from (`--checkpoint-every`, `--resume`), or one part of a render split by sample
//! ranges (`--samples-from`, `--samples-to`), for `strata merge`. Every pixel's full running
//! statistics are kept (means, variances, counts, both halves), so a resumed render goes on
//! exactly where it stopped and merged parts hold what one render of their samples would.
//!
//! Format 2: the line `STRATA-PART 2`, a line of the TOML header's length in bytes and the
//! CRC-32 (IEEE) of the header and the film together, in hex, the header, then the film as raw
//! little-endian `FilmPixel`s. Format 1, written before 2026-12-24, had no checksum: it is still
//! read, with a note saying so.

use crate::device_data::layouts::FilmPixel;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

const MAGIC: &str = "STRATA-PART ";
/// The format written; formats 1 (no checksum) and 2 are read.
const FORMAT: u32 = 2;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PartHeader {
    /// The scene's fingerprint and every setting that changes the samples: parts merge, and a
    /// checkpoint resumes, only where these agree.
    pub provenance: String,
    pub width: u32,
    pub height: u32,
    /// The sample indices the film holds: first..end.
    pub first_sample: u32,
    pub end_sample: u32,
    /// Passes rendered (a resumed render continues their schedule).
    pub passes: u32,
}

/// Part `index` of `count` of a render of `spp` samples per pixel: its sample range, so the
/// parts of 0..count are disjoint, contiguous, cover 0..spp, and differ in size by at most one
/// sample (a batch system's task index in, a range out).
pub fn share(index: u32, count: u32, spp: u32) -> [u32; 2] {
    let at = |i: u32| (i as u64 * spp as u64 / count as u64) as u32;
    [at(index), at(index + 1)]
}

/// What a part's samples depend on: the scene's files, the scene constants the kernels read
/// (camera, lens, filter, lights, ...), the sampler, size, spp, depth and seed, and the device
/// (the GPU and the CPU reference agree within rounding, not bit for bit).
pub fn provenance(job: &crate::render::job::Job, settings: &crate::render::RenderSettings, device_name: &str) -> String {
    use crate::render::job::{HASH_START, content_hash};
    let constants = content_hash(bytemuck::bytes_of(&job.data.params), HASH_START);
    format!(
        "scene {:016x} constants {constants:016x} sampler {} {}x{} spp {} max depth {} seed {} roulette {} mipmaps {} device {device_name}",
        job.scene_hash(),
        job.data.choices().sampler.kind.name(),
        settings.width,
        settings.height,
        settings.spp,
        settings.max_depth,
        settings.seed,
        job.data.choices().russian_roulette,
        job.data.choices().mipmaps,
    )
}

#[derive(Clone, Debug)]
pub struct Part {
    pub header: PartHeader,
    pub film: Vec<FilmPixel>,
}

#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct PartError {
    pub path: PathBuf,
    pub message: String,
}

impl Part {
    /// Written atomically (`image::write_atomically`): a crash while writing leaves the previous
    /// file whole.
    pub fn write(&self, path: &Path) -> Result<(), PartError> {
        let header = toml::to_string(&self.header).map_err(|e| PartError { path: path.to_path_buf(), message: e.to_string() })?;
        let film: &[u8] = bytemuck::cast_slice(&self.film);
        let mut crc = crc32fast::Hasher::new();
        crc.update(header.as_bytes());
        crc.update(film);
        let mut bytes = format!("{MAGIC}{FORMAT}\n{} {:08x}\n{header}", header.len(), crc.finalize()).into_bytes();
        bytes.extend_from_slice(film);
        crate::image::write_atomically(path, |temporary| std::fs::write(temporary, &bytes)).map_err(|e| PartError { path: e.path, message: e.message })
    }

    pub fn read(path: &Path) -> Result<Part, PartError> {
        Part::read_noting(path).map(|(part, _)| part)
    }

    /// The part, and a note where its file has no checksum (format 1).
    pub fn read_noting(path: &Path) -> Result<(Part, Option<String>), PartError> {
        let fail = |message: String| PartError { path: path.to_path_buf(), message };
        let bytes = std::fs::read(path).map_err(|e| fail(format!("cannot read: {e}")))?;
        let rest = bytes.strip_prefix(MAGIC.as_bytes()).ok_or_else(|| fail("not a Strata part or checkpoint file (no STRATA-PART line)".into()))?;
        let line = |rest: &[u8]| -> Option<(String, usize)> {
            let newline = rest.iter().position(|&b| b == b'\n')?;
            Some((String::from_utf8(rest[..newline].to_vec()).ok()?, newline + 1))
        };
        let (format, skip) = line(rest).ok_or_else(|| fail("truncated header".into()))?;
        let rest = &rest[skip..];
        let format: u32 = format.parse().map_err(|_| fail(format!("bad format number {format:?}")))?;
        if !(1..=FORMAT).contains(&format) {
            return Err(fail(format!("format {format}, written by a newer Strata: this one reads formats 1 to {FORMAT}")));
        }
        let (sizes, skip) = line(rest).ok_or_else(|| fail("truncated header".into()))?;
        let body = &rest[skip..];
        let (length, crc) = match (format, sizes.split_once(' ')) {
            (1, _) => (sizes.parse::<usize>().ok(), None),
            (_, Some((length, crc))) => (length.parse().ok(), Some(u32::from_str_radix(crc, 16).map_err(|_| fail(format!("bad checksum {crc:?}")))?)),
            (_, None) => (None, None),
        };
        let length = length.ok_or_else(|| fail("bad header length".into()))?;
        if body.len() < length {
            return Err(fail("truncated header".into()));
        }
        let text = std::str::from_utf8(&body[..length]).map_err(|_| fail("the header is not UTF-8".into()))?;
        let header: PartHeader = toml::from_str(text).map_err(|e| fail(format!("bad header: {e}")))?;
        let film_bytes = &body[length..];
        let pixels = header.width as usize * header.height as usize;
        if film_bytes.len() != pixels * size_of::<FilmPixel>() {
            return Err(fail(format!("{} bytes of film for {}x{} pixels of {} bytes: truncated or corrupt", film_bytes.len(), header.width, header.height, size_of::<FilmPixel>())));
        }
        let note = match crc {
            Some(expected) => {
                let found = crc32fast::hash(body);
                if found != expected {
                    return Err(fail(format!("damaged: its checksum is {found:08x}, not the {expected:08x} it was written with (a disk or copy error); render this part again")));
                }
                None
            }
            None => Some(format!("{}: written in format 1, which has no checksum: damage to it cannot be detected", path.display())),
        };
        if header.end_sample < header.first_sample {
            return Err(fail(format!("sample range {}..{} is backwards", header.first_sample, header.end_sample)));
        }
        let film = bytemuck::pod_collect_to_vec(film_bytes);
        Ok((Part { header, film }, note))
    }
}

/// Parts of one render over disjoint sample ranges, merged into the film one render of all
/// their samples would hold (per pixel, Chan et al.'s pairwise merge of means and sums of
/// squares, in order of their ranges); equal to it within f32 rounding (the single render merged
/// its batches in other groupings). Refused: different scenes or settings, overlapping ranges, or
/// a gap between them (the merged part holds one range).
pub fn merge(parts: &[(PathBuf, Part)]) -> Result<Part, PartError> {
    let Some((first_path, first)) = parts.first() else {
        return Err(PartError { path: PathBuf::from("strata merge"), message: "no parts given".into() });
    };
    let mut order: Vec<&(PathBuf, Part)> = parts.iter().collect();
    order.sort_by_key(|(_, p)| p.header.first_sample);
    for (path, part) in &order {
        if part.header.provenance != first.header.provenance || (part.header.width, part.header.height) != (first.header.width, first.header.height) {
            return Err(PartError {
                path: path.clone(),
                message: format!("comes from another scene or other settings than {}:\n  {}\nagainst\n  {}", first_path.display(), part.header.provenance, first.header.provenance),
            });
        }
    }
    for pair in order.windows(2) {
        let (a, b) = (&pair[0].1.header, &pair[1].1.header);
        if b.first_sample < a.end_sample {
            return Err(PartError {
                path: pair[1].0.clone(),
                message: format!("samples {}..{} overlap those of {} ({}..{})", b.first_sample, b.end_sample, pair[0].0.display(), a.first_sample, a.end_sample),
            });
        }
        if b.first_sample > a.end_sample {
            return Err(PartError {
                path: pair[1].0.clone(),
                message: format!("samples {}..{} are missing between {} and this part: merge the parts of one range", a.end_sample, b.first_sample, pair[0].0.display()),
            });
        }
    }
    let mut film = order[0].1.film.clone();
    for (_, part) in &order[1..] {
        for (pixel, other) in film.iter_mut().zip(&part.film) {
            *pixel = crate::cpu::film::film_merge(*pixel, crate::cpu::film::pixel_batch(other), other.dropped);
        }
    }
    let header = PartHeader {
        first_sample: order[0].1.header.first_sample,
        end_sample: order.last().map_or(0, |(_, p)| p.header.end_sample),
        passes: order.iter().map(|(_, p)| p.header.passes).sum(),
        ..first.header.clone()
    };
    Ok(Part { header, film })
}
