//! Strata: a progressive Monte Carlo path tracer. The renderer is WGSL compute shaders on wgpu
//! (any Vulkan, Metal or DX12 GPU, or Mesa's lavapipe without one); a CPU reference kernel in Rust
//! computes the same estimator on the same sample stream, and the tests hold the two together.
//!
//! The modules, bottom layer first; each uses only the layers below it (`tests/cpu/layers.rs`):
//!
//! | layer | module | what | shader twin |
//! |---|---|---|---|
//! | 0 | [`image`] | EXR and PNG output, a small canvas for pictures | |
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
pub mod image;
#[cfg(feature = "lab")]
pub mod lab;
pub mod render;
pub mod scene;
pub mod watch;
