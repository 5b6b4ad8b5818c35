//! Strata: a progressive Monte Carlo path tracer. The renderer is WGSL compute shaders on wgpu
//! (any Vulkan, Metal or DX12 GPU, or Mesa's lavapipe without one); a CPU reference kernel in Rust
//! computes the same estimator on the same sample stream, and the tests hold the two together.
//!
//! # Rendering from another crate
//!
//! A [`render::job::Job`] loads a scene (.gltf, .glb, or a .toml settings file) and checks the
//! settings against it; a [`render::Renderer`] renders it progressively, a pass at a time:
//!
//! ```no_run
//! use strata::render::{Device, Renderer, job::Job, settings::Settings};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let mut flags = Settings::default(); // every settings-file key, as a field
//! flags.film.width = Some(256);
//! flags.film.spp = Some(64);
//! let job = Job::prepare(Some("scenes/cornell-box.gltf".as_ref()), &flags)?;
//! let gpu = strata::gpu::GpuContext::new().ok(); // any wgpu adapter, lavapipe included
//! let device = if gpu.is_some() { Device::Gpu } else { Device::Cpu };
//! let mut renderer = Renderer::new(&job.data, &job.settings, device, gpu.as_ref())?;
//! while renderer.pass()? {
//!     println!("{} samples per pixel", renderer.progress().spp);
//! }
//! let out = renderer.finish()?;
//! let image = strata::device_data::film::film_image(out.width, out.height, &out.film);
//! strata::image::write_exr("cornell.exr".as_ref(), &image)?;
//! # Ok(())
//! # }
//! ```
//!
//! Two examples in `examples/` do this in full, and the tests run both on each device:
//! - `render_gltf.rs` (`cargo run --release --example render_gltf -- SCENE OUT.exr [WIDTH [SPP
//!   [gpu|cpu]]]`): a line per pass, then the EXR and a PNG, the image `strata render` writes.
//! - `compare_samplers.rs` (`cargo run --release --example compare_samplers -- [SCENE ...]`): a
//!   reference at 64 times the samples, then each sampler's MSE and relative MSE against it
//!   ([`lab::report::errors`], as `strata report` computes them).
//!
//! `strata = { default-features = false }` is the library without the command, the lab and the
//! test harness (`compare_samplers` needs `lab`).
//!
//! The modules, bottom layer first; each uses only the layers below it (`tests/cpu/layers.rs`):
//!
//! | layer | module | what | shader twin |
//! |---|---|---|---|
//! | 0 | [`image`] | EXR and PNG output, a small canvas for pictures | |
//! | 0 | [`host`] | the memory this process may still take, and what it took | |
//! | 1 | [`scene`] | format-agnostic scene; glTF 2.0 import and animation | |
//! | 1 | [`bvh`] | binned-SAH build, collapsed into eight-wide nodes; still and moving trees | `shaders/lib/bvh.wgsl` (traversal) |
//! | 2 | [`device_data`] | what both devices read: the scene's arrays and the render's choices (`SceneData`), the tables, the WGSL structs' mirrors | `shaders/lib/scene.wgsl` (bindings) |
//! | 3 | [`cpu`] | reference kernel, one module per shader file | `shaders/lib/*.wgsl` |
//! | 3 | [`gpu`] | device, `#import` composer with source map, bind groups, test harness | |
//! | 4 | [`render`] | progressive driver; `render::wavefront`, one fn per stage; jobs and settings files; checkpoints and parts; film tiles and host memory | `shaders/wavefront/*.wgsl` |
//! | 5 | [`watch`] | `render --watch`: shader and scene hot reload, the image rewritten as it converges | |
//! | 5 | [`lab`] | what measures Strata: the bench's parts, the convergence report, effect variants, the scene exported for Mitsuba 3, pictures of samplers and warps | |
//! | 6 | [`cli`] | the command's arguments: each subcommand's flags (the render's are the settings file's keys) | |
//!
//! Twins: `cpu::X` ⇔ `shaders/lib/X.wgsl`, function for function (`tests/cpu/twins.rs` lists
//! the storage accessors and host helpers on one side only), for every X: alpha, bsdf, bvh,
//! camera, color, distribution, environment, film, filter, intersect, light, motion, rng,
//! sampler, sampling, scene, surface and texture (`words.wgsl` and `workgroup.wgsl` have none);
//! and `cpu::wavefront::{generate_camera_rays, intersect_closest, handle_escaped_rays, shade,
//! trace_shadow_rays, accumulate}` ⇔ `shaders/wavefront/<name>.wgsl`. Host-side data for the
//! samplers and distributions is built in `device_data::sampler_data` and `device_data::distributions`;
//! [`lab::pictures`] draws point sets, spectra and warps.

pub mod bvh;
pub mod choice;
#[cfg(feature = "cli")]
pub mod cli;
pub mod cpu;
pub mod device_data;
pub mod gpu;
pub mod host;
pub mod image;
#[cfg(feature = "lab")]
pub mod lab;
pub mod render;
pub mod scene;
pub mod watch;
