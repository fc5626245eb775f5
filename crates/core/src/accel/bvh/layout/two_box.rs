//! The binary BVH with both children's boxes stored in the parent: Aila & Laine,
//! "Understanding the Efficiency of Ray Traversal on GPUs", HPG 2009. One 64-byte fetch decides
//! both children, where the 32-byte [`crate::accel::bvh::BvhNode`] layout fetches the node and then each
//! child's node (two dependent fetches per step). The GPU's `bvh2x` layout uploads these
//! bytes; [`crate::accel::bvh::BvhAccel::trace_two_box`] walks them on the CPU (same answers and counters
//! as the binary traversal, plus the memory work the kernel reports).

use bytemuck::{Pod, Zeroable};

use crate::accel::bvh::Bvh;
use crate::geometry::Aabb;

/// The bit that marks a child reference to a leaf.
pub const TWO_BOX_LEAF: u32 = 1 << 31;

/// Two child boxes and their references: 64 bytes, four 16-byte loads on a GPU.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TwoBoxNode {
    /// First child's box minimum.
    pub a_lo: [f32; 3],
    /// First child (see [`TwoBoxBvh::decode`]).
    pub a_ref: u32,
    /// First child's box maximum.
    pub a_hi: [f32; 3],
    /// Second child.
    pub b_ref: u32,
    /// Second child's box minimum.
    pub b_lo: [f32; 3],
    /// Padding to 64 bytes.
    pub pad0: u32,
    /// Second child's box maximum.
    pub b_hi: [f32; 3],
    /// Padding to 64 bytes.
    pub pad1: u32,
}

const _: () = assert!(size_of::<TwoBoxNode>() == 64);

/// What a child reference names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TwoBoxChild {
    /// An inner node (its index).
    Inner(u32),
    /// A leaf: primitives `first .. first + count` in leaf order.
    Leaf {
        /// First primitive.
        first: u32,
        /// Primitive count (at least 1).
        count: u32,
    },
}

/// A tree too large for one-word leaf references.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error(
    "the two-box layout addresses at most {limit} primitives with leaves of up to {max_leaf}; this tree has {primitives}"
)]
pub struct TwoBoxTooLarge {
    /// Primitives in the tree.
    pub primitives: usize,
    /// Its largest leaf.
    pub max_leaf: u32,
    /// How many primitives references can address with that leaf size.
    pub limit: u64,
}

/// The inner nodes of a binary BVH as [`TwoBoxNode`]s, in the binary tree's depth-first order
/// (a first child that is an inner node is the next node). A reference is an inner node's
/// index, or [`TWO_BOX_LEAF`]` | first << count_bits | count` for a leaf, so that one word
/// (and one stack slot) names either.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TwoBoxBvh {
    /// The inner nodes (none when the whole tree is one leaf, or empty).
    pub nodes: Vec<TwoBoxNode>,
    /// The root's reference.
    pub root: u32,
    /// Low bits of a leaf reference that hold its count.
    pub count_bits: u32,
    /// The root's box (empty for an empty tree).
    pub bounds: Aabb,
}

impl TwoBoxBvh {
    /// Encode `bvh`; refused when its leaf references do not fit a word.
    pub fn new(bvh: &Bvh) -> Result<Self, TwoBoxTooLarge> {
        let Some(root) = bvh.nodes.first() else { return Ok(Self { bounds: Aabb::EMPTY, ..Self::default() }) };
        let max_leaf = bvh.nodes.iter().map(|n| n.count).max().unwrap_or(0).max(1);
        let count_bits = 32 - max_leaf.leading_zeros();
        let primitives = bvh.prim_order.len();
        let limit = 1u64 << (31 - count_bits);
        if primitives as u64 > limit {
            return Err(TwoBoxTooLarge { primitives, max_leaf, limit });
        }
        // Inner node k of the binary tree becomes node `index[k]`.
        let mut index = vec![u32::MAX; bvh.nodes.len()];
        let mut inner = 0u32;
        for (k, n) in bvh.nodes.iter().enumerate() {
            if !n.is_leaf() {
                index[k] = inner;
                inner += 1;
            }
        }
        let reference = |k: usize| {
            let n = &bvh.nodes[k];
            if n.is_leaf() { TWO_BOX_LEAF | n.index << count_bits | n.count } else { index[k] }
        };
        let nodes = (bvh.nodes.iter().enumerate())
            .filter(|(_, n)| !n.is_leaf())
            .map(|(k, n)| {
                let (a, b) = (&bvh.nodes[k + 1], &bvh.nodes[n.index as usize]);
                TwoBoxNode {
                    a_lo: a.min,
                    a_ref: reference(k + 1),
                    a_hi: a.max,
                    b_ref: reference(n.index as usize),
                    b_lo: b.min,
                    b_hi: b.max,
                    ..TwoBoxNode::default()
                }
            })
            .collect();
        Ok(Self { nodes, root: reference(0), count_bits, bounds: root.bounds() })
    }

    /// What reference `r` names.
    #[inline(always)]
    pub fn decode(&self, r: u32) -> TwoBoxChild {
        if r & TWO_BOX_LEAF == 0 {
            return TwoBoxChild::Inner(r);
        }
        let count = r & ((1 << self.count_bits) - 1);
        TwoBoxChild::Leaf { first: (r & !TWO_BOX_LEAF) >> self.count_bits, count }
    }

    /// Bytes of the nodes.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<TwoBoxNode>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::{BuildParams, BvhAccel};
    use crate::mesh::scenes;

    /// Every binary node appears once: inner nodes as nodes, every node (but the root) as a
    /// child reference with its box, leaves with their range.
    #[test]
    fn every_binary_node_is_encoded_once() {
        let (tris, ids) = scenes::soup(3000, 0.2, 5).triangles();
        let accel = BvhAccel::build(&tris, &ids, &BuildParams { max_leaf_size: 6, ..BuildParams::default() });
        let bvh = accel.bvh();
        let tree = TwoBoxBvh::new(bvh).unwrap();
        assert_eq!(tree.nodes.len(), bvh.nodes.iter().filter(|n| !n.is_leaf()).count());
        assert_eq!(tree.count_bits, 3, "leaves of up to 6");
        let mut leaves = Vec::new();
        let mut inner = 0;
        for n in &tree.nodes {
            for (r, lo, hi) in [(n.a_ref, n.a_lo, n.a_hi), (n.b_ref, n.b_lo, n.b_hi)] {
                match tree.decode(r) {
                    TwoBoxChild::Inner(i) => {
                        assert!((i as usize) < tree.nodes.len());
                        inner += 1;
                    }
                    TwoBoxChild::Leaf { first, count } => leaves.push((first, count, lo, hi)),
                }
            }
        }
        assert_eq!(inner, tree.nodes.len() - 1, "every inner node but the root is a child");
        let mut want: Vec<_> =
            bvh.nodes.iter().filter(|n| n.is_leaf()).map(|n| (n.index, n.count, n.min, n.max)).collect();
        leaves.sort_by_key(|l| l.0);
        want.sort_by_key(|l| l.0);
        assert_eq!(leaves, want);
    }

    #[test]
    fn one_leaf_and_empty_trees() {
        let (tris, ids) = scenes::single_triangle().triangles();
        let one = BvhAccel::build(&tris, &ids, &BuildParams::default());
        let tree = TwoBoxBvh::new(one.bvh()).unwrap();
        assert!(tree.nodes.is_empty());
        assert_eq!(tree.decode(tree.root), TwoBoxChild::Leaf { first: 0, count: 1 });
        let empty = TwoBoxBvh::new(&Bvh::default()).unwrap();
        assert!(empty.nodes.is_empty() && empty.bounds.is_empty());
    }

    #[test]
    fn too_many_primitives_for_the_references_are_refused() {
        // A leaf of 2^20 takes 21 bits for its count, leaving 10 for the first primitive.
        let leaf = crate::accel::bvh::BvhNode::leaf(Aabb::EMPTY, 0, 1 << 20);
        let mut bvh = Bvh { nodes: vec![leaf], prim_order: vec![0; 1024], ..Bvh::default() };
        assert!(TwoBoxBvh::new(&bvh).is_ok());
        bvh.prim_order.push(0);
        let err = TwoBoxBvh::new(&bvh).unwrap_err();
        assert_eq!((err.limit, err.max_leaf), (1024, 1 << 20));
        assert!(err.to_string().contains("at most 1024 primitives"), "{err}");
    }
}
