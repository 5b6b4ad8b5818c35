//! `cargo xtask render [ARGS...]`: which arguments go to `strata render`.
//!
//! The user's arguments pass through unchanged. xtask adds `-o out/<stem>.exr` in front of them unless
//! they name an output themselves (`-o`, `--output`) or ask for help/version. `<stem>` is the file stem of
//! the scene argument (the first argument ending in `.gltf` or `.glb`), else `cornell-box`, strata's
//! default scene.

use std::path::{Path, PathBuf};

pub const DEFAULT_STEM: &str = "cornell-box";

/// The arguments for `strata` (starting with `render`) and the default output xtask added, if any.
pub fn strata_render_args(user: &[String]) -> (Vec<String>, Option<PathBuf>) {
    let mut args = vec!["render".to_string()];
    let added = if names_output(user) || asks_for_help(user) {
        None
    } else {
        let stem = scene_arg(user)
            .and_then(|s| {
                Path::new(s)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
            })
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| DEFAULT_STEM.to_string());
        let out = PathBuf::from("out").join(format!("{stem}.exr"));
        args.push("-o".to_string());
        args.push(out.to_string_lossy().into_owned());
        Some(out)
    };
    args.extend(user.iter().cloned());
    (args, added)
}

/// The options before a `--` separator (after it everything is positional).
fn options(user: &[String]) -> &[String] {
    match user.iter().position(|a| a == "--") {
        Some(i) => &user[..i],
        None => user,
    }
}

fn names_output(user: &[String]) -> bool {
    options(user).iter().any(|a| {
        a == "--output"
            || a.starts_with("--output=")
            || (a.starts_with("-o") && !a.starts_with("--"))
    })
}

fn asks_for_help(user: &[String]) -> bool {
    options(user)
        .iter()
        .any(|a| matches!(a.as_str(), "-h" | "--help" | "-V" | "--version"))
}

fn is_scene_file(a: &str) -> bool {
    Path::new(a)
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// The scene argument: the first positional `*.gltf` / `*.glb` (not the value of `-o`/`--output`).
pub fn scene_arg(user: &[String]) -> Option<&str> {
    let mut after_separator = false;
    let mut skip_value = false;
    for a in user {
        if after_separator {
            if is_scene_file(a) {
                return Some(a);
            }
            continue;
        }
        if skip_value {
            skip_value = false;
            continue;
        }
        match a.as_str() {
            "--" => after_separator = true,
            "-o" | "--output" => skip_value = true,
            s if s.starts_with('-') => {}
            s if is_scene_file(s) => return Some(a),
            _ => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(user: &[&str]) -> (Vec<String>, Option<PathBuf>) {
        strata_render_args(&user.iter().map(|s| s.to_string()).collect::<Vec<_>>())
    }

    #[test]
    fn default_output_is_cornell_box() {
        let (args, out) = run(&[]);
        assert_eq!(args, ["render", "-o", "out/cornell-box.exr"]);
        assert_eq!(out, Some(PathBuf::from("out/cornell-box.exr")));
        let (args, _) = run(&["--spp", "64", "--width", "320"]);
        assert_eq!(
            args,
            [
                "render",
                "-o",
                "out/cornell-box.exr",
                "--spp",
                "64",
                "--width",
                "320"
            ]
        );
    }

    #[test]
    fn scene_gives_the_output_name() {
        let (args, out) = run(&["scenes/furnace.gltf", "--spp", "16"]);
        assert_eq!(
            args,
            [
                "render",
                "-o",
                "out/furnace.exr",
                "scenes/furnace.gltf",
                "--spp",
                "16"
            ]
        );
        assert_eq!(out, Some(PathBuf::from("out/furnace.exr")));
        let (args, _) = run(&["--spp", "16", "/abs/dir/Box.GLB"]);
        assert_eq!(args[..3], ["render", "-o", "out/Box.exr"]);
        let (args, _) = run(&["--", "-odd-name.gltf"]);
        assert_eq!(
            args,
            ["render", "-o", "out/-odd-name.exr", "--", "-odd-name.gltf"]
        );
    }

    #[test]
    fn user_output_is_kept() {
        for user in [
            &["scenes/furnace.gltf", "-o", "out/furnace.exr"][..],
            &["-o", "x.exr"],
            &["--output", "x.exr"],
            &["--output=x.exr"],
            &["-ox.exr"],
            &["-o=x.exr"],
        ] {
            let (args, out) = run(user);
            assert_eq!(out, None, "{user:?}");
            assert_eq!(args[0], "render");
            assert_eq!(&args[1..], user);
        }
    }

    #[test]
    fn output_value_is_not_the_scene() {
        assert_eq!(scene_arg(&["-o".into(), "weird.gltf".into()]), None);
        assert_eq!(
            scene_arg(&["-o".into(), "a.gltf".into(), "b.gltf".into()]),
            Some("b.gltf")
        );
        assert_eq!(
            scene_arg(&["--spp".into(), "4".into(), "settings.toml".into()]),
            None
        );
    }

    #[test]
    fn help_passes_through() {
        assert_eq!(run(&["--help"]).0, ["render", "--help"]);
        assert_eq!(run(&["-h"]).1, None);
        // After `--`, `--help` is a file name.
        assert_eq!(
            run(&["--", "--help"]).1,
            Some(PathBuf::from("out/cornell-box.exr"))
        );
    }
}
