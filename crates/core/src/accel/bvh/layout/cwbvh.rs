//! The compressed eight-wide BVH of Ylitie, Karras & Laine, "Efficient Incoherent Ray
//! Traversal on GPUs Through Compressed Wide BVHs", HPG 2017: 80-byte nodes whose eight child
//! boxes are 8-bit offsets on a per-node grid (a corner and a power-of-two step per axis), so a
//! GPU decides eight children with five 16-byte loads. Encoded (`cwbvh_encode.rs`) from the
//! eight-wide collapse of the binary tree; the GPU's `cwbvh` layout uploads these bytes and
//! [`crate::accel::bvh::BvhAccel::trace_cwbvh`] walks them on the CPU as the kernel does.
//!
//! Boxes are rounded outwards exactly (checked in f32, as the kernel decodes them), so a
//! decoded box always holds the child: no hit is lost, only a few more boxes are entered.

use bytemuck::{Pod, Zeroable};

use crate::accel::bvh::MAX_DEPTH;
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

impl CwBvh {
    /// Bytes of the nodes.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<CwNode>()
    }
}

/// `p + step · q` in f32, as the kernel decodes.
pub(in crate::accel::bvh) fn decode(p: f32, step: f32, q: u32) -> f32 {
    p + step * q as f32
}

/// The smallest biased exponent whose 255 steps from `p` reach `hi`.
pub(in crate::accel::bvh) fn exponent(p: f32, hi: f32) -> u8 {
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
pub(in crate::accel::bvh) fn quantize_down(p: f32, step: f32, lo: f32) -> u8 {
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
pub(in crate::accel::bvh) fn quantize_up(p: f32, step: f32, hi: f32) -> u8 {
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
    /// far-from-origin geometry and leaves that fit a slot or are cut to fit.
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
            let tree = CwBvh::new(accel.bvh(), &bounds).unwrap();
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
