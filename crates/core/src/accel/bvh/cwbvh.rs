//! The compressed eight-wide BVH of Ylitie, Karras & Laine, "Efficient Incoherent Ray
//! Traversal on GPUs Through Compressed Wide BVHs", HPG 2017: 80-byte nodes whose eight child
//! boxes are 8-bit offsets on a per-node grid (a corner and a power-of-two step per axis), so a
//! GPU decides eight children with five 16-byte loads. Encoded from the eight-wide CPU layout
//! ([`super::Bvh8`]); the GPU's `cwbvh` layout uploads these bytes and
//! [`super::BvhAccel::trace_cwbvh`] walks them on the CPU as the kernel does.
//!
//! Boxes are rounded outwards exactly (checked in f32, as the kernel decodes them), so a
//! decoded box always holds the child: no hit is lost, only a few more boxes are entered.

use bytemuck::{Pod, Zeroable};

use super::{Bvh8, Bvh8Node, MAX_DEPTH};
use crate::geometry::Aabb;

/// The most triangles a leaf slot holds (its count is three unary bits of `meta`).
pub const CW_LEAF_MAX: u32 = 3;
/// Entries of the kernel's traversal stack: node groups, at most one per level.
pub const CW_STACK: usize = MAX_DEPTH;

/// One node: the grid, where its children and triangles start, and eight quantized boxes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct CwNode {
    /// The grid's corner (bits of three f32: the node box's minimum).
    pub p: [u32; 3],
    /// Per axis, the step's biased exponent: step = `f32::from_bits(e << 23)`.
    pub e: [u8; 3],
    /// Bit `i` set: slot `i` is an inner node.
    pub imask: u8,
    /// First inner child (they are stored together, in slot order).
    pub child_base: u32,
    /// First triangle slot of this node's leaves (stored together, in slot order).
    pub tri_base: u32,
    /// Per slot: 0 empty; an inner node `0b001 << 5 | (24 + slot)`; a leaf its count in unary
    /// in the top three bits and its first triangle's offset from `tri_base` in the low five.
    pub meta: [u8; 8],
    /// Box minimum per axis and slot, in steps from `p`.
    pub qlo: [[u8; 8]; 3],
    /// Box maximum per axis and slot.
    pub qhi: [[u8; 8]; 3],
}

const _: () = assert!(size_of::<CwNode>() == 80);

/// What a slot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CwChild {
    /// Nothing.
    Empty,
    /// An inner node (its index).
    Inner(u32),
    /// Triangle slots `first .. first + count` of [`CwBvh::order`].
    Leaf {
        /// First triangle slot.
        first: u32,
        /// Triangles (1 to [`CW_LEAF_MAX`]).
        count: u32,
    },
}

impl CwNode {
    /// The grid step on `axis`.
    #[inline(always)]
    pub fn step(&self, axis: usize) -> f32 {
        f32::from_bits((self.e[axis] as u32) << 23)
    }

    /// Slot `slot`'s box, decoded as the kernel decodes it (`p + step · q` in f32; the product
    /// is exact, so a fused multiply-add gives the same bits).
    #[inline(always)]
    pub fn child_box(&self, slot: usize) -> ([f32; 3], [f32; 3]) {
        let decode = |a: usize, q: u8| f32::from_bits(self.p[a]) + self.step(a) * q as f32;
        let lo = [0, 1, 2].map(|a| decode(a, self.qlo[a][slot]));
        let hi = [0, 1, 2].map(|a| decode(a, self.qhi[a][slot]));
        (lo, hi)
    }

    /// What slot `slot` holds.
    #[inline(always)]
    pub fn child(&self, slot: usize) -> CwChild {
        let meta = self.meta[slot] as u32;
        if meta == 0 {
            CwChild::Empty
        } else if self.imask & (1 << slot) != 0 {
            CwChild::Inner(self.child_base + (self.imask as u32 & ((1 << slot) - 1)).count_ones())
        } else {
            CwChild::Leaf { first: self.tri_base + (meta & 31), count: (meta >> 5).count_ones() }
        }
    }
}

/// A tree too deep for the kernel's stack.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the cwbvh layout's traversal stack holds {limit} levels; this tree has {depth}")]
pub struct CwBvhTooDeep {
    /// Levels of the compressed tree.
    pub depth: usize,
    /// The stack's entries.
    pub limit: usize,
}

/// The compressed tree: nodes (root first) and the triangle order its leaves index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CwBvh {
    /// Nodes; empty for an empty tree.
    pub nodes: Vec<CwNode>,
    /// `order[k]`: triangle slot `k` as an index into the BVH's leaf order (each once).
    pub order: Vec<u32>,
    /// Levels (the root alone is 1).
    pub depth: usize,
    /// The root's box, which the walk tests before fetching the root (empty for an empty tree).
    pub bounds: Aabb,
}

/// An inner child still to encode: a wide node, or a run of leaf-order primitives too long
/// for one leaf slot (split into leaves of at most [`CW_LEAF_MAX`] under a node of its own).
#[derive(Clone, Copy, Debug)]
enum Inner {
    Wide(u32),
    Run { first: u32, count: u32 },
}

/// A child before it has a slot.
#[derive(Clone, Copy, Debug)]
enum Child {
    Inner(Inner),
    Leaf { first: u32, count: u32 },
}

impl CwBvh {
    /// Encode `wide`, whose leaves index primitives with boxes `prim_bounds` (leaf order).
    pub fn new(wide: &Bvh8, prim_bounds: &[Aabb]) -> Result<Self, CwBvhTooDeep> {
        let mut tree = Self { bounds: Aabb::EMPTY, ..Self::default() };
        if wide.nodes.is_empty() {
            return Ok(tree);
        }
        tree.nodes.push(CwNode::default());
        let mut todo = vec![(0u32, Inner::Wide(0), 1usize)];
        while let Some((at, inner, depth)) = todo.pop() {
            tree.depth = tree.depth.max(depth);
            let children = match inner {
                Inner::Wide(w) => wide_children(&wide.nodes[w as usize], prim_bounds),
                Inner::Run { first, count } => run_children(first, count, prim_bounds),
            };
            let slots = octant_slots(&children);
            if at == 0 {
                tree.bounds = slots.iter().flatten().fold(Aabb::EMPTY, |b, (c, _)| b.union(*c));
            }
            let node = tree.encode(&slots, &mut |index, inner| todo.push((index, inner, depth + 1)));
            tree.nodes[at as usize] = node;
        }
        if tree.depth > CW_STACK {
            return Err(CwBvhTooDeep { depth: tree.depth, limit: CW_STACK });
        }
        Ok(tree)
    }

    /// One node from its slots; its inner children get node indices (handed to `later`) and
    /// its leaves triangle slots.
    fn encode(&mut self, slots: &[Option<(Aabb, Child)>; 8], later: &mut impl FnMut(u32, Inner)) -> CwNode {
        let bounds = slots.iter().flatten().fold(Aabb::EMPTY, |b, (c, _)| b.union(*c));
        let p: [f32; 3] = bounds.min.into();
        let hi: [f32; 3] = bounds.max.into();
        let e = [0, 1, 2].map(|a| exponent(p[a], hi[a]));
        let mut node = CwNode {
            p: p.map(f32::to_bits),
            e,
            child_base: self.nodes.len() as u32,
            tri_base: self.order.len() as u32,
            ..CwNode::default()
        };
        let mut offset = 0u32;
        for (slot, (b, child)) in slots.iter().enumerate().filter_map(|(s, c)| c.map(|c| (s, c))) {
            let (lo, hi): ([f32; 3], [f32; 3]) = (b.min.into(), b.max.into());
            for a in 0..3 {
                let step = node.step(a);
                node.qlo[a][slot] = quantize_down(p[a], step, lo[a]);
                node.qhi[a][slot] = quantize_up(p[a], step, hi[a]);
            }
            match child {
                Child::Inner(inner) => {
                    node.imask |= 1 << slot;
                    node.meta[slot] = 0b001 << 5 | (24 + slot as u8);
                    later(self.nodes.len() as u32, inner);
                    self.nodes.push(CwNode::default());
                }
                Child::Leaf { first, count } => {
                    node.meta[slot] = (((1u32 << count) - 1) << 5 | offset) as u8;
                    self.order.extend(first..first + count);
                    offset += count;
                }
            }
        }
        node
    }

    /// Bytes of the nodes.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<CwNode>()
    }
}

fn run_bounds(first: u32, count: u32, prim_bounds: &[Aabb]) -> Aabb {
    prim_bounds[first as usize..(first + count) as usize].iter().fold(Aabb::EMPTY, |b, p| b.union(*p))
}

/// A wide node's children: leaves too long for a slot are cut into runs of three where free
/// slots allow (the ones needing fewest first), or else go under a node of their own.
fn wide_children(node: &Bvh8Node, prim_bounds: &[Aabb]) -> Vec<(Aabb, Child)> {
    let mut out = Vec::with_capacity(8);
    let mut long = Vec::new();
    for k in (0..8).filter(|&k| node.used(k)) {
        let b = Aabb::new(
            [node.lo_x[k], node.lo_y[k], node.lo_z[k]].into(),
            [node.hi_x[k], node.hi_y[k], node.hi_z[k]].into(),
        );
        let (first, count) = (node.child[k], node.count[k]);
        match count {
            0 => out.push((b, Child::Inner(Inner::Wide(first)))),
            1..=CW_LEAF_MAX => out.push((b, Child::Leaf { first, count })),
            _ => long.push((b, first, count)),
        }
    }
    long.sort_by_key(|&(_, first, count)| (count, first));
    for (j, &(b, first, count)) in long.iter().enumerate() {
        // Each long leaf still to place needs one slot at least.
        let free = 8 - out.len() - (long.len() - j - 1);
        if count.div_ceil(CW_LEAF_MAX) as usize <= free {
            for s in (0..count).step_by(CW_LEAF_MAX as usize) {
                let c = CW_LEAF_MAX.min(count - s);
                out.push((run_bounds(first + s, c, prim_bounds), Child::Leaf { first: first + s, count: c }));
            }
        } else {
            out.push((b, Child::Inner(Inner::Run { first, count })));
        }
    }
    out
}

/// A run split into up to eight nearly equal parts: leaves, or runs under nodes of their own.
fn run_children(first: u32, count: u32, prim_bounds: &[Aabb]) -> Vec<(Aabb, Child)> {
    let parts = count.div_ceil(CW_LEAF_MAX).min(8);
    let mut start = first;
    (0..parts)
        .map(|i| {
            let c = count / parts + u32::from(i < count % parts);
            let b = run_bounds(start, c, prim_bounds);
            let child = if c <= CW_LEAF_MAX {
                Child::Leaf { first: start, count: c }
            } else {
                Child::Inner(Inner::Run { first: start, count: c })
            };
            start += c;
            (b, child)
        })
        .collect()
}

/// Slots by ray octant (the paper's ordering): slot `s` gets the child that comes first along
/// the direction whose negative axes are the bits of `s` (x = 4, y = 2, z = 1), which the
/// kernel visits first for rays of that octant. Greedy on the cost table, cheapest pair first.
fn octant_slots(children: &[(Aabb, Child)]) -> [Option<(Aabb, Child)>; 8] {
    let centre = children.iter().fold(Aabb::EMPTY, |b, (c, _)| b.union(*c)).centroid();
    let mut pairs = Vec::with_capacity(children.len() * 8);
    for (i, (b, _)) in children.iter().enumerate() {
        let d = b.centroid() - centre;
        for s in 0..8 {
            let sign = |bit: usize| if s & bit != 0 { -1.0 } else { 1.0 };
            pairs.push((d.x * sign(4) + d.y * sign(2) + d.z * sign(1), i, s));
        }
    }
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then((a.1, a.2).cmp(&(b.1, b.2))));
    let mut slots = [None; 8];
    let mut placed = vec![false; children.len()];
    for (_, i, s) in pairs {
        if !placed[i] && slots[s].is_none() {
            slots[s] = Some(children[i]);
            placed[i] = true;
        }
    }
    slots
}

fn decode(p: f32, step: f32, q: u32) -> f32 {
    p + step * q as f32
}

/// The smallest biased exponent whose 255 steps from `p` reach `hi`.
fn exponent(p: f32, hi: f32) -> u8 {
    let step = |e: i32| f32::from_bits(((e + 127) as u32) << 23);
    let extent = (hi as f64 - p as f64).max(0.0);
    let mut e = if extent > 0.0 { (extent / 255.0).log2().ceil() as i32 } else { -126 };
    e = e.clamp(-126, 127);
    while e < 127 && decode(p, step(e), 255) < hi {
        e += 1;
    }
    while e > -126 && decode(p, step(e - 1), 255) >= hi {
        e -= 1;
    }
    (e + 127) as u8
}

/// The largest `q` whose decoded value is at most `lo` (0 decodes to `p` ≤ `lo`).
fn quantize_down(p: f32, step: f32, lo: f32) -> u8 {
    let mut q = ((lo as f64 - p as f64) / step as f64).floor().clamp(0.0, 255.0) as u32;
    while q > 0 && decode(p, step, q) > lo {
        q -= 1;
    }
    while q < 255 && decode(p, step, q + 1) <= lo {
        q += 1;
    }
    q as u8
}

/// The smallest `q` whose decoded value is at least `hi` (255 always is, by the exponent).
fn quantize_up(p: f32, step: f32, hi: f32) -> u8 {
    let mut q = ((hi as f64 - p as f64) / step as f64).ceil().clamp(0.0, 255.0) as u32;
    while q < 255 && decode(p, step, q) < hi {
        q += 1;
    }
    while q > 0 && decode(p, step, q - 1) >= hi {
        q -= 1;
    }
    q as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Primitive;
    use crate::accel::bvh::{BuildParams, BvhAccel};
    use crate::geometry::WatertightTriangle;
    use crate::mesh::scenes;

    /// Triangle slots under `node`, checking on the way that every decoded box holds the boxes
    /// of all the triangles beneath it (so rounding loses no hit) and that leaves fit their bits.
    fn check(tree: &CwBvh, node: u32, bounds: &[Aabb]) -> Vec<u32> {
        let n = &tree.nodes[node as usize];
        let mut all = Vec::new();
        for s in 0..8 {
            let under = match n.child(s) {
                CwChild::Empty => continue,
                CwChild::Inner(i) => check(tree, i, bounds),
                CwChild::Leaf { first, count } => {
                    assert!((1..=CW_LEAF_MAX).contains(&count) && first + count <= n.tri_base + 24);
                    (first..first + count).map(|k| tree.order[k as usize]).collect()
                }
            };
            let (lo, hi) = n.child_box(s);
            for &t in &under {
                let b = bounds[t as usize];
                for a in 0..3 {
                    assert!(lo[a] <= b.min[a] && b.max[a] <= hi[a], "slot {s} axis {a}: {lo:?}..{hi:?} vs {b:?}");
                }
            }
            all.extend(under);
        }
        all
    }

    /// Every triangle once, inside every decoded box above it, on meshes with tiny, flat and
    /// far-from-origin geometry and leaves that fit a slot, need cutting or need a node.
    #[test]
    fn quantized_boxes_hold_their_triangles() {
        let shift = |t: &crate::geometry::Triangle| {
            let o = glam::Vec3::splat(1.0e5);
            crate::geometry::Triangle::new(t.v0 + o, t.v1 + o, t.v2 + o)
        };
        let far: Vec<_> = scenes::soup(500, 0.01, 5).all_triangles().iter().map(shift).collect();
        let far = crate::mesh::Mesh::from_triangles("far", &far);
        for (mesh, leaf) in [
            (scenes::soup(4000, 0.2, 8), 4),
            (scenes::soup(3000, 0.5, 9), 16),
            (far, 8),
            (scenes::scaled_soup(500, 1.0e15, 6), 4),
            (scenes::scaled_soup(500, 1.0e-15, 7), 4),
            (scenes::flat_grid(40), 2),
            (scenes::all_boxes_equal(300, 3), 8),
        ] {
            let (tris, ids) = mesh.triangles();
            let tris: Vec<_> = tris.into_iter().map(WatertightTriangle).collect();
            let accel = BvhAccel::build(&tris, &ids, &BuildParams { max_leaf_size: leaf, ..BuildParams::default() });
            let bounds: Vec<_> = accel.primitives().iter().map(Primitive::bounds).collect();
            let tree = CwBvh::new(&Bvh8::collapse(accel.bvh()), &bounds).unwrap();
            let mut seen = check(&tree, 0, &bounds);
            seen.sort_unstable();
            assert!(seen.iter().copied().eq(0..tris.len() as u32), "{}: each triangle once", mesh.name);
            assert!(tree.depth >= 1 && tree.memory_bytes() == 80 * tree.nodes.len());
        }
    }

    /// The grid is as fine as 8 bits allow: the step is the smallest power of two whose 255
    /// steps cover the box, and a box edge on the grid decodes to itself.
    #[test]
    fn exponent_is_the_smallest_that_covers() {
        for (p, hi) in [(0.0f32, 1.0f32), (-3.5, 7.25), (1.0e5, 1.0e5 + 0.01), (2.0, 2.0)] {
            let e = exponent(p, hi);
            let step = f32::from_bits((e as u32) << 23);
            assert!(decode(p, step, 255) >= hi);
            assert!(e == 1 || decode(p, step / 2.0, 255) < hi, "{p} {hi}");
            assert_eq!(decode(p, step, quantize_down(p, step, p + step * 3.0) as u32), p + step * 3.0);
        }
    }
}
