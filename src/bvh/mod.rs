//! Bounding volume hierarchy, built on the host with binned SAH (Wald, "On fast Construction of
//! SAH-based Bounding Volume Hierarchies", 2007), improved by reinsertion (`reinsert`) and
//! flattened depth-first into binary nodes (`BvhNode`) with the triangles reordered to match,
//! then collapsed into the eight-wide tree (`wide`) that `shaders/lib/bvh.wgsl` and its twin
//! `cpu::bvh` traverse.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// A node of the binary tree, depth first: interior nodes (`count == 0`) have their first child
/// right after them and their second child at `left_first`; leaves hold `count` triangles
/// starting at `left_first`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub bounds_min: [f32; 3],
    pub left_first: u32,
    pub bounds_max: [f32; 3],
    pub count: u32,
}

/// No binary tree is deeper than this, and the traversal stack in WGSL holds this many entries
/// (`BVH_STACK_SIZE`): one per level of the binary tree, and `wide::collapse` keeps its trees
/// within the same bound.
pub const MAX_DEPTH: usize = 64;
/// No leaf holds more triangles (a wide child reference has four bits for the count).
pub const MAX_LEAF_SIZE: usize = 16;
/// The most centroid bins per axis a split is chosen among.
pub const MAX_BINS: usize = 64;

#[cfg(feature = "lab")]
pub mod obvhs;
mod reinsert;
pub mod wide;

/// The binned SAH builder's knobs: `SahParams::DEFAULT` renders, the bench
/// (`strata bench --only bvh`) tries others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SahParams {
    /// SAH cost of visiting a node relative to one triangle test.
    pub traversal_cost: f32,
    /// Ranges larger than this are split even where SAH prefers a leaf (1 to `MAX_LEAF_SIZE`).
    pub max_leaf_size: usize,
    /// Centroid bins per axis (2 to `MAX_BINS`): the candidate splits are their boundaries.
    pub bins: usize,
    /// Rounds of reinsertion after the build (`reinsert::optimize`), 0 for none.
    pub reinsertion_passes: u32,
}

impl SahParams {
    /// A binary node costs about one triangle test: the wide traversal (`wide`) visits two or
    /// three binary levels in one step of four or eight box tests, while a leaf's triangles are tested one after
    /// another (docs/perf.md: against traversal cost 2, which suited binary traversal, the GPU
    /// path is 1.12x as fast on the Cornell box and 1.17x to 1.18x with a 100k-triangle sphere).
    /// One round of reinsertion takes most of what it can (the SAH cost of the box with a
    /// 100k-triangle sphere falls from 26.3 to 21.4, and no lower in more rounds).
    pub const DEFAULT: SahParams = SahParams { traversal_cost: 1.0, max_leaf_size: 8, bins: 16, reinsertion_passes: 1 };
}

pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    /// For each triangle slot in BVH order, the index of the input triangle it holds.
    pub triangle_order: Vec<u32>,
    pub depth: usize,
}

/// Triangles by what their test needs: moving ones interpolate their keys, alpha-tested ones
/// look up their material (`TREE_*` bits).
pub const TREE_MOVING: usize = 1;
pub const TREE_ALPHA: usize = 2;
pub const TREE_KINDS: usize = 4;

/// One tree per kind of triangle in one node array, each tree's nodes and triangle slots after
/// the previous one's; `roots[kind]` is a tree's first node, `NO_NODE` where there are no such
/// triangles. Traversal runs each kind's test in its own tree only: on lavapipe both sides of a
/// branch run whatever the lanes take, so one tree holding every kind would pay the moving
/// triangles' interpolation and the alpha test at every triangle.
pub struct SplitBvh {
    pub bvh: Bvh,
    pub roots: [u32; TREE_KINDS],
}

pub const NO_NODE: u32 = u32::MAX;

/// Builds a tree over primitives given by their bounding boxes (min, max).
pub type TreeBuilder<'a> = dyn Fn(&[(Vec3, Vec3)]) -> Bvh + 'a;

impl SplitBvh {
    /// `boxes` bound each triangle over the whole shutter; `kinds[i]` is its `TREE_*` bits;
    /// `build` makes each kind's tree.
    pub fn build(boxes: &[(Vec3, Vec3)], kinds: &[usize], build: &TreeBuilder<'_>) -> SplitBvh {
        let mut bvh = Bvh { nodes: Vec::new(), triangle_order: Vec::new(), depth: 0 };
        let mut roots = [NO_NODE; TREE_KINDS];
        for (kind, root) in roots.iter_mut().enumerate() {
            let set: Vec<u32> = (0..boxes.len() as u32).filter(|&i| kinds[i as usize] == kind).collect();
            if set.is_empty() {
                continue;
            }
            let tree = build(&set.iter().map(|&i| boxes[i as usize]).collect::<Vec<_>>());
            let (node_offset, slot_offset) = (bvh.nodes.len() as u32, bvh.triangle_order.len() as u32);
            *root = node_offset;
            bvh.nodes.extend(tree.nodes.iter().map(|n| BvhNode {
                // An interior node's left_first is its second child; a leaf's, its first triangle slot.
                left_first: n.left_first + if n.count > 0 { slot_offset } else { node_offset },
                ..*n
            }));
            bvh.triangle_order.extend(tree.triangle_order.iter().map(|&slot| set[slot as usize]));
            bvh.depth = bvh.depth.max(tree.depth);
        }
        if bvh.nodes.is_empty() {
            bvh = Bvh::build_over_boxes(&[]);
        }
        SplitBvh { bvh, roots }
    }
}

/// A node of a tree in another layout, as `Bvh::lay_out` reads it.
enum Shape {
    /// Its first and second child.
    Interior([u32; 2]),
    /// Its primitives: this range of the tree's primitive order.
    Leaf(std::ops::Range<usize>),
}

impl Bvh {
    /// A tree in another layout (`node` gives each node's box and shape, `order` the primitives
    /// its leaves' ranges index) laid out depth first as the builder lays out its own: a node's
    /// first child right after it, the leaves' primitives in leaf order.
    fn lay_out(root: u32, node: impl Fn(u32) -> (Aabb, Shape), order: &[u32]) -> Bvh {
        let mut out = Bvh { nodes: Vec::new(), triangle_order: Vec::with_capacity(order.len()), depth: 0 };
        // (node, depth, the laid-out node whose second child it is)
        let mut stack = vec![(root, 1, None::<usize>)];
        while let Some((i, depth, parent)) = stack.pop() {
            let index = out.nodes.len();
            if let Some(p) = parent {
                out.nodes[p].left_first = index as u32;
            }
            out.depth = out.depth.max(depth);
            let (bounds, shape) = node(i);
            let count = if let Shape::Leaf(range) = &shape { range.len() as u32 } else { 0 };
            out.nodes.push(BvhNode { bounds_min: bounds.min.to_array(), left_first: out.triangle_order.len() as u32, bounds_max: bounds.max.to_array(), count });
            match shape {
                Shape::Leaf(range) => out.triangle_order.extend(&order[range]),
                // The first child next (popped first), the second after its subtree.
                Shape::Interior([first, second]) => stack.extend([(second, depth + 1, Some(index)), (first, depth + 1, None)]),
            }
        }
        out
    }
}

#[derive(Clone, Copy)]
struct Aabb {
    min: Vec3,
    max: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };
    fn grow(&mut self, other: &Aabb) {
        self.min = self.min.min(other.min);
        self.max = self.max.max(other.max);
    }
    fn grow_point(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    fn half_area(&self) -> f32 {
        let e = (self.max - self.min).max(Vec3::ZERO);
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

struct Builder<'a> {
    params: SahParams,
    bounds: Vec<Aabb>,
    centroids: Vec<Vec3>,
    order: &'a mut Vec<u32>,
    nodes: Vec<BvhNode>,
    depth: usize,
    /// `find_split`'s per-bin boxes and counts, and the area and count right of each bin.
    bins: Vec<(Aabb, usize)>,
    right: Vec<(f32, usize)>,
}

impl Bvh {
    /// Builds over triangles given by their three vertices.
    pub fn build(triangles: &[[Vec3; 3]]) -> Bvh {
        let boxes: Vec<(Vec3, Vec3)> = triangles
            .iter()
            .map(|t| t.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p))))
            .collect();
        Bvh::build_over_boxes(&boxes)
    }

    /// Builds over primitives given by their bounding boxes (min, max): for a moving triangle,
    /// the box of everywhere it goes while the shutter is open.
    pub fn build_over_boxes(boxes: &[(Vec3, Vec3)]) -> Bvh {
        Bvh::build_with(boxes, SahParams::DEFAULT)
    }

    /// The same with other settings of the builder.
    pub fn build_with(boxes: &[(Vec3, Vec3)], params: SahParams) -> Bvh {
        let mut order: Vec<u32> = (0..boxes.len() as u32).collect();
        if boxes.is_empty() {
            return Bvh { nodes: vec![BvhNode::default()], triangle_order: order, depth: 0 };
        }
        let bounds: Vec<Aabb> = boxes.iter().map(|&(min, max)| Aabb { min, max }).collect();
        let centroids = bounds.iter().map(|b| (b.min + b.max) * 0.5).collect();
        let params = SahParams { bins: params.bins.clamp(2, MAX_BINS), max_leaf_size: params.max_leaf_size.clamp(1, MAX_LEAF_SIZE), ..params };
        let mut builder = Builder { params, bounds, centroids, order: &mut order, nodes: Vec::new(), depth: 0, bins: Vec::new(), right: Vec::new() };
        builder.build_node(0, boxes.len(), 1);
        let Builder { nodes, depth, .. } = builder;
        reinsert::optimize(Bvh { nodes, triangle_order: order, depth }, params.reinsertion_passes)
    }
}

impl Builder<'_> {
    fn range_bounds(&self, start: usize, end: usize) -> (Aabb, Aabb) {
        let mut bounds = Aabb::EMPTY;
        let mut centroid_bounds = Aabb::EMPTY;
        for &i in &self.order[start..end] {
            bounds.grow(&self.bounds[i as usize]);
            centroid_bounds.grow_point(self.centroids[i as usize]);
        }
        (bounds, centroid_bounds)
    }

    /// Appends the node for order[start..end] and its subtree (depth first); returns its index.
    fn build_node(&mut self, start: usize, end: usize, depth: usize) -> u32 {
        self.depth = self.depth.max(depth);
        let (bounds, centroid_bounds) = self.range_bounds(start, end);
        let index = self.nodes.len() as u32;
        self.nodes.push(BvhNode {
            bounds_min: bounds.min.to_array(),
            left_first: start as u32,
            bounds_max: bounds.max.to_array(),
            count: (end - start) as u32,
        });
        let count = end - start;
        if count <= 1 || depth >= MAX_DEPTH {
            return index;
        }
        // Median splits reach leaves of max_leaf_size within this many levels; where SAH splits
        // might not before MAX_DEPTH, the median it is.
        let median_levels = std::iter::successors(Some(count), |&n| (n > self.params.max_leaf_size).then(|| n.div_ceil(2))).count() - 1;
        let split = if depth + median_levels >= MAX_DEPTH {
            self.median_split(start, end, &centroid_bounds)
        } else {
            match self.find_split(start, end, &bounds, &centroid_bounds) {
                Some(mid) => mid,
                // SAH prefers a leaf, but the leaf would be large: split at the median instead.
                None if count > self.params.max_leaf_size => self.median_split(start, end, &centroid_bounds),
                None => return index,
            }
        };
        self.build_node(start, split, depth + 1);
        let second = self.build_node(split, end, depth + 1);
        let node = &mut self.nodes[index as usize];
        node.left_first = second;
        node.count = 0;
        index
    }

    /// Binned SAH over all three axes; partitions `order` and returns the split point, or None
    /// when a leaf is cheaper.
    fn find_split(&mut self, start: usize, end: usize, bounds: &Aabb, centroid_bounds: &Aabb) -> Option<usize> {
        let extent = centroid_bounds.max - centroid_bounds.min;
        let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, bins left of the split)
        for axis in 0..3 {
            if extent[axis] <= 0.0 {
                continue;
            }
            let bin_count = self.params.bins;
            let scale = bin_count as f32 / extent[axis];
            let bins = &mut self.bins;
            bins.clear();
            bins.resize(bin_count, (Aabb::EMPTY, 0));
            for &i in &self.order[start..end] {
                let b = bin_index(self.centroids[i as usize][axis], centroid_bounds.min[axis], scale, bin_count);
                bins[b].0.grow(&self.bounds[i as usize]);
                bins[b].1 += 1;
            }
            // Sweep from the right to get the right-side areas, then from the left.
            let right = &mut self.right;
            right.clear();
            right.resize(bin_count, (0.0, 0));
            let mut acc = Aabb::EMPTY;
            let mut n = 0;
            for b in (1..bin_count).rev() {
                acc.grow(&bins[b].0);
                n += bins[b].1;
                right[b] = (acc.half_area(), n);
            }
            let mut acc = Aabb::EMPTY;
            let mut n = 0;
            for b in 0..bin_count - 1 {
                acc.grow(&bins[b].0);
                n += bins[b].1;
                let (right_area, right_count) = right[b + 1];
                if n == 0 || right_count == 0 {
                    continue;
                }
                let cost = acc.half_area() * n as f32 + right_area * right_count as f32;
                if best.is_none_or(|(c, _, _)| cost < c) {
                    best = Some((cost, axis, b + 1));
                }
            }
        }
        let (cost, axis, left_bins) = best?;
        let parent_area = bounds.half_area();
        let count = end - start;
        let split_cost = self.params.traversal_cost + if parent_area > 0.0 { cost / parent_area } else { count as f32 };
        if split_cost >= count as f32 && count <= self.params.max_leaf_size {
            return None;
        }
        let min = centroid_bounds.min[axis];
        let bins = self.params.bins;
        let scale = bins as f32 / extent[axis];
        let centroids = &self.centroids;
        let mid = partition(&mut self.order[start..end], |&i| {
            bin_index(centroids[i as usize][axis], min, scale, bins) < left_bins
        });
        Some(start + mid)
    }

    fn median_split(&mut self, start: usize, end: usize, centroid_bounds: &Aabb) -> usize {
        let extent = centroid_bounds.max - centroid_bounds.min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z { 0 } else if extent.y >= extent.z { 1 } else { 2 };
        let mid = (end - start) / 2;
        let centroids = &self.centroids;
        self.order[start..end].select_nth_unstable_by(mid, |&a, &b| {
            centroids[a as usize][axis].total_cmp(&centroids[b as usize][axis])
        });
        start + mid
    }
}

/// What a tree is expected to cost a ray under the surface area heuristic: each node's
/// probability of being visited (its surface area over the root's) times `traversal_cost` for an
/// interior node, or its triangle count for a leaf (MacDonald and Booth 1990). Nodes in the
/// depth-first layout: an interior node's first child follows it, `left_first` is its second.
pub fn sah_cost(nodes: &[BvhNode], root: u32, traversal_cost: f64) -> f64 {
    let area = |n: &BvhNode| {
        let e = (Vec3::from(n.bounds_max) - Vec3::from(n.bounds_min)).max(Vec3::ZERO).as_dvec3();
        e.x * e.y + e.y * e.z + e.z * e.x
    };
    let root_area = area(&nodes[root as usize]);
    let (mut cost, mut stack) = (0.0, vec![root]);
    while let Some(i) = stack.pop() {
        let n = &nodes[i as usize];
        // (An empty tree's one node is a leaf of no triangles.)
        if n.count > 0 || n.left_first <= i {
            cost += area(n) * n.count as f64;
        } else {
            cost += area(n) * traversal_cost;
            stack.extend([i + 1, n.left_first]);
        }
    }
    if root_area > 0.0 { cost / root_area } else { 0.0 }
}

fn bin_index(centroid: f32, min: f32, scale: f32, bins: usize) -> usize {
    (((centroid - min) * scale) as usize).min(bins - 1)
}

/// Moves the elements satisfying `left` to the front; returns how many there are.
fn partition(items: &mut [u32], left: impl Fn(&u32) -> bool) -> usize {
    let mut first_right = 0;
    for i in 0..items.len() {
        if left(&items[i]) {
            items.swap(i, first_right);
            first_right += 1;
        }
    }
    first_right
}
