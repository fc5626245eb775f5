//! Encoding a [`CwBvh`] from a binary tree: leaves longer than a slot holds are cut in half
//! until they fit (the paper builds with at most three triangles per leaf), the result is
//! collapsed to eight-wide nodes ([`Bvh8::collapse`]), and each wide node's children are
//! given slots by ray octant and quantized boxes.

use super::cwbvh::{CW_LEAF_MAX, CW_STACK, CwBvh, CwBvhTooDeep, CwNode, exponent, quantize_down, quantize_up};
use crate::accel::bvh::{Bvh, Bvh8, Bvh8Node, BvhNode};
use crate::geometry::Aabb;

/// A child before it has a slot: a wide node, or a leaf of leaf-order primitives.
#[derive(Clone, Copy, Debug)]
enum Child {
    Inner(u32),
    Leaf { first: u32, count: u32 },
}

impl CwBvh {
    /// Encode `bvh`, whose leaves index primitives with boxes `prim_bounds` (leaf order).
    pub fn new(bvh: &Bvh, prim_bounds: &[Aabb]) -> Result<Self, CwBvhTooDeep> {
        let mut tree = Self { bounds: Aabb::EMPTY, ..Self::default() };
        let Some(root) = bvh.nodes.first() else { return Ok(tree) };
        tree.bounds = root.bounds();
        let mut cut = Vec::with_capacity(bvh.nodes.len() * 2);
        cut_leaves(&bvh.nodes, 0, prim_bounds, &mut cut);
        let wide = Bvh8::collapse(&Bvh { nodes: cut, ..Bvh::default() });
        tree.nodes.push(CwNode::default());
        let mut todo = vec![(0u32, 0u32, 1usize)];
        while let Some((at, w, depth)) = todo.pop() {
            tree.depth = tree.depth.max(depth);
            let slots = octant_slots(&wide_children(&wide.nodes[w as usize]));
            let node = tree.encode(&slots, &mut |index, w| todo.push((index, w, depth + 1)));
            tree.nodes[at as usize] = node;
        }
        if tree.depth > CW_STACK {
            return Err(CwBvhTooDeep { depth: tree.depth, limit: CW_STACK });
        }
        Ok(tree)
    }

    /// One node from its slots; its inner children get node indices (handed to `later` with
    /// their wide node) and its leaves triangle slots.
    fn encode(&mut self, slots: &[Option<(Aabb, Child)>; 8], later: &mut impl FnMut(u32, u32)) -> CwNode {
        let bounds = slots.iter().flatten().fold(Aabb::EMPTY, |b, (c, _)| b.union(*c));
        let p: [f32; 3] = bounds.min.into();
        let hi: [f32; 3] = bounds.max.into();
        let mut node = CwNode {
            p: p.map(f32::to_bits),
            e: [0, 1, 2].map(|a| exponent(p[a], hi[a])),
            child_base: self.nodes.len() as u32,
            tri_base: self.order.len() as u32,
            ..CwNode::default()
        };
        let mut offset = 0u32;
        for (slot, (b, child)) in slots.iter().enumerate().filter_map(|(s, c)| c.map(|c| (s, c))) {
            let (lo, hi): ([f32; 3], [f32; 3]) = (b.min.into(), b.max.into());
            for a in 0..3 {
                node.qlo[a][slot] = quantize_down(p[a], node.step(a), lo[a]);
                node.qhi[a][slot] = quantize_up(p[a], node.step(a), hi[a]);
            }
            match child {
                Child::Inner(w) => {
                    node.imask |= 1 << slot;
                    node.meta[slot] = 0b001 << 5 | (24 + slot as u8);
                    later(self.nodes.len() as u32, w);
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
}

/// Copy binary node `b`'s subtree into `out` (depth first, as the builders lay trees out),
/// cutting leaves of more than [`CW_LEAF_MAX`] primitives into halves of their run.
fn cut_leaves(src: &[BvhNode], b: usize, prim_bounds: &[Aabb], out: &mut Vec<BvhNode>) {
    let n = src[b];
    if n.is_leaf() {
        return cut_run(n.index, n.count, Some(n.bounds()), prim_bounds, out);
    }
    let at = out.len();
    out.push(n);
    cut_leaves(src, b + 1, prim_bounds, out);
    out[at].index = out.len() as u32;
    cut_leaves(src, n.index as usize, prim_bounds, out);
}

fn cut_run(first: u32, count: u32, bounds: Option<Aabb>, prim_bounds: &[Aabb], out: &mut Vec<BvhNode>) {
    let run = &prim_bounds[first as usize..(first + count) as usize];
    let b = bounds.unwrap_or_else(|| run.iter().fold(Aabb::EMPTY, |b, p| b.union(*p)));
    let (min, max) = (b.min.into(), b.max.into());
    if count <= CW_LEAF_MAX {
        return out.push(BvhNode { min, max, index: first, count });
    }
    let at = out.len();
    out.push(BvhNode { min, max, index: 0, count: 0 });
    let half = count / 2;
    cut_run(first, half, None, prim_bounds, out);
    out[at].index = out.len() as u32;
    cut_run(first + half, count - half, None, prim_bounds, out);
}

/// A wide node's children (all leaves fit a slot after [`cut_leaves`]).
fn wide_children(node: &Bvh8Node) -> Vec<(Aabb, Child)> {
    (0..8)
        .filter(|&k| node.used(k))
        .map(|k| {
            let b = Aabb::new(
                [node.lo_x[k], node.lo_y[k], node.lo_z[k]].into(),
                [node.hi_x[k], node.hi_y[k], node.hi_z[k]].into(),
            );
            let (first, count) = (node.child[k], node.count(k));
            debug_assert!(count <= CW_LEAF_MAX, "leaves are cut to fit a slot");
            (b, if count == 0 { Child::Inner(first) } else { Child::Leaf { first, count } })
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
