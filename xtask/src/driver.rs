//! Driver check: is there a Vulkan driver (an ICD manifest plus the Vulkan loader) for wgpu to use?
//! If not, install Mesa's (lavapipe, software Vulkan) where we may, or say exactly what to run.
//!
//! The discovery and the decision are pure functions over an environment lookup and a directory list,
//! so the tests exercise them in temporary directories; only [`ensure`] touches the real machine.

use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::backports;
use crate::proc::{self, Failure};

/// The Debian package with Mesa's Vulkan drivers, lavapipe among them.
pub const MESA_PACKAGE: &str = "mesa-vulkan-drivers";
/// The Debian package with the Vulkan loader (`libvulkan.so.1`), which wgpu opens at run time.
pub const LOADER_PACKAGE: &str = "libvulkan1";

/// Overrides the ICD directory list (colon-separated), for testing the "not found" path.
pub const ENV_SEARCH_DIRS: &str = "STRATA_ICD_SEARCH_DIRS";
/// When set to anything but "" or "0", never run apt-get: print the command instead.
pub const ENV_NO_AUTO_INSTALL: &str = "STRATA_NO_AUTO_INSTALL";

/// Environment variables the Vulkan loader reads for explicit driver manifests (files or directories).
const ENV_DRIVER_FILES: [&str; 3] = ["VK_DRIVER_FILES", "VK_ICD_FILENAMES", "VK_ADD_DRIVER_FILES"];

/// One ICD manifest that was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Manifest {
    pub path: PathBuf,
    /// `ICD.library_path` from the manifest, if it could be read.
    pub library: Option<String>,
    /// Whether that library exists (a bare file name is assumed to be found by the dynamic linker).
    pub library_ok: bool,
}

/// What the search found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Discovery {
    /// The directories that were searched, in order.
    pub searched: Vec<PathBuf>,
    /// Explicit entries from VK_* variables: (variable, path named).
    pub env_entries: Vec<(String, PathBuf)>,
    pub manifests: Vec<Manifest>,
    /// Where `libvulkan.so.1` was found, if it was looked for and found.
    pub loader: Option<PathBuf>,
    /// False where the loader is not looked for (not Linux).
    pub loader_checked: bool,
}

impl Discovery {
    pub fn usable(&self) -> Vec<&Manifest> {
        self.manifests.iter().filter(|m| m.library_ok).collect()
    }
    pub fn loader_missing(&self) -> bool {
        self.loader_checked && self.loader.is_none()
    }
    pub fn ok(&self) -> bool {
        !self.usable().is_empty() && !self.loader_missing()
    }
    /// The Debian packages that would fix what is missing.
    pub fn missing_packages(&self) -> Vec<&'static str> {
        let mut p = Vec::new();
        if self.usable().is_empty() {
            p.push(MESA_PACKAGE);
        }
        if self.loader_missing() {
            p.push(LOADER_PACKAGE);
        }
        p
    }
}

/// The ICD directories to search, given an environment lookup.
///
/// With `STRATA_ICD_SEARCH_DIRS` set, exactly its entries. Otherwise the places the Vulkan loader
/// looks on Linux: /usr/share, /etc, /usr/local/share, then `$XDG_DATA_DIRS` (default
/// `/usr/local/share:/usr/share`), `$XDG_CONFIG_DIRS` (default `/etc/xdg`) and `$XDG_DATA_HOME`
/// (default `~/.local/share`), each with `vulkan/icd.d` appended.
pub fn search_dirs(env: &dyn Fn(&str) -> Option<OsString>) -> Vec<PathBuf> {
    if let Some(dirs) = env(ENV_SEARCH_DIRS) {
        return dedup(
            std::env::split_paths(&dirs)
                .filter(|p| !p.as_os_str().is_empty())
                .collect(),
        );
    }
    let icd = |base: &Path| base.join("vulkan").join("icd.d");
    let mut dirs: Vec<PathBuf> = ["/usr/share", "/etc", "/usr/local/share"]
        .iter()
        .map(|b| icd(Path::new(b)))
        .collect();
    let list = |var: &str, default: &str| -> Vec<PathBuf> {
        let v = env(var)
            .filter(|v| !v.is_empty())
            .unwrap_or_else(|| default.into());
        std::env::split_paths(&v)
            .filter(|p| p.is_absolute())
            .collect()
    };
    dirs.extend(
        list("XDG_DATA_DIRS", "/usr/local/share:/usr/share")
            .iter()
            .map(|b| icd(b)),
    );
    dirs.extend(list("XDG_CONFIG_DIRS", "/etc/xdg").iter().map(|b| icd(b)));
    let data_home = env("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            env("HOME")
                .filter(|h| !h.is_empty())
                .map(|h| PathBuf::from(h).join(".local/share"))
        });
    if let Some(h) = data_home {
        dirs.push(icd(&h));
    }
    dedup(dirs)
}

fn dedup(v: Vec<PathBuf>) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = Vec::new();
    for p in v {
        if !out.contains(&p) {
            out.push(p);
        }
    }
    out
}

/// Entries named by VK_DRIVER_FILES / VK_ICD_FILENAMES / VK_ADD_DRIVER_FILES.
pub fn env_entries(env: &dyn Fn(&str) -> Option<OsString>) -> Vec<(String, PathBuf)> {
    let mut out = Vec::new();
    for var in ENV_DRIVER_FILES {
        if let Some(v) = env(var) {
            for p in std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()) {
                out.push((var.to_string(), p));
            }
        }
    }
    out
}

/// Finds ICD manifests in `dirs` (every `*.json` file) and in the explicit `env_entries` (a file
/// that exists, or every `*.json` in a directory).
pub fn discover(dirs: &[PathBuf], env_entries: &[(String, PathBuf)]) -> Vec<Manifest> {
    let mut files: Vec<PathBuf> = Vec::new();
    for d in dirs {
        files.extend(json_files_in(d));
    }
    for (_, p) in env_entries {
        if p.is_dir() {
            files.extend(json_files_in(p));
        } else if p.is_file() {
            files.push(p.clone());
        }
    }
    dedup(files)
        .into_iter()
        .map(|p| read_manifest(&p))
        .collect()
}

fn json_files_in(dir: &Path) -> Vec<PathBuf> {
    let Ok(rd) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = rd
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            p.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json"))
                && p.is_file()
        })
        .collect();
    v.sort();
    v
}

fn read_manifest(path: &Path) -> Manifest {
    let library = fs::read_to_string(path)
        .ok()
        .and_then(|s| json_string_field(&s, "library_path"));
    let library_ok = match &library {
        None => false,
        Some(lib) => {
            let p = Path::new(lib);
            if lib.contains('/') || lib.contains('\\') {
                let full = if p.is_absolute() {
                    p.to_path_buf()
                } else {
                    path.parent().unwrap_or(Path::new(".")).join(p)
                };
                full.exists()
            } else {
                // A bare name ("libvulkan_lvp.so") is resolved by the dynamic linker's search path.
                !lib.is_empty()
            }
        }
    };
    Manifest {
        path: path.to_path_buf(),
        library,
        library_ok,
    }
}

/// The string value of the first `"key": "..."` in a JSON text (enough for ICD manifests).
pub fn json_string_field(json: &str, key: &str) -> Option<String> {
    let needle = format!("\"{key}\"");
    let mut rest = &json[json.find(&needle)? + needle.len()..];
    rest = rest
        .trim_start()
        .strip_prefix(':')?
        .trim_start()
        .strip_prefix('"')?;
    let mut out = String::new();
    let mut chars = rest.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => return Some(out),
            '\\' => match chars.next()? {
                'n' => out.push('\n'),
                't' => out.push('\t'),
                'r' => out.push('\r'),
                'b' => out.push('\u{8}'),
                'f' => out.push('\u{c}'),
                'u' => {
                    let hex: String = chars.by_ref().take(4).collect();
                    out.push(char::from_u32(u32::from_str_radix(&hex, 16).ok()?)?);
                }
                other => out.push(other), // \" \\ \/
            },
            c => out.push(c),
        }
    }
    None
}

/// Directories where the dynamic linker finds `libvulkan.so.1` on common Linux systems.
pub fn loader_dirs(env: &dyn Fn(&str) -> Option<OsString>) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = env("LD_LIBRARY_PATH")
        .map(|v| std::env::split_paths(&v).collect())
        .unwrap_or_default();
    for base in ["/lib", "/usr/lib", "/lib64", "/usr/lib64", "/usr/local/lib"] {
        dirs.push(PathBuf::from(base));
        // Debian's multiarch directories: /usr/lib/x86_64-linux-gnu and the like.
        if let Ok(rd) = fs::read_dir(base) {
            let mut multi: Vec<PathBuf> = rd
                .filter_map(|e| e.ok())
                .filter(|e| e.file_name().to_string_lossy().contains("-linux-"))
                .map(|e| e.path())
                .collect();
            multi.sort();
            dirs.extend(multi);
        }
    }
    dedup(
        dirs.into_iter()
            .filter(|p| !p.as_os_str().is_empty())
            .collect(),
    )
}

pub fn find_loader(dirs: &[PathBuf]) -> Option<PathBuf> {
    dirs.iter()
        .map(|d| d.join("libvulkan.so.1"))
        .find(|p| p.exists())
}

/// Runs the whole search against the real environment.
pub fn discover_here() -> Discovery {
    let env = |k: &str| std::env::var_os(k);
    let searched = search_dirs(&env);
    let env_entries = env_entries(&env);
    let manifests = discover(&searched, &env_entries);
    let loader_checked = cfg!(target_os = "linux");
    let loader = if loader_checked {
        find_loader(&loader_dirs(&env))
    } else {
        None
    };
    Discovery {
        searched,
        env_entries,
        manifests,
        loader,
        loader_checked,
    }
}

/// What to do about the driver.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Plan {
    /// A driver is there.
    Ready,
    /// Install these packages with apt-get (we are root and apt-get is on PATH).
    Install(Vec<&'static str>),
    /// Tell the user this exact command and stop.
    Instruct(String),
}

/// The decision, as a pure function of what was found and where we run.
pub fn plan(d: &Discovery, is_root: bool, has_apt: bool, auto_install: bool) -> Plan {
    if d.ok() {
        return Plan::Ready;
    }
    let packages = d.missing_packages();
    if is_root && has_apt && auto_install {
        Plan::Install(packages)
    } else {
        Plan::Instruct(install_command(&packages))
    }
}

/// The command a person runs to install the packages.
pub fn install_command(packages: &[&str]) -> String {
    format!("sudo apt-get install -y {}", packages.join(" "))
}

pub fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .stderr(Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .is_some_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn auto_install_allowed() -> bool {
    !std::env::var_os(ENV_NO_AUTO_INSTALL).is_some_and(|v| !v.is_empty() && v != "0")
}

fn describe_found(d: &Discovery) -> String {
    let names: Vec<String> = d
        .usable()
        .iter()
        .map(|m| {
            m.path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        })
        .collect();
    let loader = match &d.loader {
        Some(l) => format!(", loader {}", l.display()),
        None => String::new(),
    };
    format!("Vulkan ICD {}{loader}", names.join(", "))
}

fn describe_missing(d: &Discovery) -> String {
    let mut parts = Vec::new();
    if d.usable().is_empty() {
        let dirs: Vec<String> = d.searched.iter().map(|p| p.display().to_string()).collect();
        let mut s = format!("no Vulkan driver (ICD manifest) in {}", dirs.join(", "));
        if !d.env_entries.is_empty() {
            let e: Vec<String> = d
                .env_entries
                .iter()
                .map(|(k, p)| format!("{k}={}", p.display()))
                .collect();
            s.push_str(&format!(" nor in {}", e.join(", ")));
        }
        let broken: Vec<String> = d
            .manifests
            .iter()
            .filter(|m| !m.library_ok)
            .map(|m| {
                format!(
                    "{} (library {})",
                    m.path.display(),
                    m.library.as_deref().unwrap_or("unreadable")
                )
            })
            .collect();
        if !broken.is_empty() {
            s.push_str(&format!(
                "; manifests whose library is missing: {}",
                broken.join(", ")
            ));
        }
        parts.push(s);
    }
    if d.loader_missing() {
        parts.push("no Vulkan loader (libvulkan.so.1)".to_string());
    }
    parts.join("; ")
}

/// The driver check. Ok(()) when a driver is there (possibly after installing one).
pub fn ensure() -> Result<(), Failure> {
    if !cfg!(target_os = "linux") {
        println!("xtask: driver check: not Linux; wgpu uses the platform's native backend");
        return Ok(());
    }
    let d = discover_here();
    // The loader uses only the VK_DRIVER_FILES / VK_ICD_FILENAMES files when those are set.
    for (var, p) in &d.env_entries {
        if var != "VK_ADD_DRIVER_FILES" && !p.exists() {
            eprintln!(
                "xtask: warning: {var} names {}, which does not exist; the Vulkan loader will not find a driver there",
                p.display()
            );
        }
    }
    let has_apt = proc::on_path("apt-get").is_some();
    match plan(&d, is_root(), has_apt, auto_install_allowed()) {
        Plan::Ready => {
            println!("xtask: driver check: {}", describe_found(&d));
            if let Some(version) = backports::installed_mesa().filter(|v| backports::older_than_backport(v) && backports::on_bookworm()) {
                println!(
                    "xtask: note: lavapipe here is Mesa {version}; Debian 12's {} has Mesa {}, {}. To install it:\n      {}",
                    backports::SUITE,
                    backports::BACKPORT_MAJOR,
                    backports::WHAT_IT_BUYS,
                    backports::instructions()
                );
            }
            Ok(())
        }
        Plan::Instruct(cmd) => {
            let mut msg = format!(
                "driver check: {}.\n  Install Mesa's Vulkan drivers (lavapipe runs without a GPU):\n      {cmd}",
                describe_missing(&d)
            );
            if !has_apt {
                msg.push_str("\n  (that is the Debian/Ubuntu command; apt-get is not on PATH here: use your distribution's Mesa Vulkan package)");
            } else if backports::on_bookworm() {
                msg.push_str(&format!("\n  or, on Debian 12, its newest lavapipe ({}):\n      {}", backports::WHAT_IT_BUYS, backports::instructions()));
            }
            Err(Failure::new(msg, 1))
        }
        Plan::Install(packages) => {
            println!("xtask: driver check: {}", describe_missing(&d));
            println!(
                "xtask: running as root with apt-get: installing {} (Mesa's Vulkan drivers, lavapipe among them)",
                packages.join(" ")
            );
            if backports::on_bookworm() {
                println!("xtask: on Debian 12: from {}, the newest lavapipe it can install ({})", backports::SUITE, backports::WHAT_IT_BUYS);
                backports::install(&packages)?;
            } else {
                apt_install(&packages, &[])?;
            }
            let again = discover_here();
            if again.ok() {
                println!("xtask: driver check: installed; {}", describe_found(&again));
                Ok(())
            } else {
                Err(Failure::new(
                    format!(
                        "driver check: installed {} but still {}",
                        packages.join(" "),
                        describe_missing(&again)
                    ),
                    1,
                ))
            }
        }
    }
}

/// `apt-get update` (a partial failure, one unreachable extra repository, still leaves Debian's
/// lists usable), then `apt-get install -y [options] packages`.
pub fn apt_install(packages: &[&str], options: &[&str]) -> Result<(), Failure> {
    let update = proc::run_step("apt-get update", proc::command("apt-get").arg("update").env("DEBIAN_FRONTEND", "noninteractive").stdin(Stdio::null()));
    if let Err(e) = update {
        eprintln!("xtask: warning: {}; trying the install anyway", e.message);
    }
    let words: Vec<&str> = ["install", "-y"].into_iter().chain(options.iter().copied()).chain(packages.iter().copied()).collect();
    proc::run_step(&format!("apt-get {}", words.join(" ")), proc::command("apt-get").args(&words).env("DEBIAN_FRONTEND", "noninteractive").stdin(Stdio::null()))
}

/// `cargo xtask driver --backport`: the driver check, then on Debian 12 Mesa from
/// bookworm-backports where an older one is installed (as root with apt-get, unless
/// STRATA_NO_AUTO_INSTALL says to print the command instead).
pub fn ensure_backport() -> Result<(), Failure> {
    ensure()?;
    if !backports::on_bookworm() {
        println!("xtask: driver --backport: not Debian 12 (bookworm); nothing to add");
        return Ok(());
    }
    let installed = backports::installed_mesa();
    if installed.as_deref().is_some_and(|v| !backports::older_than_backport(v)) {
        println!("xtask: driver --backport: Mesa {} is installed already", installed.unwrap_or_default());
        return Ok(());
    }
    if !(is_root() && proc::on_path("apt-get").is_some() && auto_install_allowed()) {
        return Err(Failure::new(format!("driver --backport: installing needs root and apt-get (and no {ENV_NO_AUTO_INSTALL}); run:\n      {}", backports::instructions()), 1));
    }
    backports::install(&[MESA_PACKAGE])?;
    println!("xtask: driver --backport: Mesa {} installed", backports::installed_mesa().unwrap_or_else(|| "(unknown version)".into()));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    struct TempDir(PathBuf);
    impl TempDir {
        fn new(tag: &str) -> TempDir {
            use std::sync::atomic::{AtomicUsize, Ordering};
            static N: AtomicUsize = AtomicUsize::new(0);
            let p = std::env::temp_dir().join(format!(
                "xtask-test-{tag}-{}-{}",
                std::process::id(),
                N.fetch_add(1, Ordering::Relaxed)
            ));
            let _ = fs::remove_dir_all(&p);
            fs::create_dir_all(&p).unwrap();
            TempDir(p)
        }
    }
    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn env_of(pairs: &[(&str, &str)]) -> impl Fn(&str) -> Option<OsString> + use<> {
        let m: HashMap<String, OsString> = pairs
            .iter()
            .map(|(k, v)| (k.to_string(), OsString::from(v)))
            .collect();
        move |k: &str| m.get(k).cloned()
    }

    fn lvp_manifest(lib: &str) -> String {
        format!(
            "{{\n  \"ICD\": {{\n    \"api_version\": \"1.1.230\",\n    \"library_path\": \"{lib}\"\n  }},\n  \"file_format_version\": \"1.0.0\"\n}}"
        )
    }

    #[test]
    fn override_replaces_the_directory_list() {
        let env = env_of(&[
            (ENV_SEARCH_DIRS, "/a/icd.d:/b/icd.d:/a/icd.d"),
            ("XDG_DATA_DIRS", "/x"),
        ]);
        assert_eq!(
            search_dirs(&env),
            vec![PathBuf::from("/a/icd.d"), PathBuf::from("/b/icd.d")]
        );
    }

    #[test]
    fn default_dirs_follow_the_loader() {
        let env = env_of(&[("HOME", "/home/u")]);
        let dirs = search_dirs(&env);
        let s: Vec<String> = dirs.iter().map(|p| p.display().to_string()).collect();
        assert_eq!(
            s,
            [
                "/usr/share/vulkan/icd.d",
                "/etc/vulkan/icd.d",
                "/usr/local/share/vulkan/icd.d",
                "/etc/xdg/vulkan/icd.d",
                "/home/u/.local/share/vulkan/icd.d"
            ]
        );
        let env = env_of(&[
            ("XDG_DATA_DIRS", "/opt/share:relative:/usr/share"),
            ("XDG_DATA_HOME", "/d"),
        ]);
        let dirs = search_dirs(&env);
        assert!(dirs.contains(&PathBuf::from("/opt/share/vulkan/icd.d")));
        assert!(!dirs.iter().any(|p| p.starts_with("relative")));
        assert_eq!(dirs.last(), Some(&PathBuf::from("/d/vulkan/icd.d")));
    }

    #[test]
    fn finds_manifests_and_checks_their_library() {
        let t = TempDir::new("icd");
        let icd = t.0.join("share/vulkan/icd.d");
        fs::create_dir_all(&icd).unwrap();
        let lib = t.0.join("libvulkan_lvp.so");
        fs::write(&lib, b"").unwrap();
        fs::write(
            icd.join("lvp.json"),
            lvp_manifest(&lib.display().to_string()),
        )
        .unwrap();
        fs::write(
            icd.join("gone.json"),
            lvp_manifest("/nonexistent/libvulkan_gone.so"),
        )
        .unwrap();
        fs::write(icd.join("bare.json"), lvp_manifest("libvulkan_bare.so")).unwrap();
        fs::write(icd.join("README.txt"), "not a manifest").unwrap();
        let m = discover(&[icd.clone(), t.0.join("missing")], &[]);
        let names: Vec<(String, bool)> = m
            .iter()
            .map(|m| {
                (
                    m.path.file_name().unwrap().to_string_lossy().into_owned(),
                    m.library_ok,
                )
            })
            .collect();
        assert_eq!(
            names,
            [
                ("bare.json".into(), true),
                ("gone.json".into(), false),
                ("lvp.json".into(), true)
            ]
        );
    }

    #[test]
    fn empty_root_finds_nothing_and_env_files_count() {
        let t = TempDir::new("empty");
        let env = env_of(&[(ENV_SEARCH_DIRS, t.0.to_str().unwrap())]);
        assert!(discover(&search_dirs(&env), &env_entries(&env)).is_empty());

        let f = t.0.join("elsewhere.json");
        fs::write(&f, lvp_manifest("libvulkan_lvp.so")).unwrap();
        let missing = t.0.join("missing.json");
        let list = std::env::join_paths([&f, &missing]).unwrap();
        let env = env_of(&[
            (ENV_SEARCH_DIRS, "/nonexistent"),
            ("VK_ICD_FILENAMES", list.to_str().unwrap()),
        ]);
        let entries = env_entries(&env);
        assert_eq!(entries.len(), 2);
        let m = discover(&search_dirs(&env), &entries);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].path, f);
        // VK_DRIVER_FILES may name a directory.
        let env = env_of(&[
            (ENV_SEARCH_DIRS, "/nonexistent"),
            ("VK_DRIVER_FILES", t.0.to_str().unwrap()),
        ]);
        assert_eq!(discover(&search_dirs(&env), &env_entries(&env)).len(), 1);
    }

    #[test]
    fn json_field_parsing() {
        assert_eq!(
            json_string_field(&lvp_manifest("/usr/lib/x/libvulkan_lvp.so"), "library_path")
                .as_deref(),
            Some("/usr/lib/x/libvulkan_lvp.so")
        );
        assert_eq!(
            json_string_field(r#"{"library_path" :"a\/b\\c\u0041"}"#, "library_path").as_deref(),
            Some("a/b\\cA")
        );
        assert_eq!(
            json_string_field(r#"{"library_path": 3}"#, "library_path"),
            None
        );
        assert_eq!(json_string_field(r#"{"other": "x"}"#, "library_path"), None);
        assert_eq!(
            json_string_field(r#"{"library_path": "unterminated"#, "library_path"),
            None
        );
    }

    #[test]
    fn loader_is_found_in_given_dirs() {
        let t = TempDir::new("loader");
        assert_eq!(find_loader(std::slice::from_ref(&t.0)), None);
        fs::write(t.0.join("libvulkan.so.1"), b"").unwrap();
        assert_eq!(
            find_loader(&[PathBuf::from("/nonexistent"), t.0.clone()]),
            Some(t.0.join("libvulkan.so.1"))
        );
    }

    fn discovery(icd_ok: bool, loader: bool) -> Discovery {
        Discovery {
            manifests: vec![Manifest {
                path: "/x/lvp.json".into(),
                library: Some("libvulkan_lvp.so".into()),
                library_ok: icd_ok,
            }],
            loader: loader.then(|| PathBuf::from("/usr/lib/libvulkan.so.1")),
            loader_checked: true,
            ..Discovery::default()
        }
    }

    #[test]
    fn plan_decisions() {
        let found = discovery(true, true);
        for (root, apt, auto) in [(true, true, true), (false, false, false)] {
            assert_eq!(plan(&found, root, apt, auto), Plan::Ready);
        }
        let none = Discovery {
            loader: Some("/l".into()),
            loader_checked: true,
            ..Discovery::default()
        };
        assert_eq!(
            plan(&none, true, true, true),
            Plan::Install(vec![MESA_PACKAGE])
        );
        let exact = Plan::Instruct("sudo apt-get install -y mesa-vulkan-drivers".to_string());
        assert_eq!(plan(&none, false, true, true), exact, "not root");
        assert_eq!(plan(&none, true, false, true), exact, "no apt-get");
        assert_eq!(
            plan(&none, true, true, false),
            exact,
            "STRATA_NO_AUTO_INSTALL"
        );
        // A manifest whose library is gone does not count.
        assert_eq!(plan(&discovery(false, true), false, true, true), exact);
        // A missing loader adds libvulkan1.
        assert_eq!(
            plan(&discovery(true, false), true, true, true),
            Plan::Install(vec![LOADER_PACKAGE])
        );
        assert_eq!(
            plan(&discovery(false, false), false, true, true),
            Plan::Instruct("sudo apt-get install -y mesa-vulkan-drivers libvulkan1".to_string())
        );
        // Where the loader is not looked for (not Linux), its absence is no reason to install.
        let mut d = discovery(true, false);
        d.loader_checked = false;
        assert_eq!(plan(&d, true, true, true), Plan::Ready);
    }
}
