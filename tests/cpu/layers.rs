//! The library's layers: a module may use the ones below its own, never one above or beside it.
//! Each `src/<module>` is scanned for the `crate::` paths it names (in `use` lines, braces
//! included, and inline; an exported macro, `crate::name!`, belongs to the module defining it);
//! the binary (`src/main.rs`) sits on top and may use them all.

use crate::common::repo_path;
use std::collections::BTreeSet;

/// Bottom first; modules of one layer do not use each other.
const LAYERS: &[&[&str]] = &[
    // Files out and in: EXR, PNG, plots; the enums a user picks by name; the host's memory.
    &["image", "choice", "host"],
    // The scene as its file describes it; the BVH built over boxes.
    &["scene", "bvh"],
    // What both devices read: the flat arrays, the tables, the WGSL structs' mirrors.
    &["device_data"],
    // The reference kernel; the GPU device, the shaders' composer and their constants.
    &["cpu", "gpu"],
    // The progressive driver, its jobs, settings, parts and adaptive sampling.
    &["render"],
    // Hot reload; what measures Strata.
    &["watch", "lab"],
    // The command's arguments.
    &["cli"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|layer| layer.contains(&module))
}

/// The top-level modules a source text names through `crate::`, comments left out.
fn crate_modules(text: &str) -> BTreeSet<String> {
    let code: String = text.lines().map(|l| l.split("//").next().unwrap()).collect::<Vec<_>>().join("\n");
    let mut names = BTreeSet::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("crate::") {
        rest = &rest[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            // `crate::{a::b, c}`: the names at brace depth 0 of the group.
            let (mut depth, mut item) = (0, String::new());
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' if depth == 0 => break,
                    '}' => depth -= 1,
                    ',' if depth == 0 => item.push(' '),
                    _ => {}
                }
                if depth == 0 && c != '}' {
                    item.push(c);
                }
            }
            for part in item.split(' ').map(|p| p.trim()).filter(|p| !p.is_empty()) {
                let name: String = part.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                if !name.is_empty() && name != "self" {
                    names.insert(name);
                }
            }
        } else {
            names.insert(rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect());
        }
    }
    names
}

fn rust_files(dir: &std::path::Path, files: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs") {
            files.push(path);
        }
    }
}

#[test]
fn every_module_of_the_library_has_a_layer() {
    let lib = std::fs::read_to_string(repo_path("src/lib.rs")).unwrap();
    let modules: BTreeSet<&str> = lib.lines().filter_map(|l| l.strip_prefix("pub mod ")?.strip_suffix(';')).collect();
    let layered: BTreeSet<&str> = LAYERS.iter().flat_map(|l| l.iter().copied()).collect();
    assert_eq!(modules, layered, "src/lib.rs's modules and this test's LAYERS differ");
}

#[test]
fn no_module_uses_a_layer_above_or_beside_its_own() {
    let src = repo_path("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let module_of = |file: &std::path::Path| -> String {
        let relative = file.strip_prefix(&src).unwrap();
        relative.components().next().unwrap().as_os_str().to_str().unwrap().trim_end_matches(".rs").to_string()
    };
    // `#[macro_export]` puts a macro at the crate's root: it belongs to the module defining it.
    let mut macros = std::collections::BTreeMap::new();
    for file in &files {
        for line in std::fs::read_to_string(file).unwrap().lines() {
            if let Some(name) = line.strip_prefix("macro_rules! ") {
                macros.insert(name.trim_end_matches(" {").to_string(), module_of(file));
            }
        }
    }
    let mut upward = Vec::new();
    for file in files {
        let relative = file.strip_prefix(&src).unwrap();
        let module = module_of(&file);
        let module = module.as_str();
        if module == "main" || module == "lib" {
            continue;
        }
        let own = layer_of(module).unwrap_or_else(|| panic!("src/{}: module `{module}` is in no layer", relative.display()));
        for used in crate_modules(&std::fs::read_to_string(&file).unwrap()) {
            let used = macros.get(&used).cloned().unwrap_or(used);
            let layer = layer_of(&used).unwrap_or_else(|| panic!("src/{}: `crate::{used}` is no module of a layer", relative.display()));
            if used != module && layer >= own {
                upward.push(format!("src/{} uses crate::{used}", relative.display()));
            }
        }
    }
    assert!(upward.is_empty(), "uses of a layer above or beside the module's own:\n{}", upward.join("\n"));
}

#[test]
fn the_scan_reads_grouped_and_inline_paths() {
    let text = "use crate::{a::b, c::{d, e}, self};\n// crate::f\nlet x = crate::g::h();";
    assert_eq!(crate_modules(text), ["a", "c", "g"].map(String::from).into());
}
