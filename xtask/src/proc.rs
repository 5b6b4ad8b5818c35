//! Child processes, the workspace's places (root, target dir, cargo) and the failure type.

use std::ffi::{OsStr, OsString};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus};
use std::sync::OnceLock;

/// A failed step: the one-line message and the exit code xtask leaves with.
#[derive(Debug)]
pub struct Failure {
    pub message: String,
    pub code: i32,
}

impl Failure {
    pub fn new(message: impl Into<String>, code: i32) -> Failure {
        Failure {
            message: message.into(),
            code: if code == 0 { 1 } else { code },
        }
    }
}

/// The exit code to propagate for a child's status (128 + signal where it was killed).
pub fn exit_code(status: &ExitStatus) -> i32 {
    if let Some(c) = status.code() {
        return c;
    }
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        if let Some(sig) = status.signal() {
            return 128 + sig;
        }
    }
    1
}

/// A `Command` with the environment every child gets (XDG_RUNTIME_DIR, if the caller has none).
pub fn command(program: impl AsRef<OsStr>) -> Command {
    let mut c = Command::new(program);
    let private = if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        xdg_runtime_dir()
    } else {
        None
    };
    if let Some(dir) = private {
        c.env("XDG_RUNTIME_DIR", dir);
    }
    c
}

/// A private temporary XDG_RUNTIME_DIR (mode 0700), created once; lavapipe warns without one.
fn xdg_runtime_dir() -> Option<&'static Path> {
    static DIR: OnceLock<Option<PathBuf>> = OnceLock::new();
    DIR.get_or_init(|| {
        let base = std::env::temp_dir();
        let mine = |p: &Path| -> bool {
            #[cfg(unix)]
            {
                use std::os::unix::fs::{MetadataExt, PermissionsExt};
                let uid = std::fs::metadata("/proc/self").map(|m| m.uid()).ok();
                if std::fs::create_dir_all(p).is_err() {
                    return false;
                }
                let Ok(m) = std::fs::symlink_metadata(p) else {
                    return false;
                };
                if !m.is_dir() || uid.is_some_and(|u| u != m.uid()) {
                    return false;
                }
                std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o700)).is_ok()
            }
            #[cfg(not(unix))]
            {
                std::fs::create_dir_all(p).is_ok()
            }
        };
        let user = std::env::var("USER")
            .ok()
            .filter(|u| !u.is_empty())
            .unwrap_or_else(uid_tag);
        let shared = base.join(format!("strata-xdg-runtime-{user}"));
        if mine(&shared) {
            return Some(shared);
        }
        let own = base.join(format!("strata-xdg-runtime-{}", std::process::id()));
        mine(&own).then_some(own)
    })
    .as_deref()
}

fn uid_tag() -> String {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let Ok(m) = std::fs::metadata("/proc/self") {
            return format!("uid{}", m.uid());
        }
    }
    "user".to_string()
}

/// How a command line is shown to the user.
pub fn display(cmd: &Command) -> String {
    let quote = |s: &OsStr| -> String {
        let s = s.to_string_lossy();
        if !s.is_empty()
            && s.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c))
        {
            s.into_owned()
        } else {
            format!("'{}'", s.replace('\'', r"'\''"))
        }
    };
    std::iter::once(cmd.get_program())
        .chain(cmd.get_args())
        .map(quote)
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs one named step, showing its command line; a failure names the step and carries the child's code.
pub fn run_step(step: &str, cmd: &mut Command) -> Result<(), Failure> {
    println!("xtask: $ {}", display(cmd));
    match cmd.status() {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => {
            let code = exit_code(&s);
            Err(Failure::new(
                format!("step `{step}` failed ({})", describe_status(&s)),
                code,
            ))
        }
        Err(e) => Err(Failure::new(
            format!(
                "step `{step}` could not start `{}`: {e}",
                cmd.get_program().to_string_lossy()
            ),
            127,
        )),
    }
}

fn describe_status(s: &ExitStatus) -> String {
    match s.code() {
        Some(c) => format!("exit code {c}"),
        None => format!("terminated, exit status {}", exit_code(s)),
    }
}

/// The executable `name` on PATH, if any.
pub fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// The places a subcommand works with.
pub struct Workspace {
    /// The workspace root (parent of xtask's manifest dir); children run here.
    pub root: PathBuf,
    /// The cargo that ran us (env CARGO), else "cargo".
    pub cargo: OsString,
    /// The target dir: CARGO_TARGET_DIR (or CARGO_BUILD_TARGET_DIR) relative to the root, else root/target.
    pub target: PathBuf,
}

impl Workspace {
    pub fn from_env() -> Workspace {
        let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")));
        let root = manifest_dir
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or(manifest_dir);
        let cargo = std::env::var_os("CARGO")
            .filter(|c| !c.is_empty())
            .unwrap_or_else(|| "cargo".into());
        let target = target_dir(&root, &|k| std::env::var_os(k));
        Workspace {
            root,
            cargo,
            target,
        }
    }

    /// `cargo` with the working directory at the root.
    pub fn cargo(&self) -> Command {
        let mut c = command(&self.cargo);
        c.current_dir(&self.root);
        c
    }

    /// The release `strata` binary.
    pub fn strata_bin(&self) -> PathBuf {
        self.target
            .join("release")
            .join(format!("strata{}", std::env::consts::EXE_SUFFIX))
    }

    /// `cargo build --release --bin strata`.
    pub fn build_strata(&self) -> Result<(), Failure> {
        run_step(
            "cargo build --release --bin strata",
            self.cargo().args(["build", "--release", "--bin", "strata"]),
        )?;
        let bin = self.strata_bin();
        if !bin.is_file() {
            return Err(Failure::new(
                format!(
                    "step `cargo build --release --bin strata` left no binary at {}",
                    bin.display()
                ),
                1,
            ));
        }
        Ok(())
    }

    /// The release `strata` binary as a command, run at the root.
    pub fn strata(&self) -> Command {
        let mut c = command(self.strata_bin());
        c.current_dir(&self.root);
        c
    }
}

/// Where cargo puts its output, as cargo resolves it for a child started at `root`.
pub fn target_dir(root: &Path, env: &dyn Fn(&str) -> Option<OsString>) -> PathBuf {
    match env("CARGO_TARGET_DIR")
        .or_else(|| env("CARGO_BUILD_TARGET_DIR"))
        .filter(|v| !v.is_empty())
    {
        Some(t) => root.join(t), // join keeps an absolute path as it is
        None => root.join("target"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_dir_resolution() {
        let root = Path::new("/ws");
        assert_eq!(target_dir(root, &|_| None), PathBuf::from("/ws/target"));
        assert_eq!(
            target_dir(root, &|k| (k == "CARGO_TARGET_DIR")
                .then(|| "/abs/t".into())),
            PathBuf::from("/abs/t")
        );
        assert_eq!(
            target_dir(root, &|k| (k == "CARGO_TARGET_DIR").then(|| "rel".into())),
            PathBuf::from("/ws/rel")
        );
        assert_eq!(
            target_dir(root, &|k| (k == "CARGO_BUILD_TARGET_DIR")
                .then(|| "/b".into())),
            PathBuf::from("/b")
        );
        assert_eq!(
            target_dir(root, &|k| (k == "CARGO_TARGET_DIR").then(|| "".into())),
            PathBuf::from("/ws/target")
        );
    }

    #[test]
    fn command_display_quotes() {
        let mut c = Command::new("strata");
        c.args(["render", "-o", "out/a b.exr", "it's"]);
        assert_eq!(display(&c), r"strata render -o 'out/a b.exr' 'it'\''s'");
    }

    #[cfg(unix)]
    #[test]
    fn failure_carries_child_code() {
        let e = run_step("false", Command::new("sh").args(["-c", "exit 3"])).unwrap_err();
        assert_eq!(e.code, 3);
        assert!(
            e.message.contains("step `false` failed (exit code 3)"),
            "{}",
            e.message
        );
        let e = run_step("missing", &mut Command::new("/nonexistent/program")).unwrap_err();
        assert_eq!(e.code, 127);
        assert!(run_step("true", &mut Command::new("true")).is_ok());
    }
}
