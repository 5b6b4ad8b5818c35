//! The `obvhs` crate's BVH2 (PLOC, reinsertion, leaf collapse: Meister and Bittner 2018; Bittner
//! et al. 2013) laid out as Strata's own trees: a reference for Strata's builder in
//! `strata bench --only bvh`.

use super::{Bvh, BvhNode, MAX_DEPTH, MAX_LEAF_SIZE};
use glam::Vec3;

/// A tree over the boxes by `obvhs::bvh2::builder::build_bvh2` with `params`, depth first as
/// `Bvh::build_over_boxes` lays it out; None where it is deeper than the traversal stack holds
/// or a leaf holds more than `MAX_LEAF_SIZE` triangles.
pub fn build(boxes: &[(Vec3, Vec3)], params: obvhs::BvhBuildParams) -> Option<Bvh> {
    if boxes.is_empty() {
        return Some(Bvh::build_over_boxes(boxes));
    }
    let aabbs: Vec<obvhs::aabb::Aabb> = boxes.iter().map(|&(lo, hi)| obvhs::aabb::Aabb::new(lo.into(), hi.into())).collect();
    let mut core_time = std::time::Duration::ZERO;
    let tree = obvhs::bvh2::builder::build_bvh2(&aabbs, params, &mut core_time);
    let mut out = Bvh { nodes: Vec::with_capacity(tree.nodes.len()), triangle_order: Vec::with_capacity(boxes.len()), depth: 0 };
    // (obvhs node, depth, the Strata node whose second child it is)
    let mut stack = vec![(0usize, 1usize, None::<usize>)];
    while let Some((i, depth, parent)) = stack.pop() {
        let node = &tree.nodes[i];
        let index = out.nodes.len();
        if let Some(p) = parent {
            out.nodes[p].left_first = index as u32;
        }
        out.depth = out.depth.max(depth);
        let (first, count) = (node.first_index as usize, node.prim_count as usize);
        out.nodes.push(BvhNode {
            bounds_min: Vec3::from(node.aabb.min).to_array(),
            left_first: out.triangle_order.len() as u32,
            bounds_max: Vec3::from(node.aabb.max).to_array(),
            count: count as u32,
        });
        if count > 0 {
            out.triangle_order.extend(&tree.primitive_indices[first..first + count]);
        } else {
            // The first child next (popped first), the second after its subtree.
            stack.push((first + 1, depth + 1, Some(index)));
            stack.push((first, depth + 1, None));
        }
    }
    (out.depth <= MAX_DEPTH && out.nodes.iter().all(|n| n.count as usize <= MAX_LEAF_SIZE)).then_some(out)
}
