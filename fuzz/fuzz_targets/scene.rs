//! glTF JSON and GLB containers: import, then build what the renderer reads (the BVH and every
//! array), posed at rest and with a shutter open (animations keyed). Anything may be an error;
//! nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use strata::device_data::scene_data::SceneData;
use strata::scene::Shutter;

fuzz_target!(|data: &[u8]| {
    let shutter = Shutter { open: 0.0, close: 1.0, segments: 2 };
    for pose in [None, Some(shutter)] {
        if let Ok(loaded) = strata::scene::gltf::load_slice(data, Path::new("fuzz/input.gltf"), None, pose) {
            let data = SceneData::new(&loaded.scene, 8, 8);
            let _ = strata::cpu::camera::autofocus_distance(&data);
        }
    }
});
