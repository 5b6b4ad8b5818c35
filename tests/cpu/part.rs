//! Checkpoints and parts: a render stopped, written, read back and resumed is the uninterrupted
//! render bit for bit; parts over disjoint sample ranges merge into the single render of the
//! whole range within f32 rounding; parts that do not belong together are refused.

use strata::render::settings::{FilmSettings, Settings};
use std::path::PathBuf;
use strata::device_data::layouts::FilmPixel;
use strata::render::job::Job;
use strata::render::part::{Part, merge};
use strata::render::{Device, RenderSettings, Renderer};

pub fn job() -> Job {
    Job::prepare(None, &Settings { film: FilmSettings { width: Some(24), height: Some(16), spp: Some(24), sampler: Some(strata::device_data::sampler_data::SamplerKind::Stratified), ..Default::default() }, ..Default::default() }).unwrap()
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("strata-part-{name}-{}.strata", std::process::id()))
}

/// Renders `settings` to the end, from `checkpoint` where given.
fn finish(job: &Job, settings: &RenderSettings, checkpoint: Option<&Part>) -> Vec<FilmPixel> {
    let mut renderer = Renderer::new(&job.data, settings, Device::Cpu, None).unwrap();
    if let Some(part) = checkpoint {
        renderer.resume(part).unwrap();
    }
    while renderer.pass().unwrap() {}
    renderer.finish().unwrap().film
}

#[test]
fn a_resumed_render_is_the_uninterrupted_render_bit_for_bit() {
    crate::common::part::check_resume(&job(), Device::Cpu, None);
}

#[test]
fn parts_over_disjoint_ranges_merge_into_the_whole_within_f32_rounding() {
    let job = job();
    let whole = finish(&job, &job.settings, None);
    let part = |first: u32, end: u32, seed: u32| {
        let settings = RenderSettings { range: Some([first, end]), seed, ..job.settings.clone() };
        let film = finish(&job, &settings, None);
        let header = strata::render::part::PartHeader { provenance: format!("seed {seed}"), width: settings.width, height: settings.height, first_sample: first, end_sample: end, passes: 1 };
        (temp(&format!("{first}-{end}-{seed}")), Part { header, film })
    };
    let seed = job.settings.seed;
    // Out of order on purpose: merge sorts by range.
    let parts = vec![part(10, 24, seed), part(0, 4, seed), part(4, 10, seed)];
    let merged = merge(&parts).unwrap();
    assert_eq!((merged.header.first_sample, merged.header.end_sample), (0, 24));
    let mut worst = 0.0f32;
    for (m, w) in merged.film.iter().zip(&whole) {
        assert_eq!((m.sample_count, m.even_count, m.dropped), (w.sample_count, w.even_count, w.dropped));
        for c in 0..3 {
            // Within rounding: a few ulps of the pixel's scale (its mean, or its spread) per merge.
            let scale = w.mean[c].abs().max((w.m2[c] / w.sample_count as f32).sqrt()).max(f32::MIN_POSITIVE);
            worst = worst.max((m.mean[c] - w.mean[c]).abs() / scale).max((m.even_mean[c] - w.even_mean[c]).abs() / scale);
            let m2_scale = w.m2[c].abs().max(f32::MIN_POSITIVE);
            worst = worst.max((m.m2[c] - w.m2[c]).abs() / m2_scale / w.sample_count as f32);
        }
    }
    eprintln!("worst relative difference: {worst:e} ({:.0} ulps)", worst / f32::EPSILON);
    assert!(worst < 16.0 * f32::EPSILON, "the merged film departs from the single render by {worst:e}");
    // Overlapping, gapped, or of another seed: refused, naming the part.
    let overlapping = vec![part(0, 12, seed), part(10, 24, seed)];
    assert!(merge(&overlapping).unwrap_err().to_string().contains("overlap"));
    let gapped = vec![part(0, 4, seed), part(10, 24, seed)];
    assert!(merge(&gapped).unwrap_err().to_string().contains("missing"));
    let mixed = vec![part(0, 10, seed), part(10, 24, seed + 1)];
    let error = merge(&mixed).unwrap_err();
    assert!(error.to_string().contains("another scene or other settings") && error.path == mixed[1].0, "{error}");
}

#[test]
fn a_damaged_part_file_is_an_error_naming_it() {
    let job = job();
    let mut renderer = Renderer::new(&job.data, &job.settings, Device::Cpu, None).unwrap();
    renderer.pass().unwrap();
    let path = temp("damaged");
    renderer.part("p").unwrap().write(&path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() - 5]).unwrap();
    let error = Part::read(&path).unwrap_err().to_string();
    assert!(error.contains(path.to_str().unwrap()) && error.contains("truncated"), "{error}");
    std::fs::write(&path, b"not a part").unwrap();
    assert!(Part::read(&path).unwrap_err().to_string().contains("not a Strata part"));
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_part_with_flipped_bytes_is_refused_by_its_checksum() {
    // 50 bytes of the film flipped (a bad disk, a bad copy): the sizes are right, so only the
    // checksum can tell. One flipped byte of the header too.
    let job = job();
    let mut renderer = Renderer::new(&job.data, &job.settings, Device::Cpu, None).unwrap();
    renderer.pass().unwrap();
    let path = temp("flipped");
    renderer.part("p").unwrap().write(&path).unwrap();
    let good = std::fs::read(&path).unwrap();
    assert!(good.starts_with(b"STRATA-PART 2\n"));
    let mut film_flipped = good.clone();
    let n = film_flipped.len();
    for b in &mut film_flipped[n - 200..n - 150] {
        *b ^= 0x5a;
    }
    let header_start = good.iter().enumerate().filter(|(_, b)| **b == b'\n').nth(1).unwrap().0 + 1;
    let mut header_flipped = good.clone();
    header_flipped[header_start + 3] ^= 0x01;
    for bad in [film_flipped, header_flipped] {
        std::fs::write(&path, &bad).unwrap();
        let error = Part::read(&path).unwrap_err().to_string();
        assert!(error.contains(path.to_str().unwrap()) && (error.contains("damaged") || error.contains("bad header")), "{error}");
    }
    // A format this Strata does not know is refused by its number.
    let mut newer = good.clone();
    newer[12] = b'3';
    std::fs::write(&path, &newer).unwrap();
    let error = Part::read(&path).unwrap_err().to_string();
    assert!(error.contains("format 3") && error.contains("newer"), "{error}");
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_part_of_format_one_is_read_with_a_note_that_it_has_no_checksum() {
    // Format 1 (before 2026-12-24): the magic line, the header's length, the header, the film.
    let job = job();
    let mut renderer = Renderer::new(&job.data, &job.settings, Device::Cpu, None).unwrap();
    renderer.pass().unwrap();
    let part = renderer.part("p").unwrap();
    let header = toml::to_string(&part.header).unwrap();
    let mut bytes = format!("STRATA-PART 1\n{}\n{header}", header.len()).into_bytes();
    bytes.extend_from_slice(bytemuck::cast_slice(&part.film));
    let path = temp("format-one");
    std::fs::write(&path, &bytes).unwrap();
    let (read, note) = Part::read_noting(&path).unwrap();
    assert_eq!(read.header, part.header);
    assert_eq!(bytemuck::cast_slice::<_, u8>(&read.film), bytemuck::cast_slice::<_, u8>(&part.film));
    let note = note.expect("a note that it has no checksum");
    assert!(note.contains("format 1") && note.contains("no checksum") && note.contains(path.to_str().unwrap()), "{note}");
    // Written again, it carries a checksum and reads without a note.
    read.write(&path).unwrap();
    assert!(Part::read_noting(&path).unwrap().1.is_none());
    std::fs::remove_file(&path).ok();
}

#[test]
fn a_write_that_fails_halfway_leaves_the_previous_checkpoint_intact() {
    // A checkpoint on disk, then a second write that dies after half its bytes (as a crash, a full
    // disk or a kill would leave it): the error names the file, and the previous checkpoint still
    // reads back and resumes; the next write that succeeds replaces it.
    let job = job();
    let mut renderer = Renderer::new(&job.data, &job.settings, Device::Cpu, None).unwrap();
    renderer.pass().unwrap();
    let path = temp("atomic");
    let first = renderer.part("p").unwrap();
    first.write(&path).unwrap();
    let before = std::fs::read(&path).unwrap();
    renderer.pass().unwrap();
    let error = strata::image::write_atomically(&path, |temporary| {
        std::fs::write(temporary, &before[..before.len() / 2]).unwrap();
        Err(std::io::Error::other("the process died"))
    })
    .unwrap_err();
    assert!(error.to_string().contains(path.to_str().unwrap()), "{error}");
    assert_eq!(std::fs::read(&path).unwrap(), before, "the previous checkpoint is untouched");
    let kept = Part::read(&path).unwrap();
    assert_eq!(finish(&job, &job.settings, Some(&kept)), finish(&job, &job.settings, None));
    renderer.part("p").unwrap().write(&path).unwrap();
    assert_ne!(std::fs::read(&path).unwrap(), before, "a finished write replaces it");
    std::fs::remove_file(&path).ok();
}

#[test]
fn the_fingerprint_covers_the_files_a_gltf_names() {
    // A copy of the Cube sample (.gltf, .bin and two PNGs): the job lists them all, and a change to
    // one texture alone (bytes after the PNG's end, which decoders ignore) changes the fingerprint, so
    // parts and cached references of the old texture are refused.
    let source = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-samples/Cube");
    let dir = std::env::temp_dir().join(format!("strata-fingerprint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for entry in std::fs::read_dir(&source).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
    }
    let scene = dir.join("Cube.gltf");
    let prepare = || Job::prepare(Some(&scene), &Settings::default()).unwrap();
    let job = prepare();
    let names: Vec<String> = job.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["Cube.gltf", "Cube.bin", "Cube_BaseColor.png", "Cube_MetallicRoughness.png"]);
    let before = job.scene_hash();
    let texture = dir.join("Cube_MetallicRoughness.png");
    let mut bytes = std::fs::read(&texture).unwrap();
    bytes.push(0);
    std::fs::write(&texture, bytes).unwrap();
    assert_ne!(prepare().scene_hash(), before);
    std::fs::remove_dir_all(&dir).ok();
}
