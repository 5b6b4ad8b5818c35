//! The mirror rule: every function of `shaders/lib/X.wgsl` has a twin of the same name in
//! `src/cpu/X.rs`, and the other way round, but for the few listed here with their reasons.
//! And no WGSL function is dead: each is called by another or is an entry point.

use crate::common::repo_path;
use std::collections::BTreeSet;

/// Shader files with no CPU twin: the texel addressing of storage textures and the workgroup
/// size, which the CPU has no use for.
const NO_TWIN: &[&str] = &["words", "workgroup"];

/// Functions of one side only: (file, function, why).
const WGSL_ONLY: &[(&str, &str, &str)] = &[
    ("bvh", "stack_push", "the traversal stack lives in registers and workgroup memory; the CPU's is an array"),
    ("bvh", "stack_pop", "the same stack"),
    ("distribution", "distribution_word", "a storage accessor; the CPU indexes the words"),
    ("environment", "has_environment_map", "an override constant's guard; the CPU tests the texture index"),
    ("film", "empty_batch", "a struct literal; the CPU's SampleBatch is Default"),
    ("intersect", "max_component", "glam's Vec3::max_element"),
    ("sampler", "poisson_point", "a uniform accessor; the CPU indexes the pattern"),
    ("scene", "load_child_quad", "a storage accessor"),
    ("scene", "load_light", "a storage accessor"),
    ("scene", "load_material", "a storage accessor"),
    ("scene", "load_texel", "a storage accessor"),
    ("scene", "load_texture_info", "a storage accessor"),
    ("scene", "load_triangle_colors", "a storage accessor"),
    ("scene", "load_triangle_shading", "a storage accessor"),
    ("texture", "euclidean_remainder", "i32::rem_euclid"),
];

const RUST_ONLY: &[(&str, &str, &str)] = &[
    ("camera", "autofocus_distance", "the host focuses the lens before the render"),
    ("film", "pixel_batch", "the host merges films (render::part)"),
    ("film", "pixel_variance", "the host reads variances (adaptive sampling, the report)"),
    ("film", "pixel_luminance_variance", "the same"),
    ("motion", "texel", "a storage accessor; the WGSL loads the texel in place"),
];

/// The names of a file's top-level functions: `fn` at the start of a line, `pub` or not.
fn functions(path: &std::path::Path) -> BTreeSet<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.lines()
        .filter_map(|line| {
            let rest = line.strip_prefix("pub(crate) ").or_else(|| line.strip_prefix("pub ")).unwrap_or(line);
            let rest = rest.strip_prefix("const fn ").or_else(|| rest.strip_prefix("fn "))?;
            Some(rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next()?.to_string())
        })
        .collect()
}

fn stems(dir: &str, extension: &str) -> BTreeSet<String> {
    let entries = std::fs::read_dir(repo_path(dir)).unwrap();
    entries.filter_map(|e| e.ok()?.path().file_name()?.to_str()?.strip_suffix(extension).map(String::from)).collect()
}

#[test]
fn every_shader_library_function_has_its_cpu_twin_of_the_same_name() {
    let shaders = stems("shaders/lib", ".wgsl");
    // The CPU's modules besides the twins: the module list and the wavefront's stages, the
    // twins of shaders/wavefront/.
    let cpu: BTreeSet<String> = stems("src/cpu", ".rs").into_iter().filter(|s| s != "mod" && s != "wavefront").collect();
    let twinned: BTreeSet<String> = shaders.iter().filter(|s| !NO_TWIN.contains(&s.as_str())).cloned().collect();
    assert_eq!(twinned, cpu, "shaders/lib/X.wgsl and src/cpu/X.rs, file for file");
    let mut broken = Vec::new();
    for stem in &twinned {
        let wgsl = functions(&repo_path(&format!("shaders/lib/{stem}.wgsl")));
        let rust = functions(&repo_path(&format!("src/cpu/{stem}.rs")));
        let listed = |list: &[(&str, &str, &str)], name: &str| list.iter().any(|(f, n, _)| f == stem && *n == name);
        broken.extend(wgsl.difference(&rust).filter(|n| !listed(WGSL_ONLY, n)).map(|n| format!("{stem}: {n} has no CPU twin")));
        broken.extend(rust.difference(&wgsl).filter(|n| !listed(RUST_ONLY, n)).map(|n| format!("{stem}: {n} has no WGSL twin")));
        // The lists stay true: each entry is on its own side only.
        for (list, side, other, name_of) in [(WGSL_ONLY, &wgsl, &rust, "WGSL"), (RUST_ONLY, &rust, &wgsl, "Rust")] {
            for (_, n, _) in list.iter().filter(|(f, ..)| f == stem) {
                if !side.contains(*n) || other.contains(*n) {
                    broken.push(format!("{stem}: {n} is listed as {name_of}-only but is not"));
                }
            }
        }
    }
    for (file, n, _) in WGSL_ONLY.iter().chain(RUST_ONLY) {
        if !twinned.contains(*file) {
            broken.push(format!("{file}: listed for {n}, but no such pair of files"));
        }
    }
    assert!(broken.is_empty(), "the mirror rule:\n  {}", broken.join("\n  "));
}

#[test]
fn no_shader_function_is_dead() {
    // Every function in shaders/ is called from some shader, or is an entry point (the tests'
    // kernels included).
    let files: Vec<std::path::PathBuf> = ["shaders/lib", "shaders/wavefront", "shaders/test"]
        .iter()
        .flat_map(|dir| std::fs::read_dir(repo_path(dir)).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|e| e == "wgsl"))
        .collect();
    let texts: Vec<String> = files.iter().map(|p| std::fs::read_to_string(p).unwrap()).collect();
    let all = texts.join("\n");
    let mut dead = Vec::new();
    for (path, text) in files.iter().zip(&texts) {
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let Some(rest) = line.strip_prefix("fn ") else { continue };
            let name = rest.split(|c: char| !(c.is_alphanumeric() || c == '_')).next().unwrap();
            // An entry point: its attribute on one of the lines above (`#if` blocks between).
            let entry = lines[i.saturating_sub(5)..i].iter().any(|l| l.starts_with("@compute"));
            let calls = all.match_indices(&format!("{name}(")).filter(|(at, _)| !all[..*at].ends_with("fn ") && !all[..*at].ends_with(|c: char| c.is_alphanumeric() || c == '_')).count();
            if !entry && calls == 0 {
                dead.push(format!("{}: {name}", path.display()));
            }
        }
    }
    assert!(dead.is_empty(), "WGSL functions nothing calls:\n  {}", dead.join("\n  "));
}
