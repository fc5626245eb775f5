//! Closest point on the wide layouts: the squared distances from the point to all child boxes
//! of a node at once (a loop over the lanes that the compiler vectorises; compiled with AVX2
//! for eight lanes where the CPU has it), the children nearer than the best so far visited
//! nearest first, pruned again when popped. Same answers as the binary descent.

use std::mem::MaybeUninit;

use glam::Vec3;

use super::wide::{Entry, slot_ref};
use crate::Primitive;
use crate::accel::bvh::leaf_packs::PackedWide;
use crate::accel::bvh::wide::WideNode;
use crate::accel::bvh::{BvhAccel, MAX_DEPTH};
use crate::accel::{Counter, Cull, NodeRef, PointHit, Stop};
use crate::geometry;

/// Squared distance from `p` to each child box, as [`crate::geometry::Aabb::distance_squared`]
/// computes it (saturated at `f32::MAX`), and the mask of used slots.
#[inline(always)]
fn distances<const N: usize>(n: &WideNode<N>, p: Vec3) -> ([f32; N], u32) {
    let mut d2 = [0.0f32; N];
    let axis = |lo: &[f32; N], hi: &[f32; N], p: f32, k: usize| (lo[k] - p).max(p - hi[k]).max(0.0);
    for (k, d2) in d2.iter_mut().enumerate() {
        let dx = axis(&n.lo_x, &n.hi_x, p.x, k);
        let dy = axis(&n.lo_y, &n.hi_y, p.y, k);
        let dz = axis(&n.lo_z, &n.hi_z, p.z, k);
        *d2 = (dx * dx + dy * dy + dz * dz).min(f32::MAX);
    }
    let used = (0..N).fold(0, |m, k| m | ((n.lo_x[k] <= n.hi_x[k]) as u32) << k);
    (d2, used)
}

impl<P: Primitive> BvhAccel<P> {
    /// Closest point on the eight-wide layout, compiled with AVX2 where the CPU has it.
    pub(in crate::accel::bvh) fn closest_point_wide8<C: Counter>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        p: Vec3,
        c: &mut C,
    ) -> Option<PointHit> {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked just now.
            return unsafe { self.closest_point_wide8_avx2(wide, p, c) };
        }
        self.closest_point_wide(wide, p, c)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn closest_point_wide8_avx2<C: Counter>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        p: Vec3,
        c: &mut C,
    ) -> Option<PointHit> {
        self.closest_point_wide(wide, p, c)
    }

    /// Closest point on an `N`-wide layout.
    #[inline(always)]
    pub(in crate::accel::bvh) fn closest_point_wide<C: Counter, const N: usize>(
        &self,
        wide: &PackedWide<N, P::Pack>,
        p: Vec3,
        c: &mut C,
    ) -> Option<PointHit> {
        let (nodes, root) = (&wide.tree.nodes[..], self.bvh.nodes.first());
        let (Some(root), true) = (root, !nodes.is_empty() && p.is_finite()) else { return None };
        let mut best_d2 = f32::INFINITY;
        let mut best: Option<(usize, Vec3)> = None;
        // Up to N - 1 entries per level, left uninitialised (see `wide.rs`).
        let mut stack = [const { MaybeUninit::<Entry>::uninit() }; 7 * MAX_DEPTH + 1];
        let mut sp = 0usize;
        let mut current = Entry { child: 0, count: 0, key: root.bounds().distance_squared(p), slot: u32::MAX };
        c.box_distance(NodeRef::WideRoot, current.key);
        'walk: loop {
            c.visit(slot_ref::<N>(current.slot), current.key, f32::NAN);
            if current.count > 0 {
                if wide.packs.is_empty() {
                    self.closest_in_leaf(current.child, current.count, p, &mut best_d2, &mut best, c);
                } else {
                    self.closest_in_packs(&wide.packs, current.child, current.count, p, &mut best_d2, &mut best, c);
                }
            } else {
                let node = &nodes[current.child as usize];
                let (d2, mut used) = distances(node, p);
                let mut near = [Entry::default(); N];
                let mut n = 0;
                while used != 0 {
                    let k = used.trailing_zeros() as usize;
                    used &= used - 1;
                    let slot = N as u32 * current.child + k as u32;
                    c.box_distance(slot_ref::<N>(slot), d2[k]);
                    if d2[k] >= best_d2 {
                        c.cull(slot_ref::<N>(slot), Cull::Farther { d2: d2[k], best: best_d2 });
                        continue;
                    }
                    insert_nearest(
                        &mut near,
                        n,
                        Entry { child: node.child[k], count: node.count(k), key: d2[k], slot },
                    );
                    n += 1;
                }
                if n > 0 {
                    for e in near[1..n].iter().rev() {
                        stack[sp].write(*e);
                        sp += 1;
                    }
                    current = near[0];
                    continue;
                }
            }
            let next = pop_until(
                &stack,
                &mut sp,
                |key| key < best_d2,
                |e| c.cull(slot_ref::<N>(e.slot), Cull::Farther { d2: e.key, best: best_d2 }),
            );
            match next {
                Some(e) => current = e,
                None => {
                    c.stop(Stop::Exhausted);
                    break 'walk;
                }
            }
        }
        best.map(|(i, point)| PointHit { point, distance: geometry::distance(point, p), prim: self.ids[i] })
    }
}

/// Insert `e` into the first `n` entries of `sorted`, kept nearest (smallest key) first: at
/// most `N` children, so an insertion sort.
#[inline(always)]
fn insert_nearest<const N: usize>(sorted: &mut [Entry; N], n: usize, e: Entry) {
    let mut j = n;
    while j > 0 && sorted[j - 1].key > e.key {
        sorted[j] = sorted[j - 1];
        j -= 1;
    }
    sorted[j] = e;
}

/// Pop entries off `stack[..*sp]` until one whose key passes `keep` (returned), reporting
/// each skipped one to `skip`; `None` once the stack is empty.
#[inline(always)]
fn pop_until(
    stack: &[MaybeUninit<Entry>],
    sp: &mut usize,
    keep: impl Fn(f32) -> bool,
    mut skip: impl FnMut(&Entry),
) -> Option<Entry> {
    while *sp > 0 {
        *sp -= 1;
        // SAFETY: the traversals write every entry below `sp` before raising it.
        let e = unsafe { stack[*sp].assume_init() };
        if keep(e.key) {
            return Some(e);
        }
        skip(&e);
    }
    None
}
