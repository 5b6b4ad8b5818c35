//! A render that survives its process: resumed from a checkpoint where one is given, pass after
//! pass until done or stopped, its film written to a part file (`render::part`) every so often
//! and at the end where asked. A device that fails leaves the last checkpoint whole, and the
//! error says how to go on from it.

use super::part::{Part, PartError};
use super::{Progress, RenderError, RenderOutput, Renderer, region::Region};
use crate::device_data::scene_data::SceneData;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Where and when the film is written.
#[derive(Clone, Debug)]
pub struct Checkpoints {
    /// The part file (`OUT.strata`), written atomically: a crash while writing keeps the last one.
    pub path: PathBuf,
    /// Written this often while the render runs (None: never in between).
    pub every: Option<Duration>,
    /// Written once more when the render ends or is stopped.
    pub at_end: bool,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error(transparent)]
    Part(#[from] PartError),
    #[error("{}: a checkpoint of another scene or other settings:\n  {theirs}\nagainst this render's\n  {ours}", path.display())]
    OtherRender { path: PathBuf, theirs: String, ours: String },
    #[error("{}: {source}", path.display())]
    Resume { path: PathBuf, source: RenderError },
    #[error(transparent)]
    Render(#[from] RenderError),
    /// The render failed after a checkpoint was written: that checkpoint is what is left.
    #[error("{source}\nthe last checkpoint, {} ({spp} spp), is whole: continue with the same command and --resume {}", path.display(), path.display())]
    AfterCheckpoint { source: RenderError, path: PathBuf, spp: u32 },
}

/// Goes on from the checkpoint at `path`, which must be of this render: `provenance` identifies
/// it (`part::provenance`). The samples per pixel the checkpoint held, and a note where its
/// file has no checksum.
pub fn resume(renderer: &mut Renderer<&SceneData>, provenance: &str, path: &Path) -> Result<(u32, Option<String>), CheckpointError> {
    let (checkpoint, note) = Part::read_noting(path)?;
    if checkpoint.header.provenance != provenance {
        return Err(CheckpointError::OtherRender { path: path.to_path_buf(), theirs: checkpoint.header.provenance, ours: provenance.to_string() });
    }
    renderer.resume(&checkpoint).map_err(|source| CheckpointError::Resume { path: path.to_path_buf(), source })?;
    Ok((checkpoint.header.end_sample - checkpoint.header.first_sample, note))
}

/// Runs `renderer` to its end, or until `stop` is set (between passes), calling `progress`
/// after each pass and writing `checkpoints`. The output, and the squares or leaves each pixel
/// was split into (the refining modes).
pub fn run(
    mut renderer: Renderer<&SceneData>,
    provenance: &str,
    checkpoints: Option<&Checkpoints>,
    stop: &AtomicBool,
    mut progress: impl FnMut(&Progress),
) -> Result<(RenderOutput, Option<Vec<Region>>), CheckpointError> {
    let write = |renderer: &Renderer<&SceneData>, checkpoints: &Checkpoints| -> Result<(), CheckpointError> { Ok(renderer.part(provenance)?.write(&checkpoints.path)?) };
    let mut last_checkpoint = Instant::now();
    // Where the device fails (lost, out of memory), the checkpoint last written is what is left.
    let mut checkpointed: Option<u32> = None;
    loop {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        let more = renderer.pass().map_err(|source| match (checkpointed, checkpoints) {
            (Some(spp), Some(c)) => CheckpointError::AfterCheckpoint { source, path: c.path.clone(), spp },
            _ => CheckpointError::Render(source),
        })?;
        if !more {
            break;
        }
        progress(&renderer.progress());
        if let Some(c) = checkpoints.filter(|c| c.every.is_some_and(|every| last_checkpoint.elapsed() >= every)) {
            write(&renderer, c)?;
            checkpointed = Some(renderer.progress().spp);
            last_checkpoint = Instant::now();
        }
    }
    if let Some(c) = checkpoints.filter(|c| c.at_end) {
        write(&renderer, c)?;
    }
    let regions = renderer.regions();
    Ok((renderer.finish()?, regions))
}
