//! Wide traversal layouts collapsed from the binary tree: each node holds the boxes of up to
//! `N` children (four or eight) in structure-of-arrays form, so one SIMD slab test checks them
//! all (the layouts of Embree's BVH4 and BVH8; Wald et al., "Embree: A Kernel Framework for
//! Efficient CPU Ray Tracing", SIGGRAPH 2014). Fewer, fatter nodes mean fewer dependent memory
//! fetches per ray.
//!
//! Only the layout is new: the leaves, primitive order and ids are those of the BVH2 it came
//! from, so the layouts answer queries identically.

use rayon::prelude::*;

use crate::accel::bvh::{Bvh, BvhNode};

/// One node: `N` child boxes by axis, and what each child is.
///
/// [`Self::count`]`(k) == 0` makes child `k` an inner node at index `child[k]`; a count above
/// 0 a leaf of that many primitives from `child[k]`. Unused slots have an empty box
/// (`lo = +inf`, `hi = -inf`), which no ray enters, so traversal needs no validity mask.
///
/// `order` replaces a per-node sort of the entered children by distance: for each of the
/// eight ray octants it lists the slots nearest first along that octant's diagonal (a
/// precomputed ordering per octant, as in Fuetterling et al., "Accelerated Single Ray Tracing
/// for Wide Vector Units", HPG 2017). Its top bytes hold the leaf counts, so that an
/// eight-wide node is exactly four cache lines (aligned to them), as Embree's BVH8 nodes
/// are: a visit touches four lines, not five or six.
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WideNode<const N: usize> {
    /// Box minimum x of the children.
    pub lo_x: [f32; N],
    /// Box maximum x.
    pub hi_x: [f32; N],
    /// Box minimum y.
    pub lo_y: [f32; N],
    /// Box maximum y.
    pub hi_y: [f32; N],
    /// Box minimum z.
    pub lo_z: [f32; N],
    /// Box maximum z.
    pub hi_z: [f32; N],
    /// Inner-node index or first primitive.
    pub child: [u32; N],
    /// Bits `3·o .. 3·o + 3` of `order[i]`: the slot visited `i`-th by a ray of octant `o`
    /// (bit `k` of `o` set when the direction's component `k` is negative); a permutation of
    /// the slots for every octant, empty slots last. Bits 24..32 of `order[k]`: the
    /// primitive count of slot `k` (see [`Self::count`]).
    pub order: [u32; N],
}

/// A four-wide node (128 bytes: two cache lines).
pub type Bvh4Node = WideNode<4>;
/// An eight-wide node (256 bytes: four cache lines).
pub type Bvh8Node = WideNode<8>;

const _: () = assert!(size_of::<Bvh4Node>() == 128 && size_of::<Bvh8Node>() == 256);

/// Where a slot's primitive count starts in its `order` word; the visiting orders take the
/// 24 bits below ([`ORDER_BITS`]).
pub(in crate::accel::bvh) const COUNT_SHIFT: u32 = 24;

/// The visiting-order bits of an `order` word.
const ORDER_BITS: u32 = (1 << COUNT_SHIFT) - 1;

const _: () = assert!(crate::accel::bvh::MAX_LEAF < 1 << (32 - COUNT_SHIFT));

impl<const N: usize> WideNode<N> {
    const EMPTY: Self = Self {
        lo_x: [f32::INFINITY; N],
        hi_x: [f32::NEG_INFINITY; N],
        lo_y: [f32::INFINITY; N],
        hi_y: [f32::NEG_INFINITY; N],
        lo_z: [f32::INFINITY; N],
        hi_z: [f32::NEG_INFINITY; N],
        child: [0; N],
        order: [0; N],
    };

    /// Primitive count of slot `k`: 0 for an inner node (and an empty slot).
    #[inline(always)]
    pub fn count(&self, k: usize) -> u32 {
        self.order[k] >> COUNT_SHIFT
    }

    /// Make slot `k` a leaf of `count` primitives (at most [`crate::accel::bvh::MAX_LEAF`],
    /// which every builder keeps to) or, with 0, an inner node.
    fn set_count(&mut self, k: usize, count: u32) {
        assert!(count as usize <= crate::accel::bvh::MAX_LEAF, "a leaf of {count} primitives");
        self.order[k] = self.order[k] & ORDER_BITS | count << COUNT_SHIFT;
    }

    /// True when slot `k` holds a child (its box is not the empty box).
    pub fn used(&self, k: usize) -> bool {
        self.lo_x[k] <= self.hi_x[k]
    }

    /// How many slots hold a child.
    pub fn children(&self) -> u32 {
        (0..N).filter(|&k| self.used(k)).count() as u32
    }

    /// The slot a ray of `octant` visits `i`-th.
    #[inline(always)]
    pub fn ordered(&self, octant: u32, i: usize) -> usize {
        ((self.order[i] >> (3 * octant)) & 7) as usize
    }

    /// Fill `order` from the boxes: per octant, the used slots by the centre's distance
    /// along the octant's diagonal, nearest first (ties by slot), then the empty ones.
    fn set_order(&mut self) {
        for o in &mut self.order {
            *o &= !ORDER_BITS;
        }
        for octant in 0..8u32 {
            let sign = |k: u32| if octant >> k & 1 == 1 { -1.0f32 } else { 1.0 };
            let key = |k: usize| {
                let centre = [self.lo_x[k] + self.hi_x[k], self.lo_y[k] + self.hi_y[k], self.lo_z[k] + self.hi_z[k]];
                if self.used(k) { (0..3).map(|a| sign(a as u32) * centre[a]).sum() } else { f32::INFINITY }
            };
            let mut slots: [usize; N] = std::array::from_fn(|k| k);
            slots.sort_by(|&a, &b| key(a).total_cmp(&key(b)));
            for (i, &slot) in slots.iter().enumerate() {
                self.order[i] |= (slot as u32) << (3 * octant);
            }
        }
    }
}

/// The `N`-wide layout of a [`Bvh`]. `nodes[0]` is the root; a tree that is a single leaf is
/// kept as a root with that leaf as its only child.
#[derive(Clone, Debug, Default)]
pub struct WideBvh<const N: usize> {
    /// Nodes, root first.
    pub nodes: Vec<WideNode<N>>,
}

/// The four-wide layout.
pub type Bvh4 = WideBvh<4>;
/// The eight-wide layout.
pub type Bvh8 = WideBvh<8>;

impl<const N: usize> WideBvh<N> {
    /// Collapse a binary tree: each wide node takes a binary node's children and keeps opening
    /// the inner child with the largest surface area until it has `N` (the greedy collapse
    /// of Wald, Benthin & Boulos, "Getting Rid of Packets", IRT 2008). Wide nodes are laid out
    /// depth first; large subtrees are collapsed in parallel, to the same layout.
    pub fn collapse(bvh: &Bvh) -> Self {
        let src = &bvh.nodes;
        let Some(root) = src.first() else {
            return Self::default();
        };
        if root.is_leaf() {
            let mut node = WideNode::EMPTY;
            set_child(&mut node, 0, root, root.index);
            node.set_order();
            return Self { nodes: vec![node] };
        }
        let part = collapse_part(src, 0);
        let mut nodes = vec![WideNode::EMPTY; part.len()];
        part.write(&mut nodes, 0);
        Self { nodes }
    }
}

/// Binary subtrees of fewer nodes than this are collapsed on one thread.
const PARALLEL_COLLAPSE: usize = 1 << 13;

/// A wide subtree: collapsed on one thread (indices counted from its root), or a root whose
/// inner children, by slot, were collapsed in parallel.
enum Part<const N: usize> {
    Nodes(Vec<WideNode<N>>),
    Join { root: WideNode<N>, children: Vec<(usize, Part<N>)>, len: usize },
}

impl<const N: usize> Part<N> {
    fn len(&self) -> usize {
        match self {
            Part::Nodes(nodes) => nodes.len(),
            Part::Join { len, .. } => *len,
        }
    }

    /// Write into `out` (exactly `self.len()` nodes) as if it started at node `base`.
    fn write(self, out: &mut [WideNode<N>], base: u32) {
        match self {
            Part::Nodes(nodes) => {
                // An inner slot never points at its subtree's root (0); leaves and empty
                // slots keep their values.
                for (o, mut n) in out.iter_mut().zip(nodes) {
                    for k in 0..N {
                        if n.count(k) == 0 && n.child[k] > 0 {
                            n.child[k] += base;
                        }
                    }
                    *o = n;
                }
            }
            Part::Join { mut root, children, .. } => {
                let (first, mut rest) = out.split_first_mut().expect("a join has a root");
                let mut offset = base + 1;
                let mut jobs = Vec::with_capacity(children.len());
                for (slot, part) in children {
                    root.child[slot] = offset;
                    let (mine, others) = std::mem::take(&mut rest).split_at_mut(part.len());
                    offset += part.len() as u32;
                    jobs.push((part, mine, root.child[slot]));
                    rest = others;
                }
                *first = root;
                jobs.into_par_iter().for_each(|(part, out, base)| part.write(out, base));
            }
        }
    }
}

/// The wide subtree made from inner binary node `b`.
fn collapse_part<const N: usize>(src: &[BvhNode], b: usize) -> Part<N> {
    let size = subtree_end(src, b) - b;
    if size < PARALLEL_COLLAPSE || rayon::current_num_threads() == 1 {
        let mut nodes = Vec::with_capacity(size / 3 + 1);
        collapse_serial(src, b, &mut nodes);
        return Part::Nodes(nodes);
    }
    let (children, len) = open_children::<N>(src, b);
    let mut root = WideNode::EMPTY;
    for (slot, &c) in children[..len].iter().enumerate() {
        set_child(&mut root, slot, &src[c], src[c].index); // inner targets are set when written
    }
    root.set_order();
    let inner: Vec<usize> = (0..len).filter(|&slot| !src[children[slot]].is_leaf()).collect();
    let parts: Vec<(usize, Part<N>)> =
        inner.into_par_iter().map(|slot| (slot, collapse_part(src, children[slot]))).collect();
    let len = 1 + parts.iter().map(|(_, p)| p.len()).sum::<usize>();
    Part::Join { root, children: parts, len }
}

/// Depth first on this thread; returns the index of the wide node made from `b`.
fn collapse_serial<const N: usize>(src: &[BvhNode], b: usize, out: &mut Vec<WideNode<N>>) -> u32 {
    let w = out.len();
    out.push(WideNode::EMPTY);
    let (children, len) = open_children::<N>(src, b);
    for (slot, &c) in children[..len].iter().enumerate() {
        let node = &src[c];
        let target = if node.is_leaf() { node.index } else { collapse_serial(src, c, out) };
        set_child(&mut out[w], slot, node, target);
    }
    out[w].set_order();
    w as u32
}

/// One past the last binary node of `b`'s subtree (its rightmost leaf).
fn subtree_end(src: &[BvhNode], mut b: usize) -> usize {
    while !src[b].is_leaf() {
        b = src[b].index as usize;
    }
    b + 1
}

/// The up to `N` binary nodes that become the children of the wide node made from inner node
/// `b`: its two children, then the inner one with the largest surface area replaced by its
/// own two (the last of equal ones), in place, until there are `N` or only leaves.
fn open_children<const N: usize>(src: &[BvhNode], b: usize) -> ([usize; N], usize) {
    let mut children = [0; N];
    (children[0], children[1]) = (b + 1, src[b].index as usize);
    let mut len = 2;
    while len < N {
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

fn set_child<const N: usize>(wide: &mut WideNode<N>, slot: usize, node: &BvhNode, target: u32) {
    wide.lo_x[slot] = node.min[0];
    wide.lo_y[slot] = node.min[1];
    wide.lo_z[slot] = node.min[2];
    wide.hi_x[slot] = node.max[0];
    wide.hi_y[slot] = node.max[1];
    wide.hi_z[slot] = node.max[2];
    wide.child[slot] = target;
    wide.set_count(slot, node.count);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::{BuildParams, build};
    use crate::mesh::scenes;

    /// The parallel collapse lays nodes out exactly as the serial one: large enough a tree
    /// that the top subtrees go to other threads.
    #[test]
    fn parallel_collapse_equals_serial() {
        let (tris, _) = scenes::soup(60_000, 10.0, 3).triangles();
        let boxes: Vec<_> = tris.iter().map(crate::Primitive::bounds).collect();
        let bvh = build::build(&boxes, &BuildParams::default());
        assert!(bvh.nodes.len() > 2 * PARALLEL_COLLAPSE, "the tree must reach the parallel path");
        let pool = rayon::ThreadPoolBuilder::new().num_threads(3).build().unwrap();
        let parallel = pool.install(|| Bvh4::collapse(&bvh));
        let mut serial = Vec::new();
        collapse_serial(&bvh.nodes, 0, &mut serial);
        assert_eq!(parallel.nodes, serial);
        let parallel = pool.install(|| Bvh8::collapse(&bvh));
        let mut serial = Vec::new();
        collapse_serial(&bvh.nodes, 0, &mut serial);
        assert_eq!(parallel.nodes, serial);
    }

    /// The largest leaf a builder makes keeps its count beside the visiting orders: every
    /// box equal, so the whole mesh is one leaf of `MAX_LEAF` primitives.
    #[test]
    fn the_largest_leaf_keeps_its_count_and_orders() {
        let (tris, _) = scenes::all_boxes_equal(crate::accel::bvh::MAX_LEAF, 4).triangles();
        let boxes: Vec<_> = tris.iter().map(crate::Primitive::bounds).collect();
        let params = BuildParams { max_leaf_size: crate::accel::bvh::MAX_LEAF, ..BuildParams::default() };
        let wide = Bvh8::collapse(&build::build(&boxes, &params));
        let root = &wide.nodes[0];
        assert_eq!(root.count(0) as usize, crate::accel::bvh::MAX_LEAF);
        assert!((1..8).all(|k| root.count(k) == 0 && !root.used(k)));
        assert!((0..8).all(|octant| root.ordered(octant, 0) == 0));
    }

    /// Every node's `order` is, for each octant, a permutation of its slots: used ones first,
    /// by the centre's distance along the octant's diagonal, ties by slot.
    #[test]
    fn orders_are_permutations_nearest_first_per_octant() {
        let (tris, _) = scenes::soup(5_000, 0.5, 9).triangles();
        let boxes: Vec<_> = tris.iter().map(crate::Primitive::bounds).collect();
        let bvh = build::build(&boxes, &BuildParams::default());
        for node in &Bvh8::collapse(&bvh).nodes {
            for octant in 0..8 {
                let slots: Vec<usize> = (0..8).map(|i| node.ordered(octant, i)).collect();
                let mut sorted = slots.clone();
                sorted.sort_unstable();
                assert_eq!(sorted, (0..8).collect::<Vec<_>>(), "octant {octant}: {slots:?}");
                let used = node.children() as usize;
                assert!(slots[..used].iter().all(|&k| node.used(k)), "used slots come first");
                let along = |k: usize| {
                    let c = [node.lo_x[k] + node.hi_x[k], node.lo_y[k] + node.hi_y[k], node.lo_z[k] + node.hi_z[k]];
                    (0..3).map(|a| if octant >> a & 1 == 1 { -c[a] } else { c[a] }).sum::<f32>()
                };
                for w in slots[..used].windows(2) {
                    let (a, b) = (along(w[0]), along(w[1]));
                    assert!(a < b || (a == b && w[0] < w[1]), "octant {octant}: {slots:?}");
                }
            }
        }
    }
}
