//! Twin of `shaders/lib/bvh.wgsl`: the same traversal order over the same flat nodes.

use super::intersect::{NO_HIT, WatertightRay, intersect_aabb, intersect_triangle, prepare_watertight_ray, safe_inverse};
use super::alpha::stops_at;
use super::motion::{moving_positions, still_positions};
use crate::bvh::{NO_NODE, TREE_ALPHA, TREE_MOVING};
use crate::gpu::layouts::BvhNode;
use crate::render::scene_data::SceneData;
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestHit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
    pub triangle: u32,
}

/// One tree from `root`, from the closest hit `found` so far.
#[allow(clippy::too_many_arguments)] // the WGSL twin's parameters
pub fn traverse_tree(
    scene: &SceneData,
    ray: &WatertightRay,
    inverse_direction: Vec3,
    root: u32,
    found: ClosestHit,
    any_hit: bool,
    time: f32,
    moving: bool,
    alpha: bool,
) -> ClosestHit {
    let mut closest = found;
    let origin = ray.origin;
    let nodes = &scene.nodes;
    let bounds = |n: &BvhNode| (Vec3::from(n.bounds_min), Vec3::from(n.bounds_max));
    let mut stack = [0u32; crate::bvh::MAX_DEPTH];
    let mut stack_size = 0;
    let mut node_index = root;
    let mut node = nodes[root as usize];
    let (lo, hi) = bounds(&node);
    if intersect_aabb(origin, inverse_direction, lo, hi, closest.t) == f32::MAX {
        return closest;
    }
    loop {
        if node.count > 0 {
            for i in node.left_first..node.left_first + node.count {
                let [p0, p1, p2] = if moving { moving_positions(scene, i, time) } else { still_positions(scene, i) };
                let h = intersect_triangle(ray, p0, p1, p2, closest.t);
                if h.hit && (!alpha || stops_at(scene, i, h.b1, h.b2, origin, inverse_direction)) {
                    closest = ClosestHit { t: h.t, b1: h.b1, b2: h.b2, triangle: i };
                    if any_hit {
                        return closest;
                    }
                }
            }
        } else {
            let first = node_index + 1;
            let second = node.left_first;
            let (a, b) = (nodes[first as usize], nodes[second as usize]);
            let (a_lo, a_hi) = bounds(&a);
            let (b_lo, b_hi) = bounds(&b);
            let t_first = intersect_aabb(origin, inverse_direction, a_lo, a_hi, closest.t);
            let t_second = intersect_aabb(origin, inverse_direction, b_lo, b_hi, closest.t);
            let (hit_first, hit_second) = (t_first != f32::MAX, t_second != f32::MAX);
            if hit_first && hit_second {
                stack[stack_size] = if t_first <= t_second { second } else { first };
                stack_size += 1;
            }
            if hit_first && (!hit_second || t_first <= t_second) {
                (node_index, node) = (first, a);
                continue;
            }
            if hit_second {
                (node_index, node) = (second, b);
                continue;
            }
        }
        if stack_size == 0 {
            break;
        }
        stack_size -= 1;
        node_index = stack[stack_size];
        node = nodes[node_index as usize];
    }
    closest
}

/// Each kind of triangle's tree (`bvh::SplitBvh`), in the order of their `TREE_*` bits.
pub fn traverse_bvh(scene: &SceneData, origin: Vec3, direction: Vec3, t_max: f32, any_hit: bool, time: f32) -> ClosestHit {
    let mut closest = ClosestHit { t: t_max, b1: 0.0, b2: 0.0, triangle: NO_HIT };
    if scene.params.triangle_count == 0 {
        return closest;
    }
    let ray = prepare_watertight_ray(origin, direction);
    let inverse_direction = safe_inverse(direction);
    for (kind, &root) in scene.params.tree_roots.iter().enumerate() {
        if root != NO_NODE && !(any_hit && closest.triangle != NO_HIT) {
            let (moving, alpha) = (kind & TREE_MOVING != 0, kind & TREE_ALPHA != 0);
            closest = traverse_tree(scene, &ray, inverse_direction, root, closest, any_hit, time, moving, alpha);
        }
    }
    closest
}

pub fn trace_closest(scene: &SceneData, origin: Vec3, direction: Vec3, time: f32) -> ClosestHit {
    traverse_bvh(scene, origin, direction, f32::MAX, false, time)
}

pub fn trace_occluded(scene: &SceneData, origin: Vec3, direction: Vec3, t_max: f32, time: f32) -> bool {
    traverse_bvh(scene, origin, direction, t_max, true, time).triangle != NO_HIT
}
