//! `cargo xtask bench --peer mitsuba`: Mitsuba 3 in a venv of its own, and an LLVM shared library
//! for its llvm_ad_rgb variant (Dr.Jit loads one at run time, from DRJIT_LIBLLVM_PATH).

use std::path::PathBuf;

use crate::proc::{self, Failure, Workspace};
use crate::venv::Venv;

const REQUIREMENTS: [&str; 1] = ["mitsuba>=3.9,<4"];
const PROBE: &str = "import mitsuba; print(mitsuba.__version__)";
/// Where Debian puts the libraries Dr.Jit can use, newest first.
const LLVM_LIBRARIES: [&str; 4] = [
    "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
    "/usr/lib/x86_64-linux-gnu/libLLVM-18.so",
    "/usr/lib/x86_64-linux-gnu/libLLVM-17.so",
    "/usr/lib/x86_64-linux-gnu/libLLVM-16.so",
];

pub struct Setup {
    pub python: PathBuf,
    /// None: the llvm variant reports itself unavailable, the scalar one still runs.
    pub llvm: Option<PathBuf>,
}

/// Takes `--peer mitsuba` out of the bench's arguments.
pub fn split_args(user: &[String]) -> Result<(bool, Vec<String>), Failure> {
    let mut rest = Vec::new();
    let mut peer = false;
    let mut args = user.iter();
    while let Some(a) = args.next() {
        if a == "--peer" || a.starts_with("--peer=") {
            let name = a
                .strip_prefix("--peer=")
                .map(str::to_string)
                .or_else(|| args.next().cloned())
                .unwrap_or_default();
            if name != "mitsuba" {
                return Err(Failure::new(
                    format!("--peer: the one peer is `mitsuba`, not `{name}`"),
                    2,
                ));
            }
            peer = true;
        } else {
            rest.push(a.clone());
        }
    }
    Ok((peer, rest))
}

pub fn mitsuba(ws: &Workspace) -> Result<Setup, Failure> {
    let venv = Venv {
        path: ws.target.join("xtask").join("mitsuba"),
        requirements: &REQUIREMENTS,
        probe: PROBE,
        purpose: "the Mitsuba comparison",
        hint: "`cargo xtask bench` without --peer benches Strata alone".into(),
    };
    let python = venv.ensure()?;
    let found = || {
        std::env::var_os("DRJIT_LIBLLVM_PATH")
            .map(PathBuf::from)
            .or_else(|| {
                LLVM_LIBRARIES
                    .iter()
                    .map(PathBuf::from)
                    .find(|p| p.exists())
            })
    };
    if found().is_none() && crate::driver::is_root() && proc::on_path("apt-get").is_some() {
        let installed = proc::run_step(
            "apt-get install -y libllvm19",
            proc::command("apt-get").args(["install", "-y", "libllvm19"]),
        );
        if let Err(f) = installed {
            println!(
                "xtask: no LLVM library for Mitsuba's llvm variant: {}",
                f.message
            );
        }
    }
    let llvm = found();
    if llvm.is_none() {
        println!(
            "xtask: no LLVM library for Mitsuba's llvm_ad_rgb variant (install Debian's libllvm19, or set DRJIT_LIBLLVM_PATH); it will report itself unavailable"
        );
    }
    Ok(Setup { python, llvm })
}
