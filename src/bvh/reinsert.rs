//! Tree optimization by reinsertion (Bittner, Hapala and Havran, "Fast Insertion-Based
//! Optimization of Bounding Volume Hierarchies", 2013): a subtree is taken out and put back
//! where the sum of the interior nodes' areas, which the SAH cost weighs, grows least; its old
//! place is among those searched, so the cost never rises. The largest subtrees first, as they
//! misplaced cost most.

use super::{Aabb, Bvh, MAX_DEPTH, Shape};
use glam::Vec3;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

const NONE: u32 = u32::MAX;

#[derive(Clone, Copy)]
struct Node {
    bounds: Aabb,
    parent: u32,
    /// NONE for a leaf.
    children: [u32; 2],
    /// A leaf's triangle slots in the tree's `triangle_order`.
    first: u32,
    count: u32,
}

/// A search candidate: inserting beside `node` costs at least `induced` (what its ancestors
/// grow by) plus the subtree's own area.
struct Candidate {
    induced: f32,
    node: u32,
}

impl PartialEq for Candidate {
    fn eq(&self, other: &Self) -> bool {
        self.induced.total_cmp(&other.induced) == Ordering::Equal
    }
}
impl Eq for Candidate {}
impl PartialOrd for Candidate {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Candidate {
    // The cheapest first out of the max-heap.
    fn cmp(&self, other: &Self) -> Ordering {
        other.induced.total_cmp(&self.induced)
    }
}

struct Tree {
    nodes: Vec<Node>,
    root: u32,
}

impl Tree {
    fn from_flat(bvh: &Bvh) -> Tree {
        let mut nodes: Vec<Node> = bvh
            .nodes
            .iter()
            .map(|n| Node {
                bounds: Aabb { min: Vec3::from(n.bounds_min), max: Vec3::from(n.bounds_max) },
                parent: NONE,
                children: [NONE; 2],
                first: n.left_first,
                count: n.count,
            })
            .collect();
        for i in 0..nodes.len() {
            if nodes[i].count == 0 {
                let children = [i as u32 + 1, nodes[i].first];
                nodes[i].children = children;
                for c in children {
                    nodes[c as usize].parent = i as u32;
                }
            }
        }
        Tree { nodes, root: 0 }
    }

    fn area(&self, i: u32) -> f32 {
        self.nodes[i as usize].bounds.half_area()
    }

    fn replace_child(&mut self, parent: u32, old: u32, new: u32) {
        let children = &mut self.nodes[parent as usize].children;
        let k = if children[0] == old { 0 } else { 1 };
        children[k] = new;
        self.nodes[new as usize].parent = parent;
    }

    /// Recomputes the boxes from `i` up to the root.
    fn refit(&mut self, mut i: u32) {
        while i != NONE {
            let [a, b] = self.nodes[i as usize].children;
            let mut bounds = self.nodes[a as usize].bounds;
            bounds.grow(&self.nodes[b as usize].bounds);
            self.nodes[i as usize].bounds = bounds;
            i = self.nodes[i as usize].parent;
        }
    }

    /// The node beside which `bounds` adds the least interior area (branch and bound over the
    /// area it would add to each node's ancestors).
    fn best_sibling(&self, bounds: &Aabb) -> u32 {
        let own = bounds.half_area();
        let (mut best_cost, mut best) = (f32::INFINITY, self.root);
        let mut heap = BinaryHeap::from([Candidate { induced: 0.0, node: self.root }]);
        while let Some(Candidate { induced, node }) = heap.pop() {
            if induced + own >= best_cost {
                break;
            }
            let mut merged = self.nodes[node as usize].bounds;
            merged.grow(bounds);
            let merged = merged.half_area();
            if induced + merged < best_cost {
                (best_cost, best) = (induced + merged, node);
            }
            let below = induced + merged - self.area(node);
            let n = &self.nodes[node as usize];
            if n.count == 0 && below + own < best_cost {
                heap.extend(n.children.map(|c| Candidate { induced: below, node: c }));
            }
        }
        best
    }

    /// Takes node `i` out and puts it back beside the best sibling; its old parent node becomes
    /// the new one.
    fn reinsert(&mut self, i: u32) {
        let parent = self.nodes[i as usize].parent;
        let grandparent = if parent == NONE { NONE } else { self.nodes[parent as usize].parent };
        if grandparent == NONE {
            return;
        }
        let [a, b] = self.nodes[parent as usize].children;
        let sibling = if a == i { b } else { a };
        self.replace_child(grandparent, parent, sibling);
        self.refit(grandparent);
        let bounds = self.nodes[i as usize].bounds;
        let beside = self.best_sibling(&bounds);
        let above = self.nodes[beside as usize].parent;
        let mut merged = self.nodes[beside as usize].bounds;
        merged.grow(&bounds);
        self.nodes[parent as usize] = Node { bounds: merged, parent: above, children: [beside, i], first: 0, count: 0 };
        if above == NONE {
            self.root = parent;
        } else {
            self.replace_child(above, beside, parent);
        }
        self.nodes[beside as usize].parent = parent;
        self.nodes[i as usize].parent = parent;
        self.refit(above);
    }

    /// Depth first, as the builder lays trees out, with the triangle slots in leaf order.
    fn flatten(&self, order: &[u32]) -> Bvh {
        Bvh::lay_out(
            self.root,
            |i| {
                let n = &self.nodes[i as usize];
                (n.bounds, if n.count > 0 { Shape::Leaf(n.first as usize..(n.first + n.count) as usize) } else { Shape::Interior(n.children) })
            },
            order,
        )
    }
}

/// `passes` rounds, each reinserting the tenth of the nodes with the largest boxes. A tree that
/// would outgrow the traversal stack is returned as it was.
pub fn optimize(bvh: Bvh, passes: u32) -> Bvh {
    // (A tree of one node, a leaf or empty, has nothing to move.)
    if passes == 0 || bvh.nodes.len() < 3 {
        return bvh;
    }
    let mut tree = Tree::from_flat(&bvh);
    for _ in 0..passes {
        let mut by_area: Vec<u32> = (0..tree.nodes.len() as u32).filter(|&i| i != tree.root).collect();
        by_area.sort_by(|&a, &b| tree.area(b).total_cmp(&tree.area(a)));
        by_area.truncate(by_area.len().div_ceil(10));
        for i in by_area {
            tree.reinsert(i);
        }
    }
    let optimized = tree.flatten(&bvh.triangle_order);
    if optimized.depth <= MAX_DEPTH { optimized } else { bvh }
}
