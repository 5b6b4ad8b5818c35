//! The settings file: parsed and checked. Anything may be an error; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = strata::render::settings::Settings::parse(text, Path::new("fuzz/input.toml"));
    }
});
