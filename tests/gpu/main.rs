//! GPU tests: the WGSL wavefront on whatever adapter is found (lavapipe in CI), held against the
//! CPU reference. With no adapter they are skipped, except where CI=true or STRATA_REQUIRE_GPU=1,
//! where they fail.

#[path = "../common/mod.rs"]
mod common;

mod bsdf;
mod distribution;
mod effects;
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
            let required = ["CI", "STRATA_REQUIRE_GPU"].iter().any(|v| std::env::var(v).is_ok_and(|x| x == "true" || x == "1"));
            if required {
                panic!("a GPU adapter is required here (CI=true or STRATA_REQUIRE_GPU=1): {e}");
            }
            eprintln!("skipped: {e}");
            None
        }
    }
}
