//! GPU tests: the WGSL wavefront on whatever adapter is found (lavapipe in CI), held against the
//! CPU reference. With no adapter they are skipped, except where CI or STRATA_REQUIRE_GPU is set
//! (to anything but nothing, 0 or false, as CI systems set CI), where they fail.

#[path = "../common/mod.rs"]
mod common;

mod bsdf;
mod distribution;
mod effects;
mod examples;
mod equivalence;
mod film;
mod hard_platform;
mod intersect;
mod refine;
mod render;
mod report;
mod tiles;
mod warps;
mod watch;

use strata::gpu::GpuContext;

/// The device, or None (test skipped) where no GPU is required.
pub fn context() -> Option<GpuContext> {
    match GpuContext::new() {
        Ok(c) => Some(c),
        Err(e) => {
            let required = ["CI", "STRATA_REQUIRE_GPU"].iter().any(|v| std::env::var(v).is_ok_and(|x| is_set(&x)));
            if required {
                panic!("a GPU adapter is required here (CI or STRATA_REQUIRE_GPU is set): {e}");
            }
            eprintln!("skipped: {e}");
            None
        }
    }
}

/// Whether an environment variable like CI says yes: any value but nothing, 0 or false (in any
/// case), as CI systems set it (true, TRUE, yes, 1, a build number).
fn is_set(value: &str) -> bool {
    !matches!(value.trim().to_ascii_lowercase().as_str(), "" | "0" | "false")
}

#[test]
fn the_ci_variable_is_read_as_ci_systems_set_it() {
    for yes in ["true", "TRUE", "True", "yes", "1", "on", "12345"] {
        assert!(is_set(yes), "{yes:?}");
    }
    for no in ["", " ", "0", "false", "FALSE", "False"] {
        assert!(!is_set(no), "{no:?}");
    }
}
