//! Trees that test the traversal stack's bound.

use glam::Vec3;
use strata::bvh::wide::LEAF;
use strata::bvh::{Bvh, BvhNode, NO_NODE};
use strata::device_data::scene_data::SceneData;

/// The camera of `nested_pairs`: inside every box; a ray from it along +(1, 1, 1) hits only the
/// pair `hit`'s second triangle.
pub const NESTED_PAIRS_EYE: Vec3 = Vec3::new(1e-3, 1.2e-3, 1.4e-3);

/// Pairs of triangles spanning the corner boxes [0, s]^3 (to within 0.001), s = 4 * 0.9^k for
/// pair k of `levels + 1`, so that each pair's box is larger than all the later pairs' together.
/// Every pair's first triangle lies in a plane y - x = e and its second in a plane z - y = f (e
/// and f below zero, different for every pair: no two triangles are coplanar), which a ray from
/// `NESTED_PAIRS_EYE` along +(1, 1, 1) never crosses; but the second triangle of pair `hit` lies
/// in the plane x + y + z = 0.95 s, which it does.
pub fn nested_pairs(levels: usize, hit: usize) -> Vec<[Vec3; 3]> {
    let mut triangles = Vec::new();
    for k in 0..=levels {
        let s = 4.0 * 0.9f32.powi(k as i32);
        let (e, f) = (-1e-3 * (k + 1) as f32 / levels as f32, -0.9e-3 * (k + 1) as f32 / levels as f32);
        triangles.push([Vec3::new(0.0, e, 0.0), Vec3::new(s, s + e, 0.0), Vec3::new(0.0, e, s)]);
        triangles.push(if k == hit {
            [Vec3::X, Vec3::Y, Vec3::Z].map(|axis| 0.95 * s * axis)
        } else {
            [Vec3::new(0.0, 0.0, f), Vec3::new(0.0, s, s + f), Vec3::new(s, 0.0, f)]
        });
    }
    triangles
}

/// A binary tree over `nested_pairs`' boxes, one spine node per pair: the spine's remainder first,
/// then its pair (an interior node of two single-triangle leaves); as deep as `MAX_DEPTH` allows
/// for 62 levels. A ray inside every box, which hits every box at distance 0, visits the first
/// child first and leaves the pair on the stack: it fills the stack to the bound.
pub fn spine_tree(boxes: &[(Vec3, Vec3)]) -> Bvh {
    let levels = boxes.len() / 2 - 1;
    let node = |range: std::ops::Range<usize>, left_first: usize, count: usize| {
        let (lo, hi) = boxes[range].iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), b| (lo.min(b.0), hi.max(b.1)));
        BvhNode { bounds_min: lo.to_array(), left_first: left_first as u32, bounds_max: hi.to_array(), count: count as u32 }
    };
    // Depth first: spine node k over triangles 2k.., spine node k + 1's subtree right after it,
    // then pair k (3 nodes); the last spine node is a pair itself.
    let mut nodes = vec![BvhNode::default(); 4 * levels + 3];
    let mut emit = |k: usize, at: usize| -> usize {
        let first = 2 * k;
        let pair = |at: usize, nodes: &mut Vec<BvhNode>| {
            nodes[at] = node(first..first + 2, at + 2, 0);
            nodes[at + 1] = node(first..first + 1, first, 1);
            nodes[at + 2] = node(first + 1..first + 2, first + 1, 1);
        };
        if k == levels {
            pair(at, &mut nodes);
            return at + 3;
        }
        // The subtree of spine node k + 1 takes 4 (levels - k - 1) + 3 nodes.
        let second = at + 1 + 4 * (levels - k - 1) + 3;
        nodes[at] = node(first..boxes.len(), second, 0);
        pair(second, &mut nodes);
        at + 1
    };
    let mut at = 0;
    for k in 0..=levels {
        at = emit(k, at);
    }
    Bvh { nodes, triangle_order: (0..boxes.len() as u32).collect(), depth: levels + 2 }
}

/// The most entries a traversal of `data`'s wide trees can hold: a node of w children leaves up
/// to w - 1 on the stack on the way down.
pub fn deepest_stack(data: &SceneData) -> usize {
    let mut deepest = 0;
    let mut stack: Vec<(u32, usize)> = data.params.tree_roots.iter().filter(|&&r| r != NO_NODE).map(|&r| (r, 0)).collect();
    while let Some((node, pending)) = stack.pop() {
        let children = data.scene.nodes[node as usize].used_children();
        let pushed = pending + children.clone().count() - 1;
        deepest = deepest.max(pushed);
        stack.extend(children.filter(|&c| c & LEAF == 0).map(|c| (c, pushed)));
    }
    deepest
}
