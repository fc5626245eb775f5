//! k-d tree: space cut by axis-aligned planes, one per inner node. Built by the SAH in
//! O(N log N) with sorted split-candidate events and perfect splits (Wald & Havran, "On building
//! fast kd-trees for ray tracing, and on doing that in O(N log N)", IEEE RT 2006), or, for
//! teaching, at the spatial median. Rays walk the leaves front to back; the first leaf whose
//! hit lies inside it ends the search.
//!
//! Layout (here: 8-byte nodes after pbrt's `KdAccelNode`), build (`build.rs`) and queries
//! (`traverse.rs`) live apart.

mod build;
mod inspect;
mod traverse;

pub use inspect::KdTerms;

/// Entries of the traversal stack (the GPU kernel's `KD_STACK`, checked by a test).
pub const TRAVERSAL_STACK: usize = 64;

use std::time::Duration;

use bytemuck::{Pod, Zeroable};

use crate::geometry::Aabb;

/// How the split plane is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum KdSplit {
    /// The surface area heuristic over every candidate plane.
    #[default]
    Sah,
    /// The middle of the node's longest axis (until leaves are small or the depth limit).
    Median,
}

/// k-d tree settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdParams {
    /// How planes are chosen.
    pub split: KdSplit,
    /// SAH cost of a traversal step (K_T).
    pub c_trav: f32,
    /// SAH cost of a primitive test (K_I).
    pub c_isect: f32,
    /// Factor (< 1) on the cost of splits that cut off empty space.
    pub empty_bonus: f32,
    /// Deepest level; `None` for `8 + 1.3·log2(N)` (Havran), capped at 48.
    pub max_depth: Option<usize>,
    /// Median split: a node with at most this many primitives stays a leaf.
    pub leaf_size: usize,
}

impl Default for KdParams {
    fn default() -> Self {
        Self { split: KdSplit::Sah, c_trav: 1.0, c_isect: 1.5, empty_bonus: 0.8, max_depth: None, leaf_size: 8 }
    }
}

/// One node, 8 bytes. `flags & 3` is the split axis of an inner node, or 3 for a leaf;
/// `flags >> 2` is the index of the child above the plane (the one below is the next node) or
/// the leaf's primitive count; `data` holds the split position's bits or the leaf's first
/// reference.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct KdNode {
    /// Split position bits (inner) or first reference (leaf).
    pub data: u32,
    /// Axis or leaf tag, and above-child index or count.
    pub flags: u32,
}

impl KdNode {
    /// The axis value of `flags` that marks a leaf (the GPU kernel's `KD_LEAF`).
    pub const LEAF: u32 = 3;

    fn leaf(first: u32, count: u32) -> Self {
        Self { data: first, flags: (count << 2) | Self::LEAF }
    }

    fn inner(axis: usize, split: f32, above: u32) -> Self {
        Self { data: split.to_bits(), flags: (above << 2) | axis as u32 }
    }

    /// True for leaves.
    pub fn is_leaf(&self) -> bool {
        self.flags & 3 == Self::LEAF
    }

    /// Split axis of an inner node.
    pub fn axis(&self) -> usize {
        (self.flags & 3) as usize
    }

    /// Split position of an inner node.
    pub fn split(&self) -> f32 {
        f32::from_bits(self.data)
    }

    /// Index of the child above the plane.
    pub fn above(&self) -> usize {
        (self.flags >> 2) as usize
    }

    /// Primitive count of a leaf.
    pub fn count(&self) -> usize {
        (self.flags >> 2) as usize
    }
}

/// A built k-d tree over primitives `P`.
#[derive(Clone, Debug)]
pub struct KdTree<P> {
    bounds: Aabb,
    nodes: Vec<KdNode>,
    refs: Vec<u32>,
    prims: Vec<P>,
    ids: Vec<u32>,
    split: KdSplit,
    params: KdParams,
    depth: usize,
    sah_cost: f64,
    build_time: Duration,
    /// Nodes made leaves because the build had listed its budget of references.
    stopped_by_budget: usize,
}

/// A k-d tree duplicates at most `REFS_PER_PRIMITIVE · N + REF_SLACK` references (primitives
/// straddling a plane are listed on both sides): past that, every node still to be split
/// becomes a leaf, so that time and memory stay O(N) on any input (a thousand overlapping
/// triangles in one plane made 38,627 references per triangle without it). Its leaves then
/// hold at most `(REFS_PER_PRIMITIVE + 2) · N + REF_SLACK` references.
pub const REFS_PER_PRIMITIVE: u64 = 32;
/// See [`REFS_PER_PRIMITIVE`].
pub const REF_SLACK: u64 = 1 << 20;

impl<P> KdTree<P> {
    /// Nodes, root first, depth-first.
    pub fn nodes(&self) -> &[KdNode] {
        &self.nodes
    }

    /// The settings it was built with.
    pub fn params(&self) -> &KdParams {
        &self.params
    }

    /// The tree's box.
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Leaf contents: indices into [`Self::primitives`], `count` from a leaf's first.
    pub fn refs(&self) -> &[u32] {
        &self.refs
    }

    /// The primitives, in build-input order.
    pub fn primitives(&self) -> &[P] {
        &self.prims
    }

    /// Mesh ids of [`Self::primitives`].
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// The region of space of every node (the root's is the tree's box; an inner node's split
    /// plane cuts its region into its children's), for drawing leaves and split planes.
    pub fn node_bounds(&self) -> Vec<Aabb> {
        let mut out = vec![Aabb::EMPTY; self.nodes.len()];
        if self.nodes.is_empty() {
            return out;
        }
        out[0] = self.bounds;
        // Children come after their parent in depth-first order.
        for i in 0..self.nodes.len() {
            let node = self.nodes[i];
            if !node.is_leaf() {
                let (axis, split, b) = (node.axis(), node.split(), out[i]);
                let (mut below, mut above) = (b, b);
                below.max[axis] = split;
                above.min[axis] = split;
                out[i + 1] = below;
                out[node.above()] = above;
            }
        }
        out
    }

    /// The region of node `i` alone: down from the root, into the subtree that holds `i` (the
    /// first child's subtree is `parent + 1 .. above`). O(depth).
    pub fn node_region(&self, i: usize) -> Option<Aabb> {
        if i >= self.nodes.len() {
            return None;
        }
        let (mut at, mut b) = (0, self.bounds);
        while at != i {
            let node = self.nodes[at];
            let (axis, split) = (node.axis(), node.split());
            if i >= node.above() {
                b.min[axis] = split;
                at = node.above();
            } else {
                b.max[axis] = split;
                at += 1;
            }
        }
        Some(b)
    }

    /// Primitive indices (into the build input) of a leaf.
    pub fn leaf_primitives(&self, node: &KdNode) -> &[u32] {
        if node.is_leaf() { &self.refs[node.data as usize..node.data as usize + node.count()] } else { &[] }
    }
}

/// Deepest level the builder makes (a deeper `max_depth` is refused by `BuildOptions::validate`).
pub const MAX_DEPTH: usize = 48;
