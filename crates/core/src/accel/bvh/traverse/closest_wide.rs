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
        self.closest_point_wide(wide, p, false, c)
    }

    /// With AVX2: the node distances in eight lanes, and leaves of five to eight triangles
    /// in one eight-lane test.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn closest_point_wide8_avx2<C: Counter>(
        &self,
        wide: &PackedWide<8, P::Pack>,
        p: Vec3,
        c: &mut C,
    ) -> Option<PointHit> {
        self.closest_point_wide(wide, p, true, c)
    }

    /// Closest point on an `N`-wide layout; `pairs`: leaves test two packs at once (only where
    /// the CPU has AVX2, see [`BvhAccel::closest_in_packs`]).
    #[inline(always)]
    pub(in crate::accel::bvh) fn closest_point_wide<C: Counter, const N: usize>(
        &self,
        wide: &PackedWide<N, P::Pack>,
        p: Vec3,
        pairs: bool,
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
                    let (first, count) = (current.child, current.count);
                    self.closest_in_packs(&wide.packs, first, count, p, pairs, &mut best_d2, &mut best, c);
                }
            } else {
                let node = &nodes[current.child as usize];
                let (d2, used) = distances(node, p);
                let base = N as u32 * current.child;
                // The children nearer than the best so far (one vector compare).
                let mut open = used & (0..N).fold(0, |m, k| m | ((d2[k] < best_d2) as u32) << k);
                // The counters' calls, in lane order (compiled away when nothing counts).
                for k in (0..N).filter(|k| used >> k & 1 != 0) {
                    c.box_distance(slot_ref::<N>(base + k as u32), d2[k]);
                    if open >> k & 1 == 0 {
                        c.cull(slot_ref::<N>(base + k as u32), Cull::Farther { d2: d2[k], best: best_d2 });
                    }
                }
                if open != 0 {
                    let mut near = [0u64; N];
                    let mut n = 0;
                    while open != 0 {
                        let k = open.trailing_zeros();
                        open &= open - 1;
                        insert_nearest(&mut near, n, sort_key(d2[k as usize], k));
                        n += 1;
                    }
                    let entry = |key: u64| {
                        let k = (key & 0xff) as usize;
                        Entry { child: node.child[k], count: node.count(k), key: d2[k], slot: base + k as u32 }
                    };
                    for &key in near[1..n].iter().rev() {
                        stack[sp].write(entry(key));
                        sp += 1;
                    }
                    current = entry(near[0]);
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

/// A child's squared distance and lane in one integer that sorts as the pair: a
/// non-negative float's bits order as its value (the distances are sums of squares, so never
/// -0.0 or NaN), and equal distances then keep the lanes' order.
#[inline(always)]
fn sort_key(d2: f32, lane: u32) -> u64 {
    debug_assert!(d2 >= 0.0 && d2.is_sign_positive());
    (d2.to_bits() as u64) << 32 | lane as u64
}

/// Insert `key` into the first `n` keys of `sorted`, kept smallest first: at most `N`
/// children, so an insertion sort (of integers: cheaper to move than entries).
#[inline(always)]
fn insert_nearest<const N: usize>(sorted: &mut [u64; N], n: usize, key: u64) {
    let mut j = n;
    while j > 0 && sorted[j - 1] > key {
        sorted[j] = sorted[j - 1];
        j -= 1;
    }
    sorted[j] = key;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::QueryStats;
    use crate::accel::bvh::{BuildParams, Layout};
    use crate::geometry::WatertightTriangle;
    use crate::mesh::scenes;

    /// With AVX2 (leaf pairs) and without, the eight-wide closest-point walk gives the same
    /// answers, bit for bit, and the same counts, on points near, inside and far from a soup.
    #[test]
    fn avx2_and_portable_eight_wide_closest_points_agree() {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") {
            let (tris, ids) = scenes::soup(3000, 0.3, 4).triangles();
            let tris: Vec<_> = tris.into_iter().map(WatertightTriangle).collect();
            let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default()).with_layout(Layout::Bvh8);
            let wide = bvh.wide8().unwrap();
            assert!(!wide.packs.is_empty(), "watertight leaves are packed");
            let bounds = bvh.bvh().nodes[0].bounds();
            let mut points =
                crate::workload::random_rays(&bounds, 3000, 3).iter().map(|r| r.origin).collect::<Vec<_>>();
            points.extend([bounds.min, bounds.max, bounds.centroid(), bounds.max * 10.0]);
            let mut pairs = 0;
            for p in points {
                let (mut c1, mut c2) = (QueryStats::default(), QueryStats::default());
                // SAFETY: AVX2 was checked above.
                let fast = unsafe { bvh.closest_point_wide8_avx2(wide, p, &mut c1) };
                let slow = bvh.closest_point_wide(wide, p, false, &mut c2);
                let bits = |h: Option<PointHit>| {
                    h.map(|h| (h.prim, h.distance.to_bits(), h.point.to_array().map(f32::to_bits)))
                };
                assert_eq!(bits(fast), bits(slow), "{p:?}");
                assert_eq!(c1, c2, "{p:?}");
                pairs += (c1.prims_tested > 4) as usize;
            }
            assert!(pairs > 100, "leaves of more than four triangles were tested ({pairs})");
            return;
        }
        eprintln!("no AVX2 on this CPU: only the portable closest-point walk runs here");
    }
}
