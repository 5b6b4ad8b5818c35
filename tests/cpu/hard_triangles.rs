//! Hard cases, triangles and boxes (docs/hard-cases.md), on the CPU reference.

use crate::common::hard::*;

#[test]
fn watertight_sphere_never_lets_a_ray_escape() {
    check_watertight_sphere(&cpu_trace);
}

#[test]
fn shared_edges_are_hit_exactly_once() {
    check_shared_edges_hit_once(&cpu_trace);
}

#[test]
fn degenerate_triangles_are_never_hit() {
    check_degenerate_triangles(&cpu_trace);
}

#[test]
fn tiny_triangles_hit_like_large_ones() {
    check_tiny_triangles(&cpu_trace);
}

#[test]
fn large_coordinates_and_grazing_rays_agree_with_f64() {
    check_large_coordinates_and_grazing_rays(&cpu_trace);
}

#[test]
fn slab_tests_with_zero_components_and_origins_on_faces() {
    check_slab_edge_cases(&cpu_trace);
}
