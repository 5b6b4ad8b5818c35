//! The eight-wide tree that `shaders/lib/bvh.wgsl` and its twin `cpu::bvh` traverse (wide trees
//! for SIMD traversal: Dammertz, Hanika and Keller, "Shallow Bounding Volume Hierarchies for Fast
//! SIMD Ray Tracing of Incoherent Rays", 2008): the binary tree collapsed, each wide node opening
//! its largest interior child until it has eight. A ray takes about a third as many steps as in
//! the binary tree, each testing eight boxes fetched together; a node holds its children's boxes,
//! so a step fetches no box it does not test. Eight beat four on lavapipe (docs/perf.md), where a
//! traversal step costs all eight lanes whatever they do, so fewer steps matter more than the
//! empty slots' box tests.

use bytemuck::{Pod, Zeroable};

use super::{Aabb, BvhNode, MAX_DEPTH, MAX_LEAF_SIZE, NO_NODE};

/// `shaders/lib/scene.wgsl`: four of a wide node's children (`WideBvhNode`): their
/// boxes, axis by axis (seven texels). `children[k]` is a child reference (`leaf`: a
/// node's index or a leaf's triangle range) or `EMPTY_CHILD`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ChildQuad {
    pub min_x: [f32; 4],
    pub max_x: [f32; 4],
    pub min_y: [f32; 4],
    pub max_y: [f32; 4],
    pub min_z: [f32; 4],
    pub max_z: [f32; 4],
    pub children: [u32; 4],
}

pub const WIDTH: usize = 8;
/// A node's children come in quads of four (`ChildQuad`, seven texels each).
pub const QUADS: usize = WIDTH / 4;
/// A child reference with this bit set is a leaf (`leaf`); without it, a wide node's index.
pub const LEAF: u32 = 1 << 31;
/// A leaf reference holds its first triangle slot in these low bits and its count less one in
/// the four above them.
pub const LEAF_FIRST_BITS: u32 = 27;
/// An unused child slot; its box is never counted as hit.
pub const EMPTY_CHILD: u32 = u32::MAX;

/// A node of the wide tree, as the GPU reads it (14 texels: `load_child_quad` in
/// `shaders/lib/scene.wgsl`). Its used children come first.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct WideBvhNode {
    pub quads: [ChildQuad; QUADS],
}

impl Default for WideBvhNode {
    fn default() -> Self {
        WideBvhNode { quads: [ChildQuad { children: [EMPTY_CHILD; 4], ..Default::default() }; QUADS] }
    }
}

impl WideBvhNode {
    /// Child `k`'s reference (`EMPTY_CHILD` where unused).
    pub fn child(&self, k: usize) -> u32 {
        self.quads[k / 4].children[k % 4]
    }

    /// Child `k`'s box (min, max).
    pub fn child_box(&self, k: usize) -> ([f32; 3], [f32; 3]) {
        let (q, j) = (&self.quads[k / 4], k % 4);
        ([q.min_x[j], q.min_y[j], q.min_z[j]], [q.max_x[j], q.max_y[j], q.max_z[j]])
    }

    /// The references of the used children.
    pub fn used_children(&self) -> impl Iterator<Item = u32> + Clone + '_ {
        (0..WIDTH).map(|k| self.child(k)).filter(|&c| c != EMPTY_CHILD)
    }

    fn set_child(&mut self, k: usize, bounds_min: [f32; 3], bounds_max: [f32; 3], child: u32) {
        let (q, j) = (&mut self.quads[k / 4], k % 4);
        [q.min_x[j], q.min_y[j], q.min_z[j]] = bounds_min;
        [q.max_x[j], q.max_y[j], q.max_z[j]] = bounds_max;
        q.children[j] = child;
    }
}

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
        let mut wide = WideBvhNode::default();
        for (k, &c) in children.iter().enumerate() {
            let b = self.binary[c as usize];
            let child = if self.is_interior(c) { self.emit(c, pending + children.len() - 1) } else { leaf(b.left_first, b.count) };
            wide.set_child(k, b.bounds_min, b.bounds_max, child);
        }
        self.nodes[index] = wide;
        index as u32
    }
}
