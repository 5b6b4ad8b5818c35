//! Hot reload, driven in-process on temporary copies of `shaders/` and of the furnace scene (whose
//! every pixel is 0.9375 at its max depth of 3): a syntax error is reported at its file and line
//! while the old pipelines keep rendering a valid image; the fix, with the sample weight doubled,
//! is in use within a bounded time and doubles the image; an editor's burst of writes reloads
//! once; a broken settings file leaves the old scene rendering, and its fix reloads the scene.

use strata::render::settings::{FilmSettings, Settings};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError, channel};
use std::time::{Duration, Instant};
use strata::render::Device;
use strata::watch::{WatchEvent, WatchSettings, run};

const FURNACE: f64 = 0.9375;
/// Long enough for a reload and a few passes on lavapipe, with room to spare.
const PATIENCE: Duration = Duration::from_secs(60);

fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_folder(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), target).unwrap();
        }
    }
}

/// Events until one satisfies `wanted` (returned last); a panic listing them after PATIENCE.
fn wait_for(events: &Receiver<WatchEvent>, what: &str, wanted: impl Fn(&WatchEvent) -> bool) -> Vec<WatchEvent> {
    let deadline = Instant::now() + PATIENCE;
    let mut seen = Vec::new();
    loop {
        match events.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
            Ok(event) => {
                let done = wanted(&event);
                seen.push(event);
                if done {
                    return seen;
                }
            }
            Err(RecvTimeoutError::Timeout | RecvTimeoutError::Disconnected) => {
                let last: Vec<&WatchEvent> = seen.iter().rev().take(10).collect();
                panic!("no {what} within {PATIENCE:?}; the last events: {last:?}")
            }
        }
    }
}

/// The image's mean once the next image has been written.
fn next_image_mean(events: &Receiver<WatchEvent>, exr: &Path) -> f64 {
    wait_for(events, "image written", |e| matches!(e, WatchEvent::Wrote { spp } if *spp >= 64));
    let image = strata::image::read_exr(exr).unwrap();
    assert!(image.pixels.iter().flatten().all(|x| x.is_finite()), "a valid image");
    image.mean()[0]
}

/// Writes `text` the way editors save: into a temporary file beside it, renamed over it.
fn save(path: &Path, text: &str) {
    let temporary = path.with_extension("wgsl.swp");
    std::fs::write(&temporary, text).unwrap();
    std::fs::rename(&temporary, path).unwrap();
}

#[test]
fn a_watch_session_reloads_what_changed_and_keeps_rendering_through_errors() {
    let Some(gpu) = crate::context() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("strata-watch-{}", std::process::id()));
    std::fs::remove_dir_all(&dir).ok();
    let shaders = dir.join("shaders");
    copy_folder(&root.join("shaders"), &shaders);
    std::fs::create_dir_all(dir.join("scene")).unwrap();
    for file in ["furnace.gltf", "furnace.toml"] {
        std::fs::copy(root.join("scenes").join(file), dir.join("scene").join(file)).unwrap();
    }
    let settings_file = dir.join("scene/furnace.toml");
    let settings = WatchSettings {
        scene: Some(settings_file.clone()),
        flags: Settings { film: FilmSettings { width: Some(16), height: Some(16), spp: Some(1 << 24), ..Default::default() }, ..Default::default() },
        shaders: shaders.clone(),
        device: Device::Gpu,
        exr: dir.join("out.exr"),
        png: dir.join("out.png"),
        write_every: Duration::from_millis(200),
    };
    let (sender, events) = channel();
    let stop = Arc::new(AtomicBool::new(false));
    let session = {
        let (settings, stop) = (settings.clone(), stop.clone());
        std::thread::spawn(move || run(&settings, Some(&gpu), &stop, |e| sender.send(e).unwrap()))
    };
    let mean = next_image_mean(&events, &settings.exr);
    assert!((mean / FURNACE - 1.0).abs() < 0.05, "the furnace renders {mean}, not {FURNACE}");

    // (1) A syntax error: named at its file and line; the old pipelines render on.
    let accumulate: PathBuf = shaders.join("wavefront/accumulate.wgsl");
    let original = std::fs::read_to_string(&accumulate).unwrap();
    let weight_line = "let x = paths[path].radiance_time.xyz * paths[path].throughput_filter.w;";
    let line = original.lines().position(|l| l.trim() == weight_line).expect("accumulate.wgsl weighs each sample") + 1;
    save(&accumulate, &original.replace(weight_line, "let x = paths[path].radiance_time.xyz * paths[path].throughput_filter.w * oops;"));
    let seen = wait_for(&events, "reload error", |e| matches!(e, WatchEvent::ReloadFailed(_)));
    let Some(WatchEvent::ReloadFailed(message)) = seen.last() else { unreachable!() };
    // Named by the file that was read (the temporary copy), at its line.
    let read = shaders.canonicalize().unwrap().join("wavefront/accumulate.wgsl");
    assert!(message.contains(&format!("{}:{line}:", read.display())) && message.contains("oops"), "{message}");
    wait_for(&events, "a pass after the error", |e| matches!(e, WatchEvent::Pass(_)));
    let mean = next_image_mean(&events, &settings.exr);
    assert!((mean / FURNACE - 1.0).abs() < 0.05, "after the error the old pipelines render {mean}, not {FURNACE}");

    // (2) The fix, with every sample weighed twice: reloaded, and the image doubles.
    save(&accumulate, &original.replace(weight_line, "let x = paths[path].radiance_time.xyz * paths[path].throughput_filter.w * 2.0;"));
    let seen = wait_for(&events, "reload", |e| matches!(e, WatchEvent::ShadersReloaded { .. }));
    let Some(WatchEvent::ShadersReloaded { pipelines, files, .. }) = seen.last() else { unreachable!() };
    assert_eq!((*pipelines, files.as_slice()), (1, ["wavefront/accumulate.wgsl".to_string()].as_slice()), "only the accumulate stage includes the file");
    let mean = next_image_mean(&events, &settings.exr);
    assert!((mean / (2.0 * FURNACE) - 1.0).abs() < 0.05, "the new pipeline renders {mean}, not {}", 2.0 * FURNACE);

    // (3) A burst of saves (each a different comment) reloads once.
    for i in 0..5 {
        save(&accumulate, &format!("{}// save {i}\n", original));
    }
    let seen = wait_for(&events, "reload", |e| matches!(e, WatchEvent::ShadersReloaded { .. }));
    let deadline = Instant::now() + Duration::from_secs(2);
    let mut reloads = seen.iter().filter(|e| matches!(e, WatchEvent::ShadersReloaded { .. })).count();
    while let Ok(event) = events.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
        reloads += matches!(event, WatchEvent::ShadersReloaded { .. }) as usize;
    }
    assert_eq!(reloads, 1, "five saves in a burst");
    let mean = next_image_mean(&events, &settings.exr);
    assert!((mean / FURNACE - 1.0).abs() < 0.05, "back to the original weight: {mean}");

    // (4) A broken settings file names itself and the key; the old scene renders on; fixed, the
    // scene reloads (at a new size).
    let good = std::fs::read_to_string(&settings_file).unwrap();
    std::fs::write(&settings_file, good.replace("[film]\n", "[film]\nwidht = 3\n")).unwrap();
    let seen = wait_for(&events, "settings error", |e| matches!(e, WatchEvent::ReloadFailed(_)));
    let Some(WatchEvent::ReloadFailed(message)) = seen.last() else { unreachable!() };
    assert!(message.contains("furnace.toml") && message.contains("widht"), "{message}");
    wait_for(&events, "a pass after the error", |e| matches!(e, WatchEvent::Pass(_)));
    std::fs::write(&settings_file, good.replace("[integrator]\nmax_depth = 3", "[integrator]\nmax_depth = 0")).unwrap();
    wait_for(&events, "scene reload", |e| matches!(e, WatchEvent::SceneReloaded { .. }));
    let mean = next_image_mean(&events, &settings.exr);
    assert!((mean / 0.5 - 1.0).abs() < 0.05, "at max depth 0 the furnace is its emission, 0.5, not {mean}");

    stop.store(true, Ordering::Relaxed);
    let output = session.join().unwrap().unwrap();
    assert!(output.spp >= 64 && (strata::image::read_exr(&settings.exr).unwrap().mean()[0] / 0.5 - 1.0).abs() < 0.05);
    std::fs::remove_dir_all(&dir).ok();
}

/// `--shaders DIR` renders from the folder, not the copies in the binary: a copy whose samples
/// weigh twice renders the furnace twice as bright.
#[test]
fn a_render_reads_its_shaders_from_the_folder_given() {
    use strata::gpu::shader::ShaderFiles;
    use strata::render::{RenderSettings, render};
    let Some(gpu) = crate::context() else { return };
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let shaders = std::env::temp_dir().join(format!("strata-shaders-{}", std::process::id()));
    copy_folder(&root.join("shaders"), &shaders);
    let accumulate = shaders.join("wavefront/accumulate.wgsl");
    let text = std::fs::read_to_string(&accumulate).unwrap();
    let weight = "paths[path].throughput_filter.w;";
    assert!(text.contains(weight), "accumulate.wgsl weighs each sample by {weight}");
    std::fs::write(&accumulate, text.replace(weight, "paths[path].throughput_filter.w * 2.0;")).unwrap();
    let job = strata::render::job::Job::prepare(Some(&root.join("scenes/furnace.toml")), &Settings { film: FilmSettings { width: Some(16), height: Some(16), ..Default::default() }, ..Default::default() }).unwrap();
    let mean = |shaders: ShaderFiles| {
        let out = render(&job.data, &RenderSettings { spp: 64, shaders, ..job.settings.clone() }, Device::Gpu, Some(&gpu), |_| {}).unwrap();
        strata::device_data::film::film_image(out.width, out.height, &out.film).mean()[0]
    };
    let (embedded, doubled) = (mean(ShaderFiles::Embedded), mean(ShaderFiles::Directory(shaders.clone())));
    assert!((embedded / FURNACE - 1.0).abs() < 0.05 && (doubled / (2.0 * FURNACE) - 1.0).abs() < 0.05, "embedded {embedded}, from the folder {doubled}");
    std::fs::remove_dir_all(&shaders).ok();
}
