//! The four-wide tree that `shaders/lib/bvh.wgsl` and its twin `cpu::bvh` traverse (four-wide
//! trees for SIMD traversal: Dammertz, Hanika and Keller, "Shallow Bounding Volume Hierarchies
//! for Fast SIMD Ray Tracing of Incoherent Rays", 2008): the binary tree collapsed, each wide
//! node opening its largest interior child until it has four. A ray takes about half as many
//! steps, each testing four boxes fetched together; a node holds its children's boxes, so a step
//! fetches no box it does not test.

use super::{Aabb, BvhNode, MAX_DEPTH, MAX_LEAF_SIZE, NO_NODE};
use crate::gpu::layouts::WideBvhNode;

pub const WIDTH: usize = 4;
/// A child reference with this bit set is a leaf (`leaf`); without it, a wide node's index.
pub const LEAF: u32 = 1 << 31;
/// A leaf reference holds its first triangle slot in these low bits and its count less one in
/// the four above them.
pub const LEAF_FIRST_BITS: u32 = 27;
/// An unused child slot; its box is never counted as hit.
pub const EMPTY_CHILD: u32 = u32::MAX;

/// The reference to a leaf of triangle slots `first .. first + count` (1 to `MAX_LEAF_SIZE`).
pub fn leaf(first: u32, count: u32) -> u32 {
    assert!((1..=MAX_LEAF_SIZE as u32).contains(&count), "a leaf of {count} triangles");
    assert!(first + count <= 1 << LEAF_FIRST_BITS, "more than 2^27 triangle slots");
    LEAF | (count - 1) << LEAF_FIRST_BITS | first
}

/// A leaf reference's (first slot, count).
pub fn leaf_range(child: u32) -> (u32, u32) {
    (child & ((1 << LEAF_FIRST_BITS) - 1), ((child >> LEAF_FIRST_BITS) & 0xf) + 1)
}

/// Collapses each binary tree (from `roots`, `NO_NODE` where absent) of `binary` into wide nodes,
/// depth first, every tree's after the previous one's; returns them and each tree's root (a wide
/// node, `NO_NODE` where absent). One empty node where there are no trees, since the GPU's
/// texture cannot be empty.
pub fn collapse(binary: &[BvhNode], roots: [u32; 4]) -> (Vec<WideBvhNode>, [u32; 4]) {
    // Each binary node's height: the interior levels on its longest path down, which bounds the
    // stack entries a traversal of it pushes (one per level).
    let mut heights = vec![0usize; binary.len()];
    for i in (0..binary.len()).rev() {
        let n = &binary[i];
        if n.count == 0 && n.left_first as usize > i {
            heights[i] = 1 + heights[i + 1].max(heights[n.left_first as usize]);
        }
    }
    let mut collapser = Collapser { binary, heights, nodes: Vec::new() };
    let wide_roots = roots.map(|root| if root == NO_NODE { NO_NODE } else { collapser.emit(root, 0) });
    if collapser.nodes.is_empty() {
        collapser.nodes.push(WideBvhNode::default());
    }
    (collapser.nodes, wide_roots)
}

struct Collapser<'a> {
    binary: &'a [BvhNode],
    heights: Vec<usize>,
    nodes: Vec<WideBvhNode>,
}

impl Collapser<'_> {
    fn is_interior(&self, i: u32) -> bool {
        self.binary[i as usize].count == 0
    }

    /// Appends the wide node for binary node `node` and its subtree; returns its index. `pending`
    /// bounds the entries on the traversal stack on arrival. A wide node of w children pushes up
    /// to w - 1 more, so it takes as many as keep `pending + w - 1 + height` (of its tallest
    /// child) within `MAX_DEPTH`: two always do, since the binary tree's depth is within it.
    fn emit(&mut self, node: u32, pending: usize) -> u32 {
        let half_area = |n: &BvhNode| Aabb { min: n.bounds_min.into(), max: n.bounds_max.into() }.half_area();
        let within_bound = |children: &[u32]| {
            pending + children.len() - 1 + children.iter().map(|&c| self.heights[c as usize]).max().unwrap_or(0) <= MAX_DEPTH
        };
        let n = self.binary[node as usize];
        let mut children = if self.is_interior(node) { vec![node + 1, n.left_first] } else { vec![node] };
        while children.len() < WIDTH {
            let largest = (0..children.len())
                .filter(|&k| self.is_interior(children[k]))
                .max_by(|&a, &b| half_area(&self.binary[children[a] as usize]).total_cmp(&half_area(&self.binary[children[b] as usize])));
            let Some(k) = largest else { break };
            let c = children[k];
            let mut wider = children.clone();
            wider.splice(k..=k, [c + 1, self.binary[c as usize].left_first]);
            if !within_bound(&wider) {
                break;
            }
            children = wider;
        }
        let index = self.nodes.len();
        self.nodes.push(WideBvhNode::default()); // filled in once its children are placed
        let mut wide = WideBvhNode { children: [EMPTY_CHILD; WIDTH], ..Default::default() };
        for (k, &c) in children.iter().enumerate() {
            let b = self.binary[c as usize];
            [wide.min_x[k], wide.min_y[k], wide.min_z[k]] = b.bounds_min;
            [wide.max_x[k], wide.max_y[k], wide.max_z[k]] = b.bounds_max;
            wide.children[k] = if self.is_interior(c) { self.emit(c, pending + children.len() - 1) } else { leaf(b.left_first, b.count) };
        }
        self.nodes[index] = wide;
        index as u32
    }
}
