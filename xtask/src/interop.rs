//! EXR interoperability check: strata's EXR must be readable by the reference OpenEXR library and agree
//! with the PNG preview written beside it. Run by `cargo xtask test` after the suite passes.
//!
//! The reader is PyPI's `OpenEXR` (3.x API) with numpy, in a venv at `<target>/xtask/venv`; the check
//! itself is `xtask/exr_check.py`.

use crate::proc::{self, Failure, Workspace};
use crate::venv::Venv;

/// Set to anything but "" or "0" to skip this check.
pub const ENV_SKIP: &str = "STRATA_SKIP_EXR_CHECK";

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
    let venv = Venv { path: ws.target.join("xtask").join("venv"), requirements: &REQUIREMENTS, probe: PROBE, purpose: "EXR interoperability check", hint: skip_hint() };
    let python = venv.ensure()?;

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
