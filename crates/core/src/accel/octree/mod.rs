//! Adaptive octree: a node splits at its centre into eight children while it holds more than a
//! leaf's worth of primitives and is above the depth limit; each primitive goes to every child
//! it really overlaps (triangle–box test); an axis whose cut separates nothing is not cut (its
//! two halves stay one child: flat meshes). Rays visit children in the order they enter them
//! (child-entry sorting; the ordering of Revelles, Ureña & Lastra, "An Efficient Parametric
//! Algorithm for Octree Traversal", WSCG 2000, obtained by sorting entry distances), so the first
//! leaf whose hit lies inside it ends the search.
//!
//! Layout (here), build (`build.rs`) and queries (`traverse.rs`) live apart.

mod build;
mod traverse;

/// Entries of the traversal stack: eight children per level, at most seven waiting per level,
/// 17 levels, and one (the GPU kernel's `OCT_STACK`, checked by a test).
pub const TRAVERSAL_STACK: usize = 7 * 17 + 1;

use std::time::Duration;

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::geometry::Aabb;

/// Octree settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OctreeParams {
    /// A node with at most this many primitives stays a leaf.
    pub leaf_size: usize,
    /// Deepest level; `None` for `8 + 1.3·log2(N)` (the rule of thumb of Havran's thesis for
    /// spatial subdivisions), capped at 16.
    pub max_depth: Option<usize>,
}

impl Default for OctreeParams {
    fn default() -> Self {
        Self { leaf_size: 8, max_depth: None }
    }
}

/// One node: 32 bytes. Children of an inner node are eight consecutive nodes from `index`, in
/// octant order (bit 0: upper x half, bit 1: upper y, bit 2: upper z); a leaf holds
/// `refs[index .. index + count]`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct OctNode {
    /// Box minimum.
    pub min: [f32; 3],
    /// First child or first primitive reference.
    pub index: u32,
    /// Box maximum.
    pub max: [f32; 3],
    /// Primitive count of a leaf; [`OctNode::INNER`] for inner nodes.
    pub count: u32,
}

impl OctNode {
    /// `count` of inner nodes.
    pub const INNER: u32 = u32::MAX;

    /// True for leaves (empty ones included).
    pub fn is_leaf(&self) -> bool {
        self.count != Self::INNER
    }

    /// True for a leaf that lists nothing (which queries skip).
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The node's box.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::from_array(self.min), Vec3::from_array(self.max))
    }
}

/// A built octree over primitives `P`.
#[derive(Clone, Debug)]
pub struct Octree<P> {
    nodes: Vec<OctNode>,
    /// Leaf contents: indices into `prims` (a primitive appears once per leaf it overlaps).
    refs: Vec<u32>,
    prims: Vec<P>,
    ids: Vec<u32>,
    depth: usize,
    build_time: Duration,
    /// References made by splits beyond one per primitive.
    duplicates: u64,
    /// Nodes left unsplit because the duplicates reached the budget.
    stopped_by_budget: usize,
}

/// An octree duplicates at most `REFS_PER_PRIMITIVE · N + REF_SLACK` references (a primitive
/// crossing octant walls is listed in each): past that, nodes still to be split stay leaves,
/// so time and memory stay O(N) whatever the input. An ordinary mesh lists 2 to 10 per
/// primitive and never meets it.
pub const REFS_PER_PRIMITIVE: u64 = 32;
/// See [`REFS_PER_PRIMITIVE`].
pub const REF_SLACK: u64 = 1 << 20;

impl<P> Octree<P> {
    /// Nodes, root first.
    pub fn nodes(&self) -> &[OctNode] {
        &self.nodes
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

    /// The primitive indices (into the build input) of a leaf.
    pub fn leaf_primitives(&self, node: &OctNode) -> &[u32] {
        if node.is_leaf() { &self.refs[node.index as usize..(node.index + node.count) as usize] } else { &[] }
    }
}

/// Deepest level the builder makes (a deeper `max_depth` is refused by `BuildOptions::validate`).
pub const MAX_DEPTH: usize = 16;
