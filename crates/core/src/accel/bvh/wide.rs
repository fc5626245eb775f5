//! A four-wide traversal layout collapsed from the binary tree: each node holds the boxes of
//! up to four children in structure-of-arrays form, so one SIMD slab test checks all four
//! (the layout of Embree's BVH4; Wald et al., "Embree: A Kernel Framework for Efficient CPU Ray
//! Tracing", SIGGRAPH 2014). Fewer, fatter nodes mean fewer dependent memory fetches per ray.
//!
//! Only the layout is new: the leaves, primitive order and ids are those of the BVH2 it came
//! from, so the two answer queries identically.

use bytemuck::{Pod, Zeroable};

use super::{Bvh, BvhNode};

/// One node: four child boxes by axis, and what each child is.
///
/// `count[k] == 0` makes child `k` an inner node at index `child[k]`; `count[k] > 0` a leaf of
/// `count[k]` primitives from `child[k]`. Unused slots have an empty box (`lo = +inf`,
/// `hi = -inf`), which no ray enters, so traversal needs no validity mask.
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct Bvh4Node {
    /// Box minimum x of the four children.
    pub lo_x: [f32; 4],
    /// Box maximum x.
    pub hi_x: [f32; 4],
    /// Box minimum y.
    pub lo_y: [f32; 4],
    /// Box maximum y.
    pub hi_y: [f32; 4],
    /// Box minimum z.
    pub lo_z: [f32; 4],
    /// Box maximum z.
    pub hi_z: [f32; 4],
    /// Inner-node index or first primitive.
    pub child: [u32; 4],
    /// Primitive count (0 for inner nodes).
    pub count: [u32; 4],
}

const _: () = assert!(size_of::<Bvh4Node>() == 128);

impl Bvh4Node {
    const EMPTY: Self = Self {
        lo_x: [f32::INFINITY; 4],
        hi_x: [f32::NEG_INFINITY; 4],
        lo_y: [f32::INFINITY; 4],
        hi_y: [f32::NEG_INFINITY; 4],
        lo_z: [f32::INFINITY; 4],
        hi_z: [f32::NEG_INFINITY; 4],
        child: [0; 4],
        count: [0; 4],
    };
}

/// The four-wide layout of a [`Bvh`]. `nodes[0]` is the root; a tree that is a single leaf is
/// kept as a root with that leaf as its only child.
#[derive(Clone, Debug, Default)]
pub struct Bvh4 {
    /// Nodes, root first.
    pub nodes: Vec<Bvh4Node>,
}

impl Bvh4 {
    /// Collapse a binary tree: each wide node takes a binary node's children and keeps opening
    /// the inner child with the largest surface area until it has four (the greedy collapse
    /// of Wald, Benthin & Boulos, "Getting Rid of Packets", IRT 2008).
    pub fn collapse(bvh: &Bvh) -> Self {
        let mut out = Self::default();
        if bvh.nodes.is_empty() {
            return out;
        }
        let src = &bvh.nodes;
        let root = &src[0];
        out.nodes.push(Bvh4Node::EMPTY);
        if root.is_leaf() {
            set_child(&mut out.nodes[0], 0, root, root.index);
            return out;
        }
        out.nodes.reserve(src.len() / 3);
        let mut work = vec![(0usize, 0usize)]; // (binary node, wide node)
        while let Some((b, w)) = work.pop() {
            let (children, len) = open_children(src, b);
            for (slot, &c) in children[..len].iter().enumerate() {
                let node = &src[c];
                let target = if node.is_leaf() {
                    node.index
                } else {
                    out.nodes.push(Bvh4Node::EMPTY);
                    let index = out.nodes.len() - 1;
                    work.push((c, index));
                    index as u32
                };
                set_child(&mut out.nodes[w], slot, node, target);
            }
        }
        out
    }
}

/// The up to four binary nodes that become the children of the wide node made from inner node
/// `b`: its two children, then the inner one with the largest surface area replaced by its
/// own two (the last of equal ones), in place, until there are four or only leaves.
fn open_children(src: &[BvhNode], b: usize) -> ([usize; 4], usize) {
    let mut children = [b + 1, src[b].index as usize, 0, 0];
    let mut len = 2;
    while len < 4 {
        let mut open: Option<(usize, f32)> = None;
        for (k, &c) in children[..len].iter().enumerate() {
            let area = src[c].bounds().surface_area();
            if !src[c].is_leaf() && open.is_none_or(|(_, best)| area.total_cmp(&best).is_ge()) {
                open = Some((k, area));
            }
        }
        let Some((k, _)) = open else { break };
        let c = children[k];
        children.copy_within(k + 1..len, k + 2);
        children[k] = c + 1;
        children[k + 1] = src[c].index as usize;
        len += 1;
    }
    (children, len)
}

fn set_child(wide: &mut Bvh4Node, slot: usize, node: &BvhNode, target: u32) {
    wide.lo_x[slot] = node.min[0];
    wide.lo_y[slot] = node.min[1];
    wide.lo_z[slot] = node.min[2];
    wide.hi_x[slot] = node.max[0];
    wide.hi_y[slot] = node.max[1];
    wide.hi_z[slot] = node.max[2];
    wide.child[slot] = target;
    wide.count[slot] = node.count;
}
