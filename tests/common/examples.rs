//! The library's examples (`examples/`), run at a tiny size on one device: what they render and
//! print, held against the command's own render.

use std::path::PathBuf;
use std::process::Command;

/// An example's binary, built beside the test binaries (`cargo build --all-targets`, or the
/// suite's own build: `cargo test` and `cargo nextest run` build the examples too).
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("the test binary's path");
    let path = exe.parent().and_then(|deps| deps.parent()).expect("target/<profile>/deps").join("examples").join(name);
    assert!(path.is_file(), "{} is not built (cargo build --release --examples)", path.display());
    path
}

fn run(program: PathBuf, args: &[&str]) -> String {
    let out = Command::new(&program).args(args).output().expect("run the example");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && !stderr.contains("panicked"), "{} {args:?} failed: {stderr}", program.display());
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `render_gltf` renders progressively (a line per pass, each with more samples) and writes the
/// EXR `strata render` writes for the same scene, settings and device, pixel for pixel.
pub fn render_gltf_renders_what_the_command_renders(device: &str) {
    let dir = std::env::temp_dir().join(format!("strata-example-{device}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (ours, command) = (dir.join("example.exr"), dir.join("command.exr"));
    let scene = super::repo_path("scenes/cornell-box.gltf");
    let scene = scene.to_str().unwrap();
    let printed = run(example("render_gltf"), &[scene, ours.to_str().unwrap(), "24", "8", device]);
    let passes: Vec<u32> = printed.lines().filter_map(|l| l.strip_prefix("pass")?.split(':').nth(1)?.split_whitespace().next()?.parse().ok()).collect();
    assert!(passes.len() >= 2 && passes.windows(2).all(|w| w[0] < w[1]) && passes.last() == Some(&8), "{printed}");
    run(PathBuf::from(env!("CARGO_BIN_EXE_strata")), &["render", scene, "--width", "24", "--spp", "8", "--device", device, "--quiet", "-o", command.to_str().unwrap()]);
    let (a, b) = (strata::image::read_exr(&ours).unwrap(), strata::image::read_exr(&command).unwrap());
    assert_eq!((a.width, a.height), (24, 24));
    assert!(a.pixels.iter().flatten().all(|v| v.is_finite() && *v >= 0.0) && a.pixels.iter().flatten().any(|v| *v > 0.0));
    assert!(a.pixels == b.pixels, "the example's image differs from the command's");
    assert!(dir.join("example.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `compare_samplers` prints one finite, positive MSE and relative MSE per sampler.
pub fn compare_samplers_prints_every_samplers_error(device: &str) {
    use strata::choice::Choice;
    let printed = run(example("compare_samplers"), &[super::repo_path("scenes/soft-shadows.toml").to_str().unwrap(), "12", "4", device]);
    for &kind in strata::device_data::sampler_data::SamplerKind::ALL {
        let line = printed.lines().find(|l| l.split_whitespace().next() == Some(kind.name())).unwrap_or_else(|| panic!("no line for {}: {printed}", kind.name()));
        let numbers: Vec<f64> = line.split_whitespace().skip(1).map(|x| x.parse().unwrap()).collect();
        assert!(numbers.len() == 2 && numbers.iter().all(|x| x.is_finite() && *x > 0.0), "{line}");
    }
}
