//! The `obvhs` crate's BVH2 (PLOC, reinsertion, leaf collapse: Meister and Bittner 2018; Bittner
//! et al. 2013) laid out as Strata's own trees: a reference for Strata's builder in
//! `strata bench --only bvh`.

use super::{Aabb, Bvh, MAX_DEPTH, MAX_LEAF_SIZE, Shape};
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
    let out = Bvh::lay_out(
        0,
        |i| {
            let n = &tree.nodes[i as usize];
            let bounds = Aabb { min: n.aabb.min.into(), max: n.aabb.max.into() };
            let (first, count) = (n.first_index, n.prim_count);
            (bounds, if count > 0 { Shape::Leaf(first as usize..(first + count) as usize) } else { Shape::Interior([first, first + 1]) })
        },
        &tree.primitive_indices,
    );
    (out.depth <= MAX_DEPTH && out.nodes.iter().all(|n| n.count as usize <= MAX_LEAF_SIZE)).then_some(out)
}
