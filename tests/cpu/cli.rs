//! The command line on bad input: a clear error naming the file, a non-zero exit, never a panic.
//! (Rendering through the CLI on the GPU is in the gpu test binary.)

use std::path::{Path, PathBuf};
use std::process::Command;

fn strata(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_strata")).args(args).output().expect("run strata");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "strata panicked: {stderr}");
    (out.status.success(), stderr)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("strata-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn expect_error(args: &[&str], mentions: &[&str]) {
    let (ok, stderr) = strata(args);
    assert!(!ok, "strata {args:?} should fail");
    for m in mentions {
        assert!(stderr.contains(m), "the error for {args:?} should mention {m:?}: {stderr}");
    }
}

fn furnace_json() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/furnace.gltf")).unwrap()
}

#[test]
fn missing_scene_file() {
    expect_error(&["render", "/nonexistent/dir/scene.gltf", "--device", "cpu"], &["/nonexistent/dir/scene.gltf"]);
}

#[test]
fn invalid_json() {
    let path = temp_dir("json").join("broken.gltf");
    std::fs::write(&path, "{ \"asset\": { \"version\": \"2.0\" ").unwrap();
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu"], &["broken.gltf"]);
}

#[test]
fn truncated_buffer() {
    // The buffer claims more bytes than its data URI holds.
    let json = furnace_json();
    let at = json.find("\"byteLength\"").unwrap();
    let end = at + json[at..].find(',').unwrap();
    let broken = format!("{}\"byteLength\": 99999999{}", &json[..at], &json[end..]);
    let path = temp_dir("truncated").join("truncated.gltf");
    std::fs::write(&path, broken).unwrap();
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu"], &["truncated.gltf"]);
}

#[test]
fn an_index_out_of_range_and_a_nan_position_are_errors() {
    use crate::gltf_import::{triangle_document, TRIANGLE};
    let dir = temp_dir("geometry");
    let index = dir.join("bad-index.gltf");
    std::fs::write(&index, triangle_document(&TRIANGLE, &[0, 1, 7])).unwrap();
    expect_error(&["render", index.to_str().unwrap(), "--device", "cpu"], &["bad-index.gltf", "index 7"]);
    let nan = dir.join("nan.gltf");
    std::fs::write(&nan, triangle_document(&[[0.0, 0.0, 0.0], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]], &[0, 1, 2])).unwrap();
    expect_error(&["render", nan.to_str().unwrap(), "--device", "cpu"], &["nan.gltf", "non-finite position"]);
}

#[test]
fn unknown_scene_format() {
    let path = temp_dir("format").join("scene.obj");
    std::fs::write(&path, "v 0 0 0\n").unwrap();
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu"], &["scene.obj", ".gltf"]);
}

#[test]
fn bad_settings_are_errors() {
    expect_error(&["render", "--spp", "0", "--device", "cpu"], &["--spp"]);
    // Refused by the flag's rule (clap, status 2), the range named.
    expect_error(&["render", "--width", "0", "--device", "cpu"], &["--width", "1..="]);
    expect_error(&["render", "--device", "tpu"], &["tpu"]);
    // Too large to hold: refused before anything is allocated, with the memory it would need.
    expect_error(&["render", "--width", "100000", "--height", "100000", "--device", "cpu"], &["100000x100000", "745 GiB"]);
}

#[test]
fn shutter_flags_blur_an_animated_file() {
    // BoxAnimated's inner box turns and rises between 1 and 1.5 s: blurred, and said so; a shutter
    // that closes before it opens is an error naming the flags.
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-samples/BoxAnimated/BoxAnimated.gltf");
    let exr = temp_dir("shutter").join("box.exr");
    let (scene, out) = (scene.to_str().unwrap(), exr.to_str().unwrap());
    let common = ["--device", "cpu", "--spp", "2", "--width", "16", "-o", out];
    let (ok, stderr) = strata(&[&["render", scene, "--shutter-open", "1", "--shutter-close", "1.5"][..], &common].concat());
    assert!(ok && stderr.contains("motion blur: 62 of 254 triangles move"), "{stderr}");
    let (ok, stderr) = strata(&[&["render", scene], &common[..]].concat());
    assert!(ok && stderr.contains("animations are ignored"), "{stderr}");
    expect_error(&[&["render", scene, "--shutter-open", "2", "--shutter-close", "1"], &common[..]].concat(), &["the command line", "--shutter-open", "--shutter-close"]);
}

#[test]
fn cpu_render_writes_exr_and_png() {
    let dir = temp_dir("render");
    let exr = dir.join("box.exr");
    let (ok, stderr) = strata(&["render", "--device", "cpu", "--spp", "2", "--width", "24", "--height", "16", "--quiet", "-o", exr.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(stderr.contains("box.exr") && stderr.contains("box.png"), "says where the files went: {stderr}");
    let image = strata::image::read_exr(&exr).unwrap();
    assert_eq!((image.width, image.height), (24, 16));
    assert!(image.pixels.iter().flatten().all(|c| c.is_finite()));
    assert!(dir.join("box.png").exists());
    assert!(!dir.join("box.exr.partial").exists(), "no temporary file left behind");
}

#[test]
fn no_gpu_adapter_names_both_fixes() {
    // Point the Vulkan loader at a driver list that does not exist: no adapter.
    let out = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(["render", "--spp", "1", "--width", "8", "-o", temp_dir("noadapter").join("x.exr").to_str().unwrap()])
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(!stderr.contains("panicked"), "{stderr}");
    for fix in ["no GPU adapter", "mesa-vulkan-drivers", "--device cpu"] {
        assert!(stderr.contains(fix), "the error should say {fix:?}: {stderr}");
    }
}

#[test]
fn time_limit_stops_early_and_keeps_the_image() {
    // 10^6 spp cannot finish in a quarter second; the render stops and writes what it has.
    let dir = temp_dir("timelimit");
    let exr = dir.join("limited.exr");
    let started = std::time::Instant::now();
    let (ok, stderr) = strata(&["render", "--device", "cpu", "--spp", "1000000", "--time-limit", "0.25", "--width", "16", "--quiet", "-o", exr.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(started.elapsed().as_secs_f64() < 60.0, "the time limit was ignored");
    let spp: u32 = stderr.split(" spp").next().and_then(|s| s.rsplit(' ').next()).and_then(|s| s.parse().ok()).unwrap_or(0);
    assert!(spp > 0 && spp < 1_000_000, "stopped early with some samples: {stderr}");
    let image = strata::image::read_exr(&exr).unwrap();
    assert!(image.mean().iter().all(|&m| m > 0.0));
}

#[test]
fn ctrl_c_writes_the_image_so_far_and_exits_with_a_status_of_its_own() {
    let dir = temp_dir("interrupt");
    // Ctrl-C, and a batch system's SIGTERM alike.
    for signal in ["INT", "TERM"] {
        let exr = dir.join(format!("interrupted-{signal}.exr"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_strata"))
            .args(["render", "--device", "cpu", "--spp", "100000000", "--width", "16", "--quiet", "-o", exr.to_str().unwrap()])
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        interrupt(&mut child, signal, 500);
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(130), "SIG{signal}: {stderr}");
        assert!(stderr.contains("interrupted") && !stderr.contains("panicked"), "{stderr}");
        let image = strata::image::read_exr(&exr).unwrap();
        assert!(image.pixels.iter().flatten().all(|x| x.is_finite()) && image.mean()[0] > 0.0, "the image so far");
        // The samples per pixel reached, in the EXR's header and in the message.
        let spp = exr_attribute(&exr, "strata:spp").expect("strata:spp in the EXR header");
        assert!(stderr.contains(&format!(", {spp} spp,")) && spp.parse::<u32>().is_ok_and(|n| n > 0 && n < 100_000_000), "{spp}: {stderr}");
    }
}

#[test]
fn a_second_ctrl_c_quits_at_once_without_waiting_for_the_pass() {
    // A first pass of 4 M paths (2048 x 2048 at 1 spp: seconds on the CPU): both Ctrl-Cs come
    // within it, so the second must end the process before any image is written.
    let dir = temp_dir("interrupt-twice");
    let exr = dir.join("twice.exr");
    let mut child = Command::new(env!("CARGO_BIN_EXE_strata"))
        .args(["render", "--device", "cpu", "--spp", "64", "--width", "2048", "--quiet", "-o", exr.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    interrupt(&mut child, "INT", 300);
    std::thread::sleep(std::time::Duration::from_millis(50));
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("Ctrl-C again to quit at once") && !stderr.contains("interrupted: the image holds"), "{stderr}");
    assert!(!exr.exists(), "the second Ctrl-C waited for the pass and wrote the image");
}

/// Sends `signal` (INT: Ctrl-C, TERM) to `child` `after_ms` after it handles SIGINT (signal 2
/// among the caught ones in /proc; its handler takes SIGTERM too), unless it has exited first.
fn interrupt(child: &mut std::process::Child, signal: &str, after_ms: u64) {
    let caught = |pid: u32| {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        status.lines().find_map(|l| l.strip_prefix("SigCgt:")).and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok()).is_some_and(|mask| mask & 2 != 0)
    };
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(30);
    while !caught(child.id()) {
        if child.try_wait().unwrap().is_some() {
            return;
        }
        assert!(std::time::Instant::now() < deadline, "strata never handled SIGINT");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(after_ms));
    Command::new("kill").args([&format!("-{signal}"), &child.id().to_string()]).status().unwrap();
}

/// A text attribute of an EXR's first header.
fn exr_attribute(path: &Path, name: &str) -> Option<String> {
    let meta = exr::meta::MetaData::read_from_file(path, false).ok()?;
    match meta.headers[0].own_attributes.other.get(&exr::meta::attribute::Text::from(name))? {
        exr::meta::attribute::AttributeValue::Text(text) => Some(text.to_string()),
        _ => None,
    }
}

#[test]
fn parts_rendered_apart_merge_and_a_checkpoint_resumes_only_its_own_render() {
    let dir = temp_dir("parts");
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let common = ["render", "--device", "cpu", "--spp", "24", "--width", "24", "--height", "16", "--quiet"];
    for (from, to, name) in [("0", "10", "a.exr"), ("10", "24", "b.exr")] {
        let (ok, stderr) = strata(&[&common[..], &["--samples-from", from, "--samples-to", to, "-o", &out(name)]].concat());
        assert!(ok && stderr.contains(".strata"), "{stderr}");
    }
    let (ok, stderr) = strata(&["merge", &out("b.strata"), &out("a.strata"), "-o", &out("merged.exr")]);
    assert!(ok && stderr.contains("samples 0..24"), "{stderr}");
    assert_eq!(exr_attribute(&dir.join("b.exr"), "strata:samples").as_deref(), Some("10..24"));
    assert_eq!(exr_attribute(&dir.join("merged.exr"), "strata:samples").as_deref(), Some("0..24"));
    assert_eq!(exr_attribute(&dir.join("merged.exr"), "strata:spp").as_deref(), Some("24"));
    let (ok, stderr) = strata(&[&common[..], &["-o", &out("whole.exr")]].concat());
    assert!(ok, "{stderr}");
    let (merged, whole) = (strata::image::read_exr(&dir.join("merged.exr")).unwrap(), strata::image::read_exr(&dir.join("whole.exr")).unwrap());
    for (m, w) in merged.pixels.iter().zip(&whole.pixels) {
        for c in 0..3 {
            assert!((m[c] - w[c]).abs() <= 16.0 * f32::EPSILON * w[c].abs().max(1.0), "merged {m:?} against one render {w:?}");
        }
    }
    // The same part twice overlaps; a checkpoint resumes only the render it came from.
    expect_error(&["merge", &out("a.strata"), &out("a.strata"), "-o", &out("twice.exr")], &["a.strata", "overlap"]);
    let (ok, stderr) = strata(&[&common[..], &["--seed", "5", "--samples-from", "10", "--samples-to", "24", "-o", &out("c.exr")]].concat());
    assert!(ok, "{stderr}");
    expect_error(&["merge", &out("a.strata"), &out("c.strata"), "-o", &out("mixed.exr")], &["c.strata", "another scene or other settings", "seed 5"]);
    expect_error(&[&common[..], &["--seed", "5", "--resume", &out("a.strata"), "-o", &out("other.exr")]].concat(), &["a.strata", "another scene or other settings"]);
    expect_error(&["merge", &out("whole.exr"), "-o", &out("bad.exr")], &["whole.exr", "not a Strata part"]);
    // A part damaged on disk (50 bytes of its film flipped, its size intact) is refused by name
    // on merge and --resume, and left as it was: the render it refused wrote nothing over it.
    let mut damaged = std::fs::read(dir.join("a.strata")).unwrap();
    let n = damaged.len();
    for b in &mut damaged[n - 60..n - 10] {
        *b ^= 0xa5;
    }
    std::fs::write(dir.join("damaged.strata"), &damaged).unwrap();
    expect_error(&["merge", &out("damaged.strata"), &out("b.strata"), "-o", &out("from-damaged.exr")], &["damaged.strata", "damaged", "checksum"]);
    expect_error(&[&common[..], &["--samples-from", "0", "--samples-to", "10", "--resume", &out("damaged.strata"), "-o", &out("damaged.exr")]].concat(), &["damaged.strata", "checksum"]);
    assert_eq!(std::fs::read(dir.join("damaged.strata")).unwrap(), damaged, "the refused checkpoint is untouched");
    assert!(!dir.join("from-damaged.exr").exists(), "no image from a damaged part");
}

/// Interrupted with a checkpoint, then resumed from it: the image of an uninterrupted render,
/// byte for byte (wherever the interruption fell; a render that finished first resumes to itself).
#[test]
fn an_interrupted_render_resumes_to_the_uninterrupted_image() {
    let dir = temp_dir("resume");
    let out = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let common = ["render", "--device", "cpu", "--spp", "1024", "--width", "32", "--height", "32", "--quiet"];
    let mut child = Command::new(env!("CARGO_BIN_EXE_strata")).args(common).args(["--checkpoint-every", "1000", "-o", &out("cut.exr")]).stderr(std::process::Stdio::piped()).spawn().unwrap();
    interrupt(&mut child, "INT", 300);
    let status = child.wait().unwrap();
    assert!(matches!(status.code(), Some(0 | 130)), "{status:?}");
    let (ok, stderr) = strata(&[&common[..], &["--resume", &out("cut.strata"), "-o", &out("resumed.exr")]].concat());
    assert!(ok, "{stderr}");
    let (ok, stderr) = strata(&[&common[..], &["-o", &out("whole.exr")]].concat());
    assert!(ok, "{stderr}");
    let (resumed, whole) = (strata::image::read_exr(&dir.join("resumed.exr")).unwrap(), strata::image::read_exr(&dir.join("whole.exr")).unwrap());
    assert!(resumed.pixels == whole.pixels, "the resumed image differs from the uninterrupted one");
}

/// The Slurm example (docs/batch/) run locally: each array task as Slurm would start it (its
/// index and the count in the environment), then the merge step; the merged image is the
/// single render of all the samples within f32 rounding.
#[test]
fn the_slurm_example_renders_parts_that_merge_into_the_whole() {
    let dir = temp_dir("slurm");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let flags = "--device cpu --width 24 --height 16";
    let run = |script: &str, index: Option<u32>| {
        let mut command = Command::new("bash");
        command.arg(root.join("docs/batch").join(script)).current_dir(root);
        command.env("STRATA", env!("CARGO_BIN_EXE_strata")).env("SPP", "30").env("STRATA_FLAGS", flags);
        command.env("PARTS", dir.join("parts")).env("OUT", dir.join("merged.exr"));
        if let Some(i) = index {
            command.env("SLURM_ARRAY_TASK_ID", i.to_string()).env("SLURM_ARRAY_TASK_COUNT", "4");
        }
        let out = command.output().unwrap();
        assert!(out.status.success(), "{script}: {}", String::from_utf8_lossy(&out.stderr));
    };
    for i in 0..4 {
        run("slurm-render.sh", Some(i));
    }
    run("slurm-merge.sh", None);
    let (ok, stderr) = strata(&["render", "scenes/cornell-box.gltf", "--spp", "30", "--device", "cpu", "--width", "24", "--height", "16", "--quiet", "-o", dir.join("whole.exr").to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let (merged, whole) = (strata::image::read_exr(&dir.join("merged.exr")).unwrap(), strata::image::read_exr(&dir.join("whole.exr")).unwrap());
    for (m, w) in merged.pixels.iter().zip(&whole.pixels) {
        for c in 0..3 {
            assert!((m[c] - w[c]).abs() <= 16.0 * f32::EPSILON * w[c].abs().max(1.0), "merged {m:?} against one render {w:?}");
        }
    }
}

#[test]
fn a_task_index_maps_to_a_share_of_the_samples() {
    use strata::render::part::share;
    for (count, spp) in [(1, 1), (3, 10), (4, 30), (7, 7), (16, 4096), (5, 1_000_000_007)] {
        let ranges: Vec<[u32; 2]> = (0..count).map(|i| share(i, count, spp)).collect();
        assert_eq!((ranges[0][0], ranges[count as usize - 1][1]), (0, spp), "{ranges:?}");
        assert!(ranges.windows(2).all(|w| w[0][1] == w[1][0]), "contiguous: {ranges:?}");
        let sizes: Vec<u32> = ranges.iter().map(|r| r[1] - r[0]).collect();
        assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1 && sizes.iter().all(|&s| s > 0), "{sizes:?}");
    }
    expect_error(&["render", "--device", "cpu", "--spp", "8", "--part", "3/3"], &["--part", "3/3"]);
    expect_error(&["render", "--device", "cpu", "--spp", "8", "--part", "one of two"], &["--part"]);
}

#[test]
fn bad_shader_flags_are_errors() {
    expect_error(&["render", "--device", "cpu", "--shaders", "/nonexistent/shaders"], &["/nonexistent/shaders", "not a shader folder"]);
    let shaders = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    expect_error(&["render", "--device", "cpu", "--watch", "--write-every", "0", "--shaders", shaders.to_str().unwrap()], &["--write-every"]);
}

#[test]
fn samples_and_gallery_pictures() {
    let dir = temp_dir("pictures");
    let png_size = |path: &Path| {
        let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
        let info = decoder.read_info().unwrap().info().clone();
        (info.width, info.height)
    };
    for args in [
        vec!["--sampler", "sobol"],
        vec!["--sampler", "poisson", "--spectrum"],
        vec!["--warp", "concentric"],
        vec!["--warp", "alias"],
        vec!["--warp", "sphere"],
    ] {
        let out = dir.join(format!("{}.png", args.join("-")));
        let mut all = vec!["samples", "--count", "64", "--size", "96", "-o", out.to_str().unwrap()];
        all.extend(&args);
        let (ok, stderr) = strata(&all);
        assert!(ok, "{args:?}: {stderr}");
        assert_eq!(png_size(&out), (96, 96));
    }
    expect_error(&["samples", "-o", dir.join("none.png").to_str().unwrap()], &["--sampler", "--warp"]);
    let sheet = dir.join("gallery.png");
    let (ok, stderr) = strata(&["gallery", "--tile", "64", "-o", sheet.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let (w, h) = png_size(&sheet);
    assert!(w > 5 * 64 && h > 5 * 64, "every tile is on the sheet: {w}x{h}");
    use strata::choice::Choice;
    for warp in strata::lab::pictures::WarpKind::ALL {
        assert_eq!(
            strata::lab::pictures::GALLERY_WARPS.iter().filter(|(row, _)| row.contains(warp)).count(),
            1,
            "{warp:?} is on the gallery sheet once"
        );
    }
}

#[test]
fn adaptive_render_writes_statistics_layers_and_maps() {
    // Confidence mode on the CPU with every layer and the heat maps: the EXR carries variance.R/G/B,
    // spp and error beside R, G, B, the spp layer holds each pixel's count (between the minimum
    // and the maximum, not all equal), and bad adaptive values are errors naming the flag.
    use exr::prelude::*;
    let dir = temp_dir("adaptive");
    let exr = dir.join("box.exr");
    let args = ["render", "--device", "cpu", "--width", "16", "--height", "16", "--max-depth", "2", "--adaptive", "confidence", "--target-error", "0.2", "--spp", "256", "--layers", "variance,spp,error", "--maps", "--quiet", "-o", exr.to_str().unwrap()];
    let (ok, stderr) = strata(&args);
    assert!(ok && stderr.contains("spp on average"), "{stderr}");
    assert!(dir.join("box.spp.png").exists() && dir.join("box.error.png").exists(), "{stderr}");
    let image = read_all_flat_layers_from_file(&exr).unwrap();
    let channels = &image.layer_data[0].channel_data.list;
    let names: Vec<String> = channels.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["B", "G", "R", "error", "spp", "variance.B", "variance.G", "variance.R"]);
    let spp: Vec<f32> = channels[4].sample_data.values_as_f32().collect();
    let (lo, hi) = spp.iter().fold((f32::MAX, 0.0f32), |(lo, hi), &s| (lo.min(s), hi.max(s)));
    assert!(lo >= 16.0 && hi <= 256.0 && lo < hi, "spp from {lo} to {hi}");
    expect_error(&["render", "--device", "cpu", "--adaptive", "confidence", "--confidence", "1.5"], &["--confidence"]);
    expect_error(&["render", "--device", "cpu", "--adaptive", "confidence", "--min-spp", "1"], &["--min-spp"]);
    expect_error(&["render", "--device", "cpu", "--layers", "noise"], &["noise"]);
    expect_error(&["render", "--device", "cpu", "--adaptive", "contrast", "--contrast", "0.4,0.3"], &["--contrast", "three"]);
    expect_error(&["render", "--device", "cpu", "--adaptive", "contrast", "--contrast", "0.4,0.3,1.5"], &["--contrast", "1.5"]);
    expect_error(&["render", "--device", "cpu", "--adaptive", "halves", "--unbiased"], &["--unbiased"]);
}

#[test]
fn the_refining_modes_render_from_the_command_line_with_their_maps() {
    // thin-light.toml's whitted mode, and kajiya by flag: each writes the image and the split map
    // (the image 16 times larger), says the filter is the pixel's square, and refuses what does
    // not apply, naming the flag.
    let dir = temp_dir("refine");
    let scene = env!("CARGO_MANIFEST_DIR").to_string() + "/scenes/thin-light.toml";
    for mode in ["whitted", "kajiya"] {
        let exr = dir.join(format!("{mode}.exr"));
        let (ok, stderr) = strata(&["render", &scene, "--device", "cpu", "--adaptive", mode, "--maps", "--quiet", "-o", exr.to_str().unwrap()]);
        assert!(ok && stderr.contains("pixel-square box filter") && stderr.contains("split.png"), "{mode}: {stderr}");
        let split = dir.join(format!("{mode}.split.png"));
        let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&split).unwrap()));
        let info = decoder.read_info().unwrap().info().clone();
        assert_eq!((info.width, info.height), (48 * 16, 48 * 16), "{mode}");
        let image = strata::image::read_exr(&exr).unwrap();
        assert!(image.mean()[0] > 0.0, "{mode}: the bar is in the image");
    }
    expect_error(&["render", &scene, "--device", "cpu", "--adaptive", "whitted", "--split-depth", "9"], &["--split-depth"]);
    expect_error(&["render", &scene, "--device", "cpu", "--adaptive", "whitted", "--unbiased"], &["--unbiased", "whitted"]);
}

#[test]
fn every_numeric_flag_refuses_hostile_numbers_by_name_or_renders_a_finite_image() {
    // Walks the command's definition, so no numeric flag can be added unchecked: each takes -1,
    // 0, NaN, inf, 1e40 and the largest integer. Refused, the error names the flag and clap's
    // status is 2; accepted, a render's values give a finite image or a clear error (never a
    // panic: `strata` asserts that). The other subcommands' accepted values are only parsed.
    use clap::{CommandFactory, Parser};
    use std::any::TypeId;
    use strata::cli::Cli;
    let dir = temp_dir("hostile-flags");
    let out = dir.join("out.exr");
    let out = out.to_str().unwrap();
    let hostile = ["-1", "0", "nan", "inf", "1e40", "18446744073709551615"];
    let numeric = [TypeId::of::<u32>(), TypeId::of::<f32>(), TypeId::of::<f64>(), TypeId::of::<u64>(), TypeId::of::<usize>()];
    let (mut refused, mut rendered, mut parsed) = (0, 0, 0);
    let command = Cli::command();
    for sub in command.get_subcommands() {
        let name = sub.get_name();
        // What the subcommand needs besides the flag under test.
        let needs: Vec<&str> = match name {
            "samples" => vec!["--sampler", "sobol", "-o", out],
            "merge" => vec!["-o", out, "part.strata"],
            "render" => vec!["--device", "cpu", "--width", "8", "--height", "8", "--spp", "1", "--quiet", "-o", out],
            _ => vec![],
        };
        for arg in sub.get_arguments().filter(|a| numeric.iter().any(|t| a.get_value_parser().type_id() == *t)) {
            let long = arg.get_long().expect("numeric flags are long");
            let flag = format!("--{long}");
            // The flags it needs, less the one under test; the one each of a pair requires.
            let mut base: Vec<String> = Vec::new();
            let mut i = 0;
            while i < needs.len() {
                if needs[i] == flag && i + 1 < needs.len() {
                    i += 2;
                    continue;
                }
                base.push(needs[i].to_string());
                i += 1;
            }
            match long {
                "samples-from" => base.push("--samples-to=1".into()),
                "samples-to" => base.push("--samples-from=0".into()),
                _ => {}
            }
            for value in hostile {
                let mut argv = vec!["strata".to_string(), name.to_string()];
                argv.extend(base.iter().cloned());
                argv.push(format!("{flag}={value}"));
                match Cli::try_parse_from(&argv) {
                    Err(e) => {
                        let message = e.to_string();
                        assert!(message.contains(&flag) && e.exit_code() == 2, "{argv:?}: {message}");
                        refused += 1;
                    }
                    Ok(_) if name == "render" => {
                        let args: Vec<&str> = argv[1..].iter().map(String::as_str).collect();
                        let (ok, stderr) = strata(&args);
                        if ok {
                            let image = strata::image::read_exr(Path::new(out)).unwrap();
                            assert!(image.pixels.iter().flatten().all(|c| c.is_finite()), "{argv:?}: a non-finite image");
                        } else {
                            assert!(stderr.starts_with("error: ") && stderr.contains(long.split('-').next().unwrap()), "{argv:?}: {stderr}");
                        }
                        rendered += 1;
                    }
                    Ok(_) => parsed += 1,
                }
            }
        }
    }
    eprintln!("hostile numbers: {refused} refused by name, {rendered} rendered or refused after parsing, {parsed} parsed");
    assert!(refused > 100 && rendered > 0, "the walk reached the flags: {refused} refused, {rendered} rendered");
}

#[test]
fn an_orthographic_camera_renders_and_refuses_depth_of_field() {
    let json = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box.gltf")).unwrap();
    let at = json.find("\"type\": \"perspective\"").expect("the Cornell box's camera");
    let end = at + json[at..].find('}').unwrap() + 1;
    let ortho = format!("{}\"type\": \"orthographic\", \"orthographic\": {{\"xmag\": 0.6, \"ymag\": 0.3, \"znear\": 0.01, \"zfar\": 100}}{}", &json[..at], &json[end..]);
    let dir = temp_dir("orthographic");
    let path = dir.join("ortho-box.gltf");
    std::fs::write(&path, ortho).unwrap();
    let exr = dir.join("ortho.exr");
    let (ok, stderr) = strata(&["render", path.to_str().unwrap(), "--device", "cpu", "--width", "32", "--spp", "2", "--quiet", "-o", exr.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    // xmag over ymag is the camera's shape: 32 x 16.
    let image = strata::image::read_exr(&exr).unwrap();
    assert_eq!((image.width, image.height), (32, 16));
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu", "--aperture", "0.1"], &["ortho-box.gltf", "depth of field", "perspective camera", "\"cornell camera\" is orthographic"]);
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu", "--f-number", "2.8"], &["ortho-box.gltf", "depth of field"]);
}

#[test]
fn the_kubernetes_jobs_render_parts_that_merge_into_the_whole() {
    use yaml_rust2::{Yaml, YamlLoader};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let load = |name: &str| YamlLoader::load_from_str(&std::fs::read_to_string(root.join("docs/batch").join(name)).unwrap()).unwrap().remove(0);
    let (render, merge) = (load("k8s-render-job.yaml"), load("k8s-merge-job.yaml"));
    // The image the manifests name: strata on PATH, the scenes where the render Job reads them.
    let dockerfile = std::fs::read_to_string(root.join("Dockerfile")).unwrap();
    assert!(dockerfile.contains("COPY --from=build /src/target/release/strata /usr/local/bin/strata"), "the image puts strata on PATH");
    let scenes_in_image = dockerfile.lines().find_map(|l| l.strip_prefix("COPY scenes ")).expect("the image holds the scenes").trim();
    let container = |job: &Yaml| job["spec"]["template"]["spec"]["containers"][0].clone();
    for job in [&render, &merge] {
        assert_eq!((job["apiVersion"].as_str(), job["kind"].as_str()), (Some("batch/v1"), Some("Job")));
        assert_eq!(container(job)["image"].as_str(), Some("strata:latest"));
        assert_eq!(job["spec"]["template"]["spec"]["restartPolicy"].as_str(), Some("Never"));
    }
    let mount = |job: &Yaml| container(job)["volumeMounts"][0]["mountPath"].as_str().unwrap().to_string();
    let claim = |job: &Yaml| job["spec"]["template"]["spec"]["volumes"][0]["persistentVolumeClaim"]["claimName"].as_str().unwrap().to_string();
    assert_eq!((mount(&render), claim(&render)), (mount(&merge), claim(&merge)), "both Jobs share one volume");
    let env = |job: &Yaml| -> Vec<(String, String)> {
        container(job)["env"].as_vec().unwrap().iter().map(|e| (e["name"].as_str().unwrap().to_string(), e["value"].as_str().unwrap().to_string())).collect()
    };
    let completions = render["spec"]["completions"].as_i64().unwrap();
    assert_eq!(render["spec"]["completionMode"].as_str(), Some("Indexed"));
    assert!(env(&render).contains(&("PART_COUNT".into(), completions.to_string())), "PART_COUNT equals completions");

    // Locally: the shared volume is a temp dir, the image's scene folder the repository's, and
    // strata the one built here; the samples and the image are made small (the manifest asks
    // for 4096 samples of 512 x 512 pixels per scene).
    let dir = temp_dir("kubernetes");
    let strata_dir = Path::new(env!("CARGO_BIN_EXE_strata")).parent().unwrap();
    let path = format!("{}:{}", strata_dir.display(), std::env::var("PATH").unwrap_or_default());
    let local = |value: &str| value.replace(&mount(&render), dir.to_str().unwrap()).replace(scenes_in_image, root.join("scenes").to_str().unwrap());
    let run = |job: &Yaml, index: Option<i64>| {
        let command: Vec<String> = container(job)["command"].as_vec().unwrap().iter().map(|a| a.as_str().unwrap().to_string()).collect();
        let mut process = Command::new(&command[0]);
        process.args(&command[1..]).env("PATH", &path);
        for (name, value) in env(job) {
            process.env(name, local(&value));
        }
        process.env("SPP", "32").env("STRATA_FLAGS", "--device cpu --width 24 --height 16");
        if let Some(i) = index {
            process.env("JOB_COMPLETION_INDEX", i.to_string());
        }
        let out = process.output().unwrap();
        assert!(out.status.success(), "{command:?} (index {index:?}): {}", String::from_utf8_lossy(&out.stderr));
    };
    for i in 0..completions {
        run(&render, Some(i));
    }
    run(&merge, None);
    let merged_path = env(&merge).into_iter().find(|(n, _)| n == "OUT").map(|(_, v)| local(&v)).unwrap();
    let (ok, stderr) = strata(&["render", "scenes/cornell-box.gltf", "--spp", "32", "--device", "cpu", "--width", "24", "--height", "16", "--quiet", "-o", dir.join("whole.exr").to_str().unwrap()]);
    assert!(ok, "{stderr}");
    let (merged, whole) = (strata::image::read_exr(Path::new(&merged_path)).unwrap(), strata::image::read_exr(&dir.join("whole.exr")).unwrap());
    assert_eq!((merged.width, merged.height), (24, 16));
    for (m, w) in merged.pixels.iter().zip(&whole.pixels) {
        for c in 0..3 {
            assert!((m[c] - w[c]).abs() <= 16.0 * f32::EPSILON * w[c].abs().max(1.0), "merged {m:?} against one render {w:?}");
        }
    }
}
