//! The `#import` composer: include-once, imports first, cycles refused, and errors located in
//! the file and line they come from.

use strata::gpu::shader::{ShaderFiles, compose, entry_files};

fn temp_shaders(name: &str, files: &[(&str, &str)]) -> ShaderFiles {
    let dir = std::env::temp_dir().join(format!("strata-shader-test-{name}-{}", std::process::id()));
    for (path, text) in files {
        let p = dir.join(path);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    ShaderFiles::from_dir(dir)
}

#[test]
fn every_entry_point_composes_and_validates() {
    let entries = entry_files(&ShaderFiles::Embedded);
    assert!(entries.len() >= 9, "expected every wavefront stage, found {entries:?}");
    for entry in entries {
        let composed = compose(&ShaderFiles::Embedded, &entry).unwrap();
        if let Err(e) = composed.validate() {
            panic!("{e}");
        }
    }
}

#[test]
fn imports_are_included_once_before_their_users() {
    let files = temp_shaders("once", &[
        ("lib/a.wgsl", "fn a() -> f32 { return 1.0; }\n"),
        ("lib/b.wgsl", "#import \"lib/a.wgsl\"\nfn b() -> f32 { return a(); }\n"),
        ("main.wgsl", "#import \"lib/a.wgsl\"\n#import \"lib/b.wgsl\"\n@compute @workgroup_size(1) fn main() { let x = b(); }\n"),
    ]);
    let composed = compose(&files, "main.wgsl").unwrap();
    assert_eq!(composed.source.matches("fn a()").count(), 1);
    assert!(composed.source.find("fn a()").unwrap() < composed.source.find("fn b()").unwrap());
    assert_eq!(composed.files, ["main.wgsl", "lib/a.wgsl", "lib/b.wgsl"]);
    composed.validate().unwrap();
}

#[test]
fn an_error_in_an_imported_file_names_that_file_and_line() {
    let files = temp_shaders("error", &[
        ("lib/good.wgsl", "fn good() -> f32 {\n    return 1.0;\n}\n"),
        ("lib/bad.wgsl", "fn fine() -> f32 { return 2.0; }\n\nfn broken() -> f32 {\n    return undefined_name;\n}\n"),
        ("main.wgsl", "#import \"lib/good.wgsl\"\n#import \"lib/bad.wgsl\"\n@compute @workgroup_size(1) fn main() {}\n"),
    ]);
    let error = compose(&files, "main.wgsl").unwrap().validate().unwrap_err();
    assert_eq!((error.file.as_str(), error.line), ("lib/bad.wgsl", 4), "{error}");
    // Named by the path it was read from (the folder given, not the source tree's shaders/).
    let read = files.folder().join("lib/bad.wgsl");
    assert!(error.to_string().starts_with(&format!("{}:4:", read.display())), "{error}");
    assert_eq!(ShaderFiles::Embedded.folder(), std::path::Path::new("shaders"), "the built-in copies are named as the source tree's");
}

#[test]
fn a_missing_import_is_an_error_at_the_import_line() {
    let files = temp_shaders("missing", &[("main.wgsl", "\n#import \"lib/nowhere.wgsl\"\n")]);
    let error = compose(&files, "main.wgsl").unwrap_err();
    assert_eq!((error.file.as_str(), error.line), ("main.wgsl", 2), "{error}");
}

#[test]
fn an_import_cycle_is_an_error_at_the_import_that_closes_it() {
    let files = temp_shaders("cycle", &[
        ("lib/a.wgsl", "#import \"lib/b.wgsl\"\nfn a() -> f32 { return 1.0; }\n"),
        ("lib/b.wgsl", "fn b0() -> f32 { return 0.0; }\n#import \"lib/a.wgsl\"\n"),
        ("main.wgsl", "#import \"lib/a.wgsl\"\n@compute @workgroup_size(1) fn main() {}\n"),
        ("self.wgsl", "\n\n#import \"self.wgsl\"\n"),
    ]);
    let error = compose(&files, "main.wgsl").unwrap_err();
    assert_eq!((error.file.as_str(), error.line), ("lib/b.wgsl", 2), "{error}");
    assert!(error.message.contains("import cycle: lib/a.wgsl -> lib/b.wgsl -> lib/a.wgsl"), "{error}");
    let error = compose(&files, "self.wgsl").unwrap_err();
    assert_eq!((error.file.as_str(), error.line, error.message.as_str()), ("self.wgsl", 3, "import cycle: self.wgsl -> self.wgsl"), "{error}");
}

#[test]
fn embedded_sources_match_the_shader_folder() {
    // Every .wgsl file on disk is embedded (a new file must be added to the list), byte for byte.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let disk = ShaderFiles::from_dir(&dir);
    for sub in ["lib", "wavefront", "test"] {
        for entry in std::fs::read_dir(dir.join(sub)).unwrap() {
            let path = format!("{sub}/{}", entry.unwrap().file_name().to_string_lossy());
            let embedded = ShaderFiles::Embedded.read(&path).unwrap_or_else(|| panic!("shaders/{path} is not embedded"));
            assert_eq!(embedded, disk.read(&path).unwrap(), "shaders/{path}");
        }
    }
}

#[test]
fn subgroup_blocks_keep_one_side_and_misplaced_markers_are_errors() {
    let files = temp_shaders("subgroups", &[
        ("lib/a.wgsl", "fn a() -> u32 {\n#if SUBGROUPS\n    return 1u;\n#else\n    return 2u;\n#endif\n}\n"),
        ("main.wgsl", "#import \"lib/a.wgsl\"\n@compute @workgroup_size(1) fn main() { let x = a(); }\n"),
        ("nested.wgsl", "#if SUBGROUPS\n#if SUBGROUPS\n#endif\n#endif\n"),
        ("open.wgsl", "fn f() {}\n#if SUBGROUPS\nfn g() {}\n"),
    ]);
    let composed = compose(&files, "main.wgsl").unwrap();
    composed.validate().unwrap();
    let (with, without) = (composed.specialized(true).unwrap(), composed.specialized(false).unwrap());
    assert!(with.source.contains("return 1u;") && !with.source.contains("return 2u;") && !with.source.contains('#'), "{}", with.source);
    assert!(without.source.contains("return 2u;") && !without.source.contains("return 1u;") && !without.source.contains('#'), "{}", without.source);
    // Lines still map to their files: `return 2u;` is line 5 of lib/a.wgsl.
    let line = without.source.lines().position(|l| l.contains("return 2u;")).unwrap();
    assert_eq!(without.line_origins[line], ("lib/a.wgsl".to_string(), 5));
    let error = compose(&files, "nested.wgsl").unwrap().specialized(true).unwrap_err();
    assert_eq!((error.file.as_str(), error.line), ("nested.wgsl", 2), "{error}");
    let error = compose(&files, "open.wgsl").unwrap().specialized(false).unwrap_err();
    assert!(error.message.contains("without its #endif"), "{error}");
}
