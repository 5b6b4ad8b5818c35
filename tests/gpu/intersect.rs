//! Intersection on the GPU (the WGSL traversal, `shaders/test/trace_test.wgsl`): triangles,
//! boxes, traversal and self-intersection, with their hard cases (docs/hard-cases.md), every
//! check written once in `tests/common/intersect.rs`.

use crate::common::intersect::*;
use crate::context;
use strata::device_data::scene_data::SceneData;
use strata::gpu::harness::run_scene_kernel;

fn gpu_trace(gpu: &strata::gpu::GpuContext) -> impl Fn(&SceneData, &[TraceQuery]) -> Vec<[f32; 4]> + '_ {
    move |data, queries| run_scene_kernel(gpu, data, "test/trace_test.wgsl", "trace_test", queries, queries.len(), [f32::NAN; 4]).unwrap()
}

#[test]
fn watertight_sphere_never_lets_a_ray_escape() {
    let Some(gpu) = context() else { return };
    check_watertight_sphere(&gpu_trace(&gpu));
}

#[test]
fn shared_edges_are_hit_exactly_once() {
    let Some(gpu) = context() else { return };
    check_shared_edges_hit_once(&gpu_trace(&gpu));
}

#[test]
fn degenerate_triangles_are_never_hit() {
    let Some(gpu) = context() else { return };
    check_degenerate_triangles(&gpu_trace(&gpu));
}

#[test]
fn tiny_triangles_hit_like_large_ones() {
    let Some(gpu) = context() else { return };
    check_tiny_triangles(&gpu_trace(&gpu));
}

#[test]
fn large_coordinates_and_grazing_rays_agree_with_f64() {
    let Some(gpu) = context() else { return };
    check_large_coordinates_and_grazing_rays(&gpu_trace(&gpu));
}

#[test]
fn slab_tests_with_zero_components_and_origins_on_faces() {
    let Some(gpu) = context() else { return };
    check_slab_edge_cases(&gpu_trace(&gpu));
}

#[test]
fn spawned_rays_never_hit_their_own_triangle() {
    let Some(gpu) = context() else { return };
    check_self_intersection(&|data, queries| {
        run_scene_kernel(&gpu, data, "test/trace_test.wgsl", "spawn_test", queries, queries.len(), [f32::NAN; 4]).unwrap()
    });
}

#[test]
fn scaled_cornell_boxes_render_like_the_unscaled_one() {
    use strata::render::{Device, RenderSettings, render};
    let Some(gpu) = context() else { return };
    check_scaled_scenes_render_alike(&|data, width, height, spp| {
        render(data, &RenderSettings { width, height, spp, ..Default::default() }, Device::Gpu, Some(&gpu), |_| {}).unwrap().film
    });
}
