//! Python virtual environments of xtask's own (under the target directory), made and filled by
//! pip only when their requirements do not import yet.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::proc::{self, Failure};

/// The Python that creates a venv (default: python3, else python, on PATH).
pub const ENV_PYTHON: &str = "STRATA_PYTHON";

pub struct Venv {
    pub path: PathBuf,
    pub requirements: &'static [&'static str],
    /// Python code that imports the requirements and prints their versions.
    pub probe: &'static str,
    /// What needs it, for messages.
    pub purpose: &'static str,
    /// How to do without it, appended to errors.
    pub hint: String,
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

/// Runs `python -c probe` quietly; Some(versions) when the requirements import.
fn probe(python: &Path, code: &str) -> Option<String> {
    let out = Command::new(python)
        .args(["-c", code])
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

impl Venv {
    /// The venv's python with the requirements importable: creates the venv and pip-installs only when needed.
    pub fn ensure(&self) -> Result<PathBuf, Failure> {
        let venv = &self.path;
        let (purpose, hint) = (self.purpose, &self.hint);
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
                format!("{purpose}: no python3 on PATH to create the venv at {} (or set {ENV_PYTHON}); {}", venv.display(), hint),
                1,
            )
        })?;
            proc::run_step("python3 -m venv", proc::command(&base).arg("-m").arg("venv").arg(venv).stdin(Stdio::null())).map_err(|e| {
            Failure::new(
                format!(
                    "{purpose}: could not create a Python venv at {}: {} (on Debian, `apt-get install python3-venv` provides venv); {}",
                    venv.display(),
                    e.message,
                    hint
                ),
                e.code,
            )
        })?;
        }
        if let Some(v) = probe(&python, self.probe) {
            println!(
                "xtask: using {} ({v}) from {}",
                self.requirements.join(" "),
                venv.display()
            );
            return Ok(python);
        }
        println!(
            "xtask: installing {} into {}",
            self.requirements.join(" "),
            venv.display()
        );
        proc::run_step(
            &format!("pip install {}", self.requirements.join(" ")),
            proc::command(&python)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                    "--no-input",
                ])
                .args(self.requirements)
                .stdin(Stdio::null()),
        )
        .map_err(|e| {
            Failure::new(
                format!(
                    "{purpose}: pip could not install {} into {}: {} (no network to PyPI?); {}",
                    self.requirements.join(" "),
                    venv.display(),
                    e.message,
                    hint
                ),
                e.code,
            )
        })?;
        match probe(&python, self.probe) {
            Some(v) => {
                println!("xtask: installed {} ({v})", self.requirements.join(" "));
                Ok(python)
            }
            None => Err(Failure::new(
                format!(
                    "{purpose}: pip installed {} but still does not import in {}; {}",
                    self.requirements.join(" "),
                    venv.display(),
                    hint
                ),
                1,
            )),
        }
    }
}
