//! EXR environment maps: read as `--environment` reads them (a file, every texel finite and not
//! negative), then built into what the renderer reads. Anything may be an error; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::Arc;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("strata-fuzz-environment-{}.exr", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    if let Ok(map) = strata::scene::environment::EnvironmentMap::load(&path) {
        let mut scene = strata::scene::load_default(None).unwrap().scene;
        scene.set_environment_map(Arc::new(map), glam::Vec3::ONE);
        let _ = strata::device_data::scene_data::SceneData::new(&scene, 4, 4);
    }
});
