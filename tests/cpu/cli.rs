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
fn unknown_scene_format() {
    let path = temp_dir("format").join("scene.obj");
    std::fs::write(&path, "v 0 0 0\n").unwrap();
    expect_error(&["render", path.to_str().unwrap(), "--device", "cpu"], &["scene.obj", ".gltf"]);
}

#[test]
fn bad_settings_are_errors() {
    expect_error(&["render", "--spp", "0", "--device", "cpu"], &["--spp"]);
    expect_error(&["render", "--width", "0", "--device", "cpu"], &["0x"]);
    expect_error(&["render", "--device", "tpu"], &["tpu"]);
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
