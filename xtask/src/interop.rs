//! EXR interoperability check: strata's EXR must be readable by the reference OpenEXR library and agree
//! with the PNG preview written beside it. Run by `cargo xtask test` after the suite passes.
//!
//! The reader is PyPI's `OpenEXR` (3.x API) with numpy, in a venv at `<target>/xtask/venv`; the check
//! itself is `xtask/exr_check.py`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::proc::{self, Failure, Workspace};

/// Set to anything but "" or "0" to skip this check.
pub const ENV_SKIP: &str = "STRATA_SKIP_EXR_CHECK";
/// The Python that creates the venv (default: python3, else python, on PATH).
pub const ENV_PYTHON: &str = "STRATA_PYTHON";

/// What pip installs: the 3.x bindings have the `OpenEXR.File` API the check uses (3.3 introduced it).
const REQUIREMENTS: [&str; 2] = ["OpenEXR>=3.3,<4", "numpy"];
const PROBE: &str =
    "import OpenEXR, numpy; OpenEXR.File; print(OpenEXR.__version__, numpy.__version__)";

const SCENE: &str = "scenes/cornell-box.gltf";
const WIDTH: u32 = 64;
const HEIGHT: u32 = 48;
const SPP: u32 = 4;

pub fn skip_requested() -> bool {
    std::env::var_os(ENV_SKIP).is_some_and(|v| !v.is_empty() && v != "0")
}

fn skip_hint() -> String {
    format!("to skip this check explicitly, run `{ENV_SKIP}=1 cargo xtask test`")
}

pub fn run(ws: &Workspace) -> Result<(), Failure> {
    println!("xtask: EXR interoperability check");
    if skip_requested() {
        println!("xtask: EXR interoperability check SKIPPED ({ENV_SKIP} is set)");
        return Ok(());
    }
    let python = ensure_venv(&ws.target.join("xtask").join("venv"))?;

    let dir = ws.target.join("xtask").join("interop");
    std::fs::create_dir_all(&dir).map_err(|e| {
        Failure::new(
            format!(
                "EXR interoperability check: cannot create {}: {e}",
                dir.display()
            ),
            1,
        )
    })?;
    let exr = dir.join("cornell.exr");
    let png = dir.join("cornell.png");
    for stale in [&exr, &png] {
        let _ = std::fs::remove_file(stale);
    }

    let (w, h, spp) = (WIDTH.to_string(), HEIGHT.to_string(), SPP.to_string());
    proc::run_step(
        "strata render (EXR interoperability image)",
        ws.strata()
            .args([
                "render", SCENE, "--spp", &spp, "--width", &w, "--height", &h, "--quiet", "-o",
            ])
            .arg(&exr),
    )?;
    for (what, p) in [("EXR", &exr), ("PNG preview", &png)] {
        if !p.is_file() {
            return Err(Failure::new(
                format!(
                    "EXR interoperability check: `strata render -o {}` wrote no {what} at {}",
                    exr.display(),
                    p.display()
                ),
                1,
            ));
        }
    }

    let script = ws.root.join("xtask").join("exr_check.py");
    proc::run_step(
        "EXR interoperability check (xtask/exr_check.py)",
        proc::command(&python)
            .arg(&script)
            .arg("--exr")
            .arg(&exr)
            .arg("--png")
            .arg(&png)
            .args(["--width", &w, "--height", &h])
            .current_dir(&ws.root),
    )
}

fn venv_python(venv: &Path) -> PathBuf {
    if cfg!(windows) {
        venv.join("Scripts").join("python.exe")
    } else {
        venv.join("bin").join("python")
    }
}

fn base_python() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os(ENV_PYTHON).filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    proc::on_path("python3").or_else(|| proc::on_path("python"))
}

/// Runs `python -c PROBE` quietly; Some(versions) when OpenEXR and numpy import.
fn probe(python: &Path) -> Option<String> {
    let out = Command::new(python)
        .args(["-c", PROBE])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn runs(python: &Path) -> bool {
    Command::new(python)
        .args(["-c", "import sys"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The venv's python with OpenEXR and numpy importable: creates the venv and pip-installs only when needed.
fn ensure_venv(venv: &Path) -> Result<PathBuf, Failure> {
    let python = venv_python(venv);
    let present = python.symlink_metadata().is_ok();
    if (present && !runs(&python)) || (!present && venv.exists()) {
        // A venv whose interpreter moved or vanished, or a half-made one: start over.
        println!(
            "xtask: the venv at {} is broken; recreating it",
            venv.display()
        );
        let _ = std::fs::remove_dir_all(venv);
    }
    if !python.exists() {
        let base = base_python().ok_or_else(|| {
            Failure::new(
                format!("EXR interoperability check: no python3 on PATH to create the venv at {} (or set {ENV_PYTHON}); {}", venv.display(), skip_hint()),
                1,
            )
        })?;
        proc::run_step("python3 -m venv", proc::command(&base).arg("-m").arg("venv").arg(venv).stdin(Stdio::null())).map_err(|e| {
            Failure::new(
                format!(
                    "EXR interoperability check: could not create a Python venv at {}: {} (on Debian, `apt-get install python3-venv` provides venv); {}",
                    venv.display(),
                    e.message,
                    skip_hint()
                ),
                e.code,
            )
        })?;
    }
    if let Some(v) = probe(&python) {
        println!(
            "xtask: using OpenEXR and numpy ({v}) from {}",
            venv.display()
        );
        return Ok(python);
    }
    println!(
        "xtask: installing {} into {}",
        REQUIREMENTS.join(" "),
        venv.display()
    );
    proc::run_step(
        "pip install OpenEXR numpy",
        proc::command(&python)
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--no-input"])
            .args(REQUIREMENTS)
            .stdin(Stdio::null()),
    )
    .map_err(|e| {
        Failure::new(
            format!(
                "EXR interoperability check: pip could not install {} into {}: {} (no network to PyPI?); {}",
                REQUIREMENTS.join(" "),
                venv.display(),
                e.message,
                skip_hint()
            ),
            e.code,
        )
    })?;
    match probe(&python) {
        Some(v) => {
            println!("xtask: installed OpenEXR and numpy ({v})");
            Ok(python)
        }
        None => Err(Failure::new(
            format!(
                "EXR interoperability check: pip installed {} but `import OpenEXR, numpy` still fails in {}; {}",
                REQUIREMENTS.join(" "),
                venv.display(),
                skip_hint()
            ),
            1,
        )),
    }
}
