//! The library's examples on the CPU reference.

use crate::common::examples::*;

#[test]
fn the_render_gltf_example_renders_what_the_command_renders_on_the_cpu() {
    render_gltf_renders_what_the_command_renders("cpu");
}

#[test]
fn the_compare_samplers_example_prints_every_samplers_error_on_the_cpu() {
    compare_samplers_prints_every_samplers_error("cpu");
}
