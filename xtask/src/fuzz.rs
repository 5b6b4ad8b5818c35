//! `cargo xtask fuzz [--seconds N]`: each cargo-fuzz target of fuzz/ (the glTF/GLB import with
//! the BVH build, the settings file, EXR environment maps, `.strata` parts and checkpoints, glTF
//! textures) for N seconds (default 60), from a seed corpus of the repository's scenes, settings
//! and sky map, the shared glTF samples and their images, the seeds in fuzz/seeds/ (JPEGs, a
//! skinned, a morphing and a quantized glTF; its README credits them), and a part
//! rendered for the purpose. Prints each target's executions;
//! a crash stops it with the input's path (make it a regression test in tests/cpu/fuzz_found.rs).

use std::path::{Path, PathBuf};
use std::process::Stdio;

use crate::proc::{self, Failure, Workspace};

const TARGETS: [(&str, &[&str]); 5] =
    [("scene", &["gltf", "glb"]), ("settings", &["toml"]), ("environment", &["exr"]), ("part", &["strata"]), ("texture", &["png", "jpg", "jpeg"])];

pub fn run(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    let seconds = match user {
        [] => 60,
        [flag, n] if flag == "--seconds" => n.parse().map_err(|_| Failure::new(format!("--seconds takes a whole number, not {n:?}"), 2))?,
        other => return Err(Failure::new(format!("fuzz takes [--seconds N], not {other:?}"), 2)),
    };
    let probe = proc::command("cargo").args(["+nightly", "fuzz", "--version"]).stdout(Stdio::null()).stderr(Stdio::null()).status();
    if !probe.is_ok_and(|s| s.success()) {
        return Err(Failure::new("fuzzing needs a nightly toolchain and cargo-fuzz: `rustup toolchain install nightly && cargo +nightly install cargo-fuzz`", 1));
    }
    let fuzz = ws.root.join("fuzz");
    for (target, extensions) in TARGETS {
        let corpus = fuzz.join("corpus").join(target);
        seed(&corpus, &[ws.root.join("scenes"), ws.root.join("fuzz/seeds"), ws.root.join("../shared/gltf-samples")], extensions)?;
        if target == "part" {
            seed_part(ws, &corpus)?;
        }
        let output = proc::command("cargo")
            .args(["+nightly", "fuzz", "run", target])
            .arg(&corpus)
            .args(["--", &format!("-max_total_time={seconds}"), "-rss_limit_mb=4096", "-max_len=1048576"])
            .current_dir(&fuzz)
            .stderr(Stdio::piped())
            .output()
            .map_err(|e| Failure::new(format!("cargo fuzz run {target}: {e}"), 1))?;
        let log = String::from_utf8_lossy(&output.stderr);
        let runs = log.lines().rev().find_map(|l| l.strip_prefix("Done ").and_then(|r| r.split(' ').next())).unwrap_or("?");
        if !output.status.success() {
            let tail: Vec<&str> = log.lines().rev().take(30).collect::<Vec<_>>().into_iter().rev().collect();
            let what = match log.lines().find_map(|l| l.split("Test unit written to ").nth(1)) {
                Some(artifact) => format!("fuzz target {target} found a crash: {artifact}"),
                None => format!("cargo fuzz run {target} failed"),
            };
            return Err(Failure::new(format!("{what}\n{}", tail.join("\n")), 1));
        }
        println!("xtask: fuzz target {target}: {runs} executions in {seconds} s, no crash (corpus {})", corpus.display());
    }
    Ok(())
}

/// A small part (4x4, samples 0..2) rendered into the part target's corpus.
fn seed_part(ws: &Workspace, corpus: &Path) -> Result<(), Failure> {
    ws.build_strata()?;
    let image = corpus.join("seed-part.exr");
    let mut render = ws.strata();
    render.args(["render", "--device", "cpu", "--width", "4", "--height", "4", "--spp", "2", "--samples-from", "0", "--samples-to", "2", "--quiet", "-o"]).arg(&image);
    proc::run_step("a part for the corpus", &mut render)?;
    let _ = (std::fs::remove_file(&image), std::fs::remove_file(image.with_extension("png")));
    Ok(())
}

/// Copies every file with one of `extensions` under `roots` into `corpus` (once).
fn seed(corpus: &Path, roots: &[PathBuf], extensions: &[&str]) -> Result<(), Failure> {
    std::fs::create_dir_all(corpus).map_err(|e| Failure::new(format!("{}: {e}", corpus.display()), 1))?;
    let mut stack: Vec<PathBuf> = roots.to_vec();
    while let Some(dir) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().and_then(|e| e.to_str()).is_some_and(|e| extensions.contains(&e)) {
                let name = format!("seed-{}", path.file_name().unwrap_or_default().to_string_lossy());
                let _ = std::fs::copy(&path, corpus.join(name));
            }
        }
    }
    Ok(())
}
