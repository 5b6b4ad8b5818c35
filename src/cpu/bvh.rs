//! Twin of `shaders/lib/bvh.wgsl`: the same traversal order over the same eight-wide nodes.

use super::intersect::{NO_HIT, WatertightRay, intersect_aabb, intersect_triangle, prepare_watertight_ray, safe_inverse};
use super::alpha::stops_at;
use super::motion::{moving_positions, still_positions};
use crate::bvh::wide::{EMPTY_CHILD, LEAF, WIDTH, WideBvhNode, leaf_range};
use crate::bvh::{NO_NODE, TREE_ALPHA, TREE_MOVING};
use crate::device_data::scene_data::SceneData;
use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestHit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
    pub triangle: u32,
}

/// A child and the distance to its box (`f32::MAX` where missed).
#[derive(Clone, Copy)]
struct Candidate {
    t: f32,
    child: u32,
}

/// A sorting network's step: puts the nearer of a and b first (a first on a tie).
fn order_pair(c: &mut [Candidate; WIDTH], a: usize, b: usize) {
    if c[b].t < c[a].t {
        c.swap(a, b);
    }
}

fn child_candidate(node: &WideBvhNode, k: usize, origin: Vec3, inverse_direction: Vec3, t_max: f32) -> Candidate {
    let (lo, hi) = node.child_box(k);
    let t = intersect_aabb(origin, inverse_direction, Vec3::from(lo), Vec3::from(hi), t_max);
    Candidate { t: if node.child(k) == EMPTY_CHILD { f32::MAX } else { t }, child: node.child(k) }
}

/// Sorts eight candidates in 19 steps (Knuth, The Art of Computer Programming 3, 5.3.4: the
/// fewest comparators for eight inputs).
const SORTING_NETWORK: [(usize, usize); 19] = [
    (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7), (0, 1), (2, 3), (4, 5), (6, 7),
    (2, 4), (3, 5), (1, 4), (3, 6), (1, 2), (3, 4), (5, 6),
];

/// One tree from its root node `root`, from the closest hit `found` so far.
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
    let mut stack = [0u32; crate::bvh::MAX_DEPTH];
    let mut stack_size = 0;
    let mut current = root;
    loop {
        if current & LEAF != 0 {
            let (first, count) = leaf_range(current);
            for i in first..first + count {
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
            let node = &scene.scene.nodes[current as usize];
            let mut c: [Candidate; WIDTH] = std::array::from_fn(|k| child_candidate(node, k, origin, inverse_direction, closest.t));
            for (a, b) in SORTING_NETWORK {
                order_pair(&mut c, a, b);
            }
            // The hits are now first: the farther ones go on the stack, the nearest is next.
            for k in (1..WIDTH).rev() {
                if c[k].t != f32::MAX {
                    stack[stack_size] = c[k].child;
                    stack_size += 1;
                }
            }
            if c[0].t != f32::MAX {
                current = c[0].child;
                continue;
            }
        }
        if stack_size == 0 {
            break;
        }
        stack_size -= 1;
        current = stack[stack_size];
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
