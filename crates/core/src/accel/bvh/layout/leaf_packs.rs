//! Leaves of the wide layouts packed four primitives at a time, so that one SIMD test (see
//! [`crate::Pack`]) replaces four scalar ones; the layout of Embree's `triangle4` leaves (Wald
//! et al., "Embree: A Kernel Framework for Efficient CPU Ray Tracing", SIGGRAPH 2014).
//!
//! A leaf of `count` primitives from `first` becomes `ceil(count / 4)` consecutive packs, in
//! leaf order; the wide node's leaf slot then names its first pack instead of its first
//! primitive, and each pack names the primitive of its lane 0, so ids and answers are those of
//! the scalar leaves. Primitives without a packed test ([`crate::Unpacked`]) keep their
//! leaves as primitive ranges.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::accel::Counter;
use crate::accel::bvh::{Bvh, BvhAccel, WideBvh};
use crate::geometry::{Closest, Hits, LANES};
use crate::{Pack, Primitive};

/// One pack and the primitive (in leaf order) of its lane 0.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct LeafPack<K> {
    /// Index of lane 0's primitive in [`BvhAccel::primitives`].
    pub first: u32,
    /// The packed primitives.
    pub pack: K,
}

/// A wide layout with its leaves: the nodes, and the packs their leaf slots name (none when
/// the primitive has no packed test).
#[derive(Clone, Debug)]
pub struct PackedWide<const N: usize, K> {
    /// The nodes.
    pub tree: WideBvh<N>,
    /// The leaf packs, in leaf order.
    pub packs: Vec<LeafPack<K>>,
}

impl<const N: usize, K> PackedWide<N, K> {
    /// Pack the leaves of `tree` (collapsed from `bvh`, whose primitives in leaf order are
    /// `prims`) and point its leaf slots at the packs.
    pub fn new<P: Primitive<Pack = K>>(mut tree: WideBvh<N>, bvh: &Bvh, prims: &[P]) -> Self
    where
        K: Pack<P>,
    {
        if !K::PACKED {
            return Self { tree, packs: Vec::new() };
        }
        let mut leaves: Vec<(u32, u32)> =
            bvh.nodes.iter().filter(|n| n.is_leaf() && n.count > 0).map(|n| (n.index, n.count)).collect();
        leaves.sort_unstable();
        // The first pack of each leaf.
        let starts: Vec<u32> = leaves
            .iter()
            .scan(0u32, |next, &(_, count)| {
                let start = *next;
                *next += count.div_ceil(LANES as u32);
                Some(start)
            })
            .collect();
        let packs = leaves
            .par_iter()
            .with_min_len(1024)
            .flat_map_iter(|&(first, count)| {
                (first..first + count).step_by(LANES).map(move |lane0| {
                    let end = (lane0 + LANES as u32).min(first + count);
                    LeafPack { first: lane0, pack: K::new(&prims[lane0 as usize..end as usize]) }
                })
            })
            .collect();
        tree.nodes.par_iter_mut().with_min_len(1024).for_each(|node| {
            for k in 0..N {
                if node.count(k) > 0 {
                    let leaf = leaves.binary_search_by_key(&node.child[k], |l| l.0).expect("a leaf of the tree");
                    node.child[k] = starts[leaf];
                }
            }
        });
        Self { tree, packs }
    }

    /// The first primitive of the leaf whose slot holds `child` (a tree with leaves has packs
    /// exactly when its primitive packs).
    #[inline(always)]
    pub fn leaf_first(&self, child: u32) -> u32 {
        if self.packs.is_empty() { child } else { self.packs[child as usize].first }
    }

    /// Bytes of nodes and packs.
    pub fn memory_bytes(&self) -> usize {
        self.tree.nodes.len() * size_of::<crate::accel::bvh::WideNode<N>>()
            + self.packs.len() * size_of::<LeafPack<K>>()
    }
}

impl<P: Primitive> BvhAccel<P> {
    /// Test a packed leaf of `count` primitives whose packs start at `pack`, updating the best
    /// hit; with `ANY`, true on the first hit. Per pack, the lane kept is the one a scalar
    /// loop would keep ([`crate::geometry::Hits::nearest`]; with `ANY`, the first hit). With
    /// `pairs` (the CPU has AVX2), two packs of a leaf are tested at once, with the same
    /// answers and counts: the pair's lanes are the leaf's primitives in order.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(in crate::accel::bvh) fn test_packs<C: Counter, const ANY: bool>(
        &self,
        packs: &[LeafPack<P::Pack>],
        pack: u32,
        count: u32,
        data: &<P::Pack as Pack<P>>::RayData,
        pairs: bool,
        best_t: &mut f32,
        best: &mut Option<(usize, Vec2)>,
        c: &mut C,
    ) -> bool {
        #[cfg(not(target_arch = "x86_64"))]
        let _ = pairs; // only x86-64 has the pair test
        let (mut left, mut at) = (count as usize, pack as usize);
        while left > 0 {
            let lp = &packs[at];
            #[cfg(target_arch = "x86_64")]
            if pairs && left > LANES {
                // SAFETY: `pairs` only where the CPU has AVX2.
                let hits = unsafe { lp.pack.intersect_pair(&packs[at + 1].pack, data, *best_t) };
                let lanes = left.min(2 * LANES);
                // SAFETY (the nearest lane's AVX2 pick): as for the test.
                let nearest = |h: &Hits<{ 2 * LANES }>, m| unsafe { crate::geometry::nearest8(&h.t, m) };
                if take_hit::<C, ANY, { 2 * LANES }>(&hits, lanes, lp.first, nearest, best_t, best, c) && ANY {
                    return true;
                }
                (left, at) = (left - lanes, at + 2);
                continue;
            }
            let lanes = left.min(LANES);
            let hits = lp.pack.intersect(data, *best_t);
            if take_hit::<C, ANY, LANES>(&hits, lanes, lp.first, Hits::nearest, best_t, best, c) && ANY {
                return true;
            }
            (left, at) = (left - lanes, at + 1);
        }
        false
    }

    /// Closest points on a packed leaf of `count` primitives whose packs start at `pack`,
    /// updating the best; the lane kept is the one a scalar loop keeps (the first of equal
    /// distances), and every lane is counted. With `pairs` (the CPU has AVX2), two packs at
    /// once, with the same answers and counts, as in [`Self::test_packs`].
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(in crate::accel::bvh) fn closest_in_packs<C: Counter>(
        &self,
        packs: &[LeafPack<P::Pack>],
        pack: u32,
        count: u32,
        p: Vec3,
        pairs: bool,
        best_d2: &mut f32,
        best: &mut Option<(usize, Vec3)>,
        c: &mut C,
    ) {
        #[cfg(not(target_arch = "x86_64"))]
        let _ = pairs; // only x86-64 has the pair test
        let (mut left, mut at) = (count as usize, pack as usize);
        while left > 0 {
            let lp = &packs[at];
            #[cfg(target_arch = "x86_64")]
            if pairs && left > LANES {
                // SAFETY: `pairs` only where the CPU has AVX2.
                let found = unsafe { lp.pack.closest_points_pair(&packs[at + 1].pack, p) };
                let lanes = left.min(2 * LANES);
                take_nearest(&found, lanes, lp.first, best_d2, best, c);
                (left, at) = (left - lanes, at + 2);
                continue;
            }
            let lanes = left.min(LANES);
            take_nearest(&lp.pack.closest_points(p), lanes, lp.first, best_d2, best, c);
            (left, at) = (left - lanes, at + 1);
        }
    }
}

/// Count the first `lanes` lanes of a closest-point test whose lane 0 is primitive `first`
/// and keep the nearest that improves on the best (the first of equal distances).
#[inline(always)]
fn take_nearest<C: Counter, const L: usize>(
    found: &Closest<L>,
    lanes: usize,
    first: u32,
    best_d2: &mut f32,
    best: &mut Option<(usize, Vec3)>,
    c: &mut C,
) {
    for k in 0..lanes {
        c.prim_distance(first + k as u32, found.d2[k]);
        if found.d2[k] < *best_d2 {
            *best_d2 = found.d2[k];
            *best = Some((first as usize + k, found.point(k)));
        }
    }
}

/// Report the first `lanes` lanes of a test whose lane 0 is primitive `first` as the scalar
/// loop would (a hit only where it improves on the lanes before; with `ANY` nothing after the
/// first hit) and keep the best; true when a lane hit. `nearest` picks a mask's nearest lane
/// as [`Hits::nearest`] does (the pair tests pass its AVX2 twin).
#[inline(always)]
fn take_hit<C: Counter, const ANY: bool, const L: usize>(
    hits: &Hits<L>,
    lanes: usize,
    first: u32,
    nearest: impl Fn(&Hits<L>, u32) -> usize,
    best_t: &mut f32,
    best: &mut Option<(usize, Vec2)>,
    c: &mut C,
) -> bool {
    let mask = hits.mask & ((1 << lanes) - 1);
    let lane = match mask {
        0 => lanes,
        _ if ANY => mask.trailing_zeros() as usize,
        _ => nearest(hits, mask),
    };
    let mut running = *best_t;
    for k in 0..if ANY { (lane + 1).min(lanes) } else { lanes } {
        let improves = mask & (1 << k) != 0 && hits.t[k] <= running;
        if improves {
            running = hits.t[k];
        }
        c.prim(first + k as u32, improves.then_some(hits.t[k]));
    }
    if mask != 0 {
        *best_t = hits.t[lane];
        *best = Some((first as usize + lane, Vec2::new(hits.u[lane], hits.v[lane])));
    }
    mask != 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::{BuildParams, Layout};
    use crate::accel::{Accel, QueryStats, Traversal};
    use crate::geometry::WatertightTriangle;
    use crate::mesh::scenes;
    use crate::workload;

    /// Packed leaves answer exactly as the binary tree's scalar leaves (random triangles: no
    /// ties), count every primitive they test, and cover every primitive once.
    #[test]
    fn packed_leaves_answer_as_scalar_leaves() {
        let (tris, ids) = scenes::soup(5000, 0.2, 9).triangles();
        let tris: Vec<_> = tris.into_iter().map(WatertightTriangle).collect();
        let params = BuildParams { max_leaf_size: 8, ..BuildParams::default() };
        let binary = BvhAccel::build(&tris, &ids, &params);
        let rays = workload::random_rays(&binary.bvh().nodes[0].bounds(), 3000, 2);
        for layout in [Layout::Bvh4, Layout::Bvh8] {
            let wide = binary.clone().with_layout(layout);
            let packs = match (wide.wide4(), wide.wide8()) {
                (Some(w), _) => w.packs.clone(),
                (_, Some(w)) => w.packs.clone(),
                _ => unreachable!(),
            };
            let lanes: usize = (0..packs.len())
                .map(|i| if i + 1 < packs.len() { (packs[i + 1].first - packs[i].first).min(4) as usize } else { 4 })
                .sum();
            assert!(lanes >= tris.len(), "{layout:?}: every primitive is in a pack");
            let mut hits = 0;
            for ray in &rays {
                assert_eq!(wide.closest_hit(ray), binary.closest_hit(ray), "{layout:?} {ray:?}");
                assert_eq!(wide.any_hit(ray).is_some(), binary.any_hit(ray).is_some(), "{layout:?} {ray:?}");
                let mut stats = QueryStats::default();
                if wide.ray_query::<_, false>(ray, &mut stats).is_some() {
                    hits += 1;
                    assert!(stats.prims_tested > 0);
                }
            }
            assert!(hits > 300, "{layout:?}: the rays hit ({hits})");
        }
    }
}
