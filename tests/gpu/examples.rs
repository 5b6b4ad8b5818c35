//! The library's examples on the GPU.

use crate::common::examples::*;

#[test]
fn the_render_gltf_example_renders_what_the_command_renders_on_the_gpu() {
    if crate::context().is_some() {
        render_gltf_renders_what_the_command_renders("gpu");
    }
}

#[test]
fn the_compare_samplers_example_prints_every_samplers_error_on_the_gpu() {
    if crate::context().is_some() {
        compare_samplers_prints_every_samplers_error("gpu");
    }
}
