//! What measures and shows Strata rather than renders with it: the bench's parts, the
//! convergence report, the effect variants both use, the scene exported for Mitsuba 3 and
//! Embree's tutorials run beside it, and the pictures of samplers and warps.

pub mod bench;
pub mod effects;
pub mod peer;
pub mod pictures;
pub mod report;

use std::path::{Path, PathBuf};

/// Why a measurement could not be made.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Image(#[from] crate::image::ImageError),
    /// A file or folder the lab reads or writes.
    #[error("{}: {source}", path.display())]
    File { path: PathBuf, source: std::io::Error },
    /// Another program (Mitsuba's Python, Embree's tools, a strata child process) failed, or
    /// printed nothing the lab can read.
    #[error("{program}: {message}")]
    Program { program: String, message: String },
    /// What the measurement cannot use: a scene the Mitsuba export or the furnace's exact answer
    /// cannot carry, a folder that holds no shaders.
    #[error("{0}")]
    Unsuitable(String),
}

/// `map_err` for a file's I/O error.
pub fn file_error(path: &Path) -> impl FnOnce(std::io::Error) -> LabError + '_ {
    move |source| LabError::File { path: path.to_path_buf(), source }
}

fn program_error(program: impl std::fmt::Display, message: impl Into<String>) -> LabError {
    LabError::Program { program: program.to_string(), message: message.into() }
}
