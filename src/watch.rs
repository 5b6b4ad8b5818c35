//! `strata render --watch`: a progressive render that keeps running while its shaders, scene and
//! settings files change. A change to a shader recomposes, validates (naga, on the host) and
//! recreates every pipeline whose source includes the file, inside wgpu error scopes, and swaps
//! them in only if all of that succeeds; the render then starts again from no samples. A change
//! to the scene or its settings reloads the scene (BVH and all) the same way. Whatever fails
//! leaves the old pipelines or scene rendering, and says where. The image is rewritten every few
//! seconds and once more when the session stops.

use crate::gpu::GpuContext;
use crate::gpu::shader::ShaderFiles;
use crate::image::{write_exr_layers, write_png};
use crate::render::job::Job;
use crate::render::settings::Settings;
use crate::device_data::scene_data::SceneData;
use crate::render::{Device, Progress, RenderOutput, RenderSettings, Renderer};
use notify::Watcher;
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Events closer together than this are one change: an editor's save is a burst (write a
/// temporary file, rename it over the old one, set its times).
pub const QUIET: Duration = Duration::from_millis(150);
/// The most paths one batch traces while watching, so a pass (and a change's first image) takes
/// a fraction of a second even on lavapipe.
pub const WATCH_PATHS_PER_BATCH: u32 = 1 << 18;

#[derive(Clone, Debug)]
pub struct WatchSettings {
    /// As given to `strata render`: a glTF or settings file; None for the built-in Cornell box.
    pub scene: Option<PathBuf>,
    pub flags: Settings,
    /// The shader folder rendered from, and watched.
    pub shaders: PathBuf,
    pub device: Device,
    pub exr: PathBuf,
    pub png: PathBuf,
    pub write_every: Duration,
}

/// What a session reports as it happens.
#[derive(Clone, Debug)]
pub enum WatchEvent {
    Pass(Progress),
    /// Pipelines recreated from the changed shader files; the render started again.
    ShadersReloaded { pipelines: usize, took: Duration, files: Vec<String> },
    /// The scene and settings read again; the render started again.
    SceneReloaded { took: Duration },
    /// A reload that failed; the old pipelines or scene keep rendering.
    ReloadFailed(String),
    /// What a (re)loaded scene wants the user to know.
    Note(String),
    /// The image files were rewritten at this many samples per pixel.
    Wrote { spp: u32 },
}

/// What changed since the last reload, gathered until the files have been quiet for `QUIET`.
#[derive(Default)]
struct Pending {
    shaders: BTreeSet<String>,
    scene: bool,
    last_event: Option<Instant>,
}

impl Pending {
    fn note(&mut self, at: Instant) {
        self.last_event = Some(at);
    }

    /// How long until the files have been quiet for `QUIET` (zero: reload now); None when nothing
    /// changed.
    fn wait(&self, now: Instant) -> Option<Duration> {
        self.last_event.map(|t| QUIET.saturating_sub(now.saturating_duration_since(t)))
    }
}

/// The files a session watches: the shader folder, and the scene's files (settings, glTF, and
/// the glTF's buffers and images).
struct Watched {
    shaders: PathBuf,
    scene_files: Vec<PathBuf>,
    /// The content each shader file had when its pipelines were last made (by hash): a save that
    /// changes nothing, or undoes a broken edit, reloads nothing.
    loaded: HashMap<String, u64>,
}

impl Watched {
    /// Sorts one file-system event into `pending`.
    fn classify(&self, event: notify::Event, pending: &mut Pending) {
        use notify::EventKind;
        if !matches!(event.kind, EventKind::Create(_) | EventKind::Modify(_) | EventKind::Remove(_)) {
            return;
        }
        for path in event.paths {
            let path = absolute(&path);
            if let Ok(relative) = path.strip_prefix(&self.shaders) {
                let name = relative.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/");
                if name.ends_with(".wgsl") {
                    pending.shaders.insert(name);
                    pending.note(Instant::now());
                }
            } else if self.scene_files.contains(&path) {
                pending.scene = true;
                pending.note(Instant::now());
            }
        }
    }

    fn content_hash(&self, name: &str) -> Option<u64> {
        std::fs::read(self.shaders.join(name)).ok().map(|bytes| crate::render::job::content_hash(&bytes, crate::render::job::HASH_START))
    }

    /// The files whose content is not what the pipelines were made of: of those just changed,
    /// and of those changed before in a reload that failed.
    fn dirty(&self, changed: BTreeSet<String>) -> Vec<String> {
        let differs = |name: &String| self.content_hash(name) != self.loaded.get(name).copied();
        changed.into_iter().chain(self.loaded.keys().cloned()).collect::<BTreeSet<_>>().into_iter().filter(differs).collect()
    }

    /// Every shader file's content as the pipelines now have it.
    fn record_loaded(&mut self) {
        let files = ShaderFiles::Directory(self.shaders.clone());
        let names: BTreeSet<String> = crate::gpu::shader::entry_files(&files).iter().flat_map(|entry| crate::gpu::shader::compose(&files, entry).map(|c| c.files).unwrap_or_default()).collect();
        self.loaded = names.into_iter().filter_map(|name| Some((name.clone(), self.content_hash(&name)?))).collect();
    }
}

/// A path made absolute with its folder resolved (the file itself may be gone: a rename's source).
fn absolute(path: &Path) -> PathBuf {
    match (path.parent().and_then(|p| p.canonicalize().ok()), path.file_name()) {
        (Some(parent), Some(name)) => parent.join(name),
        _ => path.to_path_buf(),
    }
}

/// Runs a watch session until `stop` is set; writes the image a last time and returns it.
/// Errors only where the session cannot start (a scene or shader that fails at the outset, a
/// folder that cannot be watched) or the device fails while rendering.
/// Why watching stopped: a file that cannot be watched or read, or a render or image that failed
/// (a reload's errors are reported, `WatchEvent::ReloadFailed`, and the render goes on).
#[derive(Debug, thiserror::Error)]
pub enum WatchError {
    #[error("{}: cannot watch: {source}", path.display())]
    Watch { path: PathBuf, source: notify::Error },
    #[error("{}: cannot read the shader folder: {source}", path.display())]
    Shaders { path: PathBuf, source: std::io::Error },
    #[error(transparent)]
    Scene(#[from] crate::scene::SceneError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error(transparent)]
    Image(#[from] crate::image::ImageError),
}

pub fn run(settings: &WatchSettings, context: Option<&GpuContext>, stop: &AtomicBool, mut report: impl FnMut(WatchEvent)) -> Result<RenderOutput, WatchError> {
    let shaders = settings.shaders.canonicalize().map_err(|source| WatchError::Shaders { path: settings.shaders.clone(), source })?;
    let (sender, events) = mpsc::channel();
    let mut watcher = notify::recommended_watcher(move |event| {
        let _ = sender.send(event);
    })
    .map_err(|source| WatchError::Watch { path: shaders.clone(), source })?;
    watcher.watch(&shaders, notify::RecursiveMode::Recursive).map_err(|source| WatchError::Watch { path: shaders.clone(), source })?;
    let job = prepare(settings, &mut report)?;
    let files = ShaderFiles::Directory(shaders.clone());
    let mut watched = Watched { shaders, scene_files: Vec::new(), loaded: HashMap::new() };
    watch_scene(&mut watcher, &mut watched, &job.files)?;
    watched.record_loaded();
    let start = |job: Job| {
        let render_settings = RenderSettings { paths_per_batch: job.settings.paths_per_batch.min(WATCH_PATHS_PER_BATCH), shaders: files.clone(), ..job.settings };
        Renderer::new(job.data, &render_settings, settings.device, context)
    };
    let mut renderer: Renderer<SceneData> = start(job)?;
    let mut pending = Pending::default();
    let mut last_write = Instant::now();
    let mut written_spp = 0;
    while !stop.load(Ordering::Relaxed) {
        while let Ok(event) = events.try_recv() {
            if let Ok(event) = event {
                watched.classify(event, &mut pending);
            }
        }
        // A burst of events is one change: wait it out (the render pauses at most QUIET).
        let wait = pending.wait(Instant::now());
        if let Some(wait) = wait
            && !wait.is_zero()
        {
            if let Ok(Ok(event)) = events.recv_timeout(wait) {
                watched.classify(event, &mut pending);
            }
            continue;
        }
        if wait.is_some() {
            let Pending { shaders: changed, scene, .. } = std::mem::take(&mut pending);
            let reload_start = Instant::now();
            if scene {
                // The scene again, with the shaders as they are now.
                let reloaded = prepare(settings, &mut report).and_then(|job| {
                    let files = job.files.clone();
                    Ok((start(job)?, files))
                });
                match reloaded {
                    Ok((next, files)) => {
                        renderer = next;
                        written_spp = 0;
                        // The settings may name another glTF file; the pipelines are the shaders' of now.
                        watch_scene(&mut watcher, &mut watched, &files)?;
                        watched.record_loaded();
                        report(WatchEvent::SceneReloaded { took: reload_start.elapsed() });
                    }
                    Err(e) => report(WatchEvent::ReloadFailed(e.to_string())),
                }
            } else {
                let dirty = watched.dirty(changed);
                if !dirty.is_empty() {
                    match renderer.reload_shaders(&dirty) {
                        Ok(pipelines) => {
                            watched.record_loaded();
                            written_spp = 0;
                            report(WatchEvent::ShadersReloaded { pipelines, took: reload_start.elapsed(), files: dirty });
                        }
                        Err(e) => report(WatchEvent::ReloadFailed(e.to_string())),
                    }
                }
            }
        }
        let rendered = renderer.pass()?;
        if rendered {
            report(WatchEvent::Pass(renderer.progress()));
        }
        let spp = renderer.progress().spp;
        // Every few seconds while it converges, and once when it has.
        if spp != written_spp && (last_write.elapsed() >= settings.write_every || !rendered) {
            write_image(&renderer, settings)?;
            (last_write, written_spp) = (Instant::now(), spp);
            report(WatchEvent::Wrote { spp });
        }
        if !rendered {
            // Converged: wait for a change.
            if let Ok(Ok(event)) = events.recv_timeout(Duration::from_millis(50)) {
                watched.classify(event, &mut pending);
            }
        }
    }
    write_image(&renderer, settings)?;
    report(WatchEvent::Wrote { spp: renderer.progress().spp });
    Ok(renderer.finish()?)
}

fn prepare(settings: &WatchSettings, report: &mut impl FnMut(WatchEvent)) -> Result<Job, WatchError> {
    let job = Job::prepare(settings.scene.as_deref(), &settings.flags)?;
    for note in job.warnings.iter().chain(&job.notes) {
        report(WatchEvent::Note(note.clone()));
    }
    Ok(job)
}

/// Watches the folders of the scene's files (`Job::files`; editors replace a file by renaming
/// another over it, which a watch on the file itself would lose).
fn watch_scene(watcher: &mut impl Watcher, watched: &mut Watched, scene_files: &[PathBuf]) -> Result<(), WatchError> {
    let files: BTreeSet<PathBuf> = scene_files.iter().map(|f| absolute(f)).collect();
    for folder in files.iter().filter_map(|f| f.parent()).collect::<BTreeSet<_>>() {
        watcher.watch(folder, notify::RecursiveMode::NonRecursive).map_err(|source| WatchError::Watch { path: folder.to_path_buf(), source })?;
    }
    watched.scene_files = files.into_iter().collect();
    Ok(())
}

fn write_image(renderer: &Renderer<SceneData>, settings: &WatchSettings) -> Result<(), WatchError> {
    let film = renderer.film()?;
    let image = crate::device_data::film::film_image(renderer.settings().width, renderer.settings().height, &film);
    write_exr_layers(&settings.exr, &image, &[], &crate::device_data::film::film_attributes(&film, None))?;
    Ok(write_png(&settings.png, &image)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Editor saves come as bursts of events milliseconds apart: one reload, QUIET after the last.
    #[test]
    fn a_burst_of_events_is_one_change_once_the_files_are_quiet() {
        let t0 = Instant::now();
        let ms = |n: u64| t0 + Duration::from_millis(n);
        let mut pending = Pending::default();
        assert_eq!(pending.wait(t0), None, "nothing changed");
        for at in [0, 3, 40, 90] {
            pending.note(ms(at));
            assert_eq!(pending.wait(ms(at)), Some(QUIET), "a new event starts the quiet period again");
        }
        assert_eq!(pending.wait(ms(90 + 100)), Some(QUIET - Duration::from_millis(100)));
        assert_eq!(pending.wait(ms(90) + QUIET), Some(Duration::ZERO), "quiet: reload");
    }
}
