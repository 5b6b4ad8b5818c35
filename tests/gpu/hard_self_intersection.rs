//! Hard cases, self-intersection (docs/hard-cases.md), on the GPU.

use crate::common::hard::*;
use crate::context;
use strata::gpu::harness::run_scene_kernel;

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
