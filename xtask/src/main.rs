//! Strata's developer tasks: `cargo xtask <command>`. Standard library only, so it builds in seconds.
//!
//! Every command that needs the GPU first runs the driver check (`driver`): with no Vulkan driver on a
//! Debian machine it installs Mesa's (lavapipe, software Vulkan) when it may, or prints the command.

mod backports;
mod driver;
mod fuzz;
mod interop;
mod peer;
mod proc;
mod render_args;
mod venv;

use std::process::{ExitCode, Stdio};
use std::time::Instant;

use proc::{Failure, Workspace};

const HELP: &str = "\
Strata developer tasks

USAGE:
    cargo xtask <COMMAND> [ARGS...]

COMMANDS:
    render [ARGS...]     Driver check, `cargo build --release --bin strata`, then
                         `strata render -o out/<scene>.exr [ARGS...]`. ARGS pass through; the default
                         output is out/<stem>.exr for the scene argument (the first *.gltf / *.glb),
                         out/cornell-box.exr without one, and is not added when ARGS name -o/--output.
                         Paths are relative to the workspace root, where strata runs. Prints the total
                         time including the build.
                           cargo xtask render
                           cargo xtask render scenes/furnace.gltf --spp 256
    test [ARGS...]       Driver check, then the whole suite in release mode:
                         `cargo nextest run --release --workspace [ARGS...]` (or `cargo test` where
                         cargo-nextest is missing), with STRATA_REQUIRE_GPU=1 so GPU tests fail rather
                         than skip without an adapter. Then the EXR interoperability check: renders
                         scenes/cornell-box.gltf at 64x48, 4 spp, and reads the EXR with the reference
                         OpenEXR library (PyPI `OpenEXR` + numpy, in a venv at target/xtask/venv) via
                         xtask/exr_check.py, holding it against the PNG written beside it.
    bench [--peer mitsuba] [ARGS...]
                         Driver check, release build, then `strata bench [ARGS...]`. With
                         `--peer mitsuba`: Mitsuba 3 from PyPI in a venv at target/xtask/mitsuba
                         (and, as root with apt-get, Debian's libllvm19 for its llvm_ad_rgb
                         variant, found by DRJIT_LIBLLVM_PATH), and the bench's peer part renders
                         the same scene with it; where that cannot be set up it says why and
                         benches Strata alone.
    report [ARGS...]     Driver check, release build, then `strata report -o report [ARGS...]`: the
                         convergence report (report/README.md, results.csv, plots).
    albedo-tables        Recompute src/device_data/albedo_tables.txt and glass_albedo_tables.txt, the
                         GGX albedo tables the energy-preserving materials read (f64
                         quadrature, about five minutes on two cores)
    validate-shaders     Release build, then `strata validate-shaders` (naga validates every
                         WGSL entry point; needs no GPU).
    gallery [ARGS...]    Release build, then `strata gallery -o out/gallery.png`: one sheet with
                         every sampler (points and periodogram) and every warp side by side.
    fuzz [--seconds N]   Each cargo-fuzz target of fuzz/ (glTF and GLB import with the BVH build;
                         the settings file; EXR maps; .strata parts; glTF textures) for N seconds
                         (default 60) from a corpus seeded with scenes/, fuzz/seeds/ and
                         ../shared/gltf-samples; prints the executions, and fails with the input's
                         path on a crash. Needs nightly and cargo-fuzz.
    docker [ARGS...]     `docker build -t strata:latest [ARGS...] .` (the Dockerfile: strata with
                         lavapipe, for docs/batch/k8s-*.yaml). Where Docker is not installed, or
                         its daemon does not answer, it says so and builds nothing.
    driver [--backport]  The driver check alone (below). With --backport, on Debian 12: Mesa from
                         bookworm-backports (25.0.7; 1.5x Strata's speed on lavapipe) where an
                         older one is installed, as root with apt-get. `.ci/run` does this.
    help                 This text.

DRIVER CHECK:
    Looks for a Vulkan ICD manifest (*.json) in /usr/share/vulkan/icd.d, /etc/vulkan/icd.d,
    /usr/local/share/vulkan/icd.d, $XDG_DATA_DIRS/vulkan/icd.d, $XDG_CONFIG_DIRS/vulkan/icd.d and
    $XDG_DATA_HOME/vulkan/icd.d, or named by VK_DRIVER_FILES / VK_ICD_FILENAMES / VK_ADD_DRIVER_FILES,
    whose library exists, and (on Linux) for the Vulkan loader libvulkan.so.1. If none is found: as root
    with apt-get, runs `apt-get update` and `apt-get install -y mesa-vulkan-drivers` (on Debian 12 from
    bookworm-backports, which it adds to apt's sources from the Debian archive already in use);
    otherwise prints the command and exits non-zero. Where Debian 12's own Mesa 22 is installed, it
    says what the backport buys and how to install it.

ENVIRONMENT:
    STRATA_SKIP_EXR_CHECK=1    `test`: skip the EXR interoperability check (e.g. with no network to PyPI)
    STRATA_PYTHON=PATH         `test`: the Python that creates the venv (default python3 on PATH)
    STRATA_NO_AUTO_INSTALL=1   driver check: never run apt-get, print the command instead
    STRATA_ICD_SEARCH_DIRS=D:D driver check: search only these directories (for testing the
                               not-found path, e.g. STRATA_ICD_SEARCH_DIRS=/nonexistent)
    CARGO_TARGET_DIR           where the build goes and where xtask looks for target/release/strata
    XDG_RUNTIME_DIR            set to a private temp dir for child processes when unset (lavapipe
                               warns without one)

A failing step ends xtask with a one-line message naming the step, and with the step's exit code.
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some((cmd, rest)) = args.split_first() else {
        print!("{HELP}");
        eprintln!("xtask: error: no command given");
        return ExitCode::from(2);
    };
    let ws = Workspace::from_env();
    let result = match cmd.as_str() {
        "help" | "-h" | "--help" => {
            print!("{HELP}");
            Ok(())
        }
        "render" => render(&ws, rest),
        "test" => test(&ws, rest),
        "bench" => bench(&ws, rest),
        "report" => report(&ws, rest),
        "validate-shaders" => validate_shaders(&ws, rest),
        "driver" => match rest {
            [] => driver::ensure(),
            [flag] if flag == "--backport" => driver::ensure_backport(),
            _ => Err(Failure::new(format!("driver takes only --backport, not {rest:?}"), 2)),
        },
        "albedo-tables" => proc::run_step(
            "cargo run --release --example albedo_tables",
            ws.cargo().args(["run", "--release", "--example", "albedo_tables", "--"]).arg(ws.root.join("src/render")),
        ),
        "gallery" => gallery(&ws, rest),
        "fuzz" => fuzz::run(&ws, rest),
        "docker" => docker(&ws, rest),
        other => Err(Failure::new(
            format!("unknown command `{other}` (see `cargo xtask help`)"),
            2,
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("xtask: error: {}", f.message);
            ExitCode::from(u8::try_from(f.code).ok().filter(|&c| c != 0).unwrap_or(1))
        }
    }
}

fn render(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    let start = Instant::now();
    driver::ensure()?;
    ws.build_strata()?;
    let built = start.elapsed();
    let (args, default_out) = render_args::strata_render_args(user);
    if let Some(out) = default_out.as_ref().and_then(|o| o.parent()) {
        let dir = ws.root.join(out);
        std::fs::create_dir_all(&dir)
            .map_err(|e| Failure::new(format!("cannot create {}: {e}", dir.display()), 1))?;
    }
    proc::run_step("strata render", ws.strata().args(&args))?;
    let total = start.elapsed();
    println!(
        "xtask: render done in {:.1} s in all (build and driver check {:.1} s, strata {:.1} s)",
        total.as_secs_f64(),
        built.as_secs_f64(),
        (total - built).as_secs_f64()
    );
    Ok(())
}

fn nextest_available(ws: &Workspace) -> bool {
    ws.cargo()
        .args(["nextest", "--version"])
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn test(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    let start = Instant::now();
    driver::ensure()?;
    let nextest = nextest_available(ws);
    if !nextest {
        println!("xtask: cargo-nextest not found (cargo install cargo-nextest); using cargo test");
    }
    // The platform probes first, their report shown (fma, reassociation, subnormals, NaN and Inf
    // on the adapter found): what every numerical test after them assumes. This builds what
    // the suite runs, so it costs no build of its own.
    let mut probes = ws.cargo();
    probes.env("STRATA_REQUIRE_GPU", "1");
    if nextest {
        probes.args(["nextest", "run", "--release", "--workspace", "--no-capture", "-E", "test(=hard_platform::a_platform_probes)"]);
    } else {
        probes.args(["test", "--release", "--test", "gpu", "a_platform_probes", "--", "--nocapture"]);
    }
    proc::run_step("the platform probes", &mut probes)?;
    let mut suite = ws.cargo();
    suite.env("STRATA_REQUIRE_GPU", "1");
    let step = if nextest {
        suite.args(["nextest", "run", "--release", "--workspace"]);
        "cargo nextest run --release --workspace"
    } else {
        suite.args(["test", "--release", "--workspace"]);
        "cargo test --release --workspace"
    };
    suite.args(user);
    proc::run_step(step, &mut suite)?;
    // The library as another crate would take it: without the command, the lab and the test
    // harness (and clap, which only the command uses).
    let mut library = ws.cargo();
    library.args(["check", "--release", "--lib", "--no-default-features"]);
    proc::run_step("cargo check --release --lib --no-default-features", &mut library)?;
    ws.build_strata()?;
    interop::run(ws)?;
    let exr = if interop::skip_requested() {
        "EXR interoperability check skipped"
    } else {
        "EXR interoperability check passed"
    };
    println!(
        "xtask: test: the suite passed, {exr}; {:.1} s in all",
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The image docs/batch/k8s-*.yaml run: `docker build` where Docker is installed.
fn docker(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    if proc::on_path("docker").is_none() {
        return Err(Failure::new(
            "docker is not installed on this machine (no `docker` on PATH), so no image was built; \
             on one with Docker, `cargo xtask docker` runs `docker build -t strata:latest .`",
            1,
        ));
    }
    // The client alone cannot build: it needs a daemon to talk to.
    let daemon = proc::command("docker").args(["info", "--format", "{{.ServerVersion}}"]).stdout(Stdio::null()).stderr(Stdio::null()).status();
    if !daemon.is_ok_and(|s| s.success()) {
        return Err(Failure::new(
            "docker is installed but its daemon does not answer (`docker info` fails: start dockerd, or check DOCKER_HOST), so no image was built",
            1,
        ));
    }
    let mut build = proc::command("docker");
    build.args(["build", "-t", "strata:latest"]).args(user).arg(".").current_dir(&ws.root);
    proc::run_step("docker build -t strata:latest .", &mut build)
}

fn bench(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    driver::ensure()?;
    let (peer, args) = peer::split_args(user)?;
    ws.build_strata()?;
    let mut command = ws.strata();
    command.arg("bench").args(&args);
    if peer {
        match peer::mitsuba(ws) {
            Ok(setup) => {
                command.arg("--peer-python").arg(&setup.python);
                if let Some(llvm) = &setup.llvm {
                    command.env("DRJIT_LIBLLVM_PATH", llvm);
                }
            }
            Err(f) => println!("xtask: skipping the Mitsuba comparison: {}", f.message),
        }
    }
    proc::run_step("strata bench", &mut command)
}

fn report(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    driver::ensure()?;
    ws.build_strata()?;
    let named = user.iter().any(|a| a == "-o" || a == "--output" || a.starts_with("--output="));
    let output: &[&str] = if named { &[] } else { &["-o", "report"] };
    proc::run_step("strata report", ws.strata().arg("report").args(output).args(user))
}

fn gallery(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    ws.build_strata()?;
    let dir = ws.root.join("out");
    std::fs::create_dir_all(&dir).map_err(|e| Failure::new(format!("cannot create {}: {e}", dir.display()), 1))?;
    proc::run_step("strata gallery", ws.strata().args(["gallery", "-o", "out/gallery.png"]).args(user))
}

fn validate_shaders(ws: &Workspace, user: &[String]) -> Result<(), Failure> {
    ws.build_strata()?;
    proc::run_step(
        "strata validate-shaders",
        ws.strata().arg("validate-shaders").args(user),
    )
}
