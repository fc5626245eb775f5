//! Binned SAH: Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies"
//! (IEEE Symposium on Interactive Ray Tracing 2007).
//!
//! Centres are projected into `B` equal buckets per axis; the SAH is evaluated only at bucket
//! boundaries, in two linear sweeps over box areas. The children's boxes are unions of their
//! buckets; the partition pass measures their centre bounds. Two-reference nodes, a third of
//! all nodes, take a shortcut that gives the same answer without buckets.

use glam::{BVec3A, Vec3A};
use rayon::prelude::*;

use super::primref::{Bounds, NodeBounds, PrimRef};
use super::{BuildParams, MAX_BINS, Split};

#[derive(Clone, Copy)]
struct Bucket {
    count: u32,
    bounds: Bounds,
}

const EMPTY: Bucket = Bucket { count: 0, bounds: Bounds::EMPTY };

/// Bucket storage reused across the nodes one thread builds, so a node clears only the
/// `3 × bins` buckets it uses. Two sets: large nodes bin even and odd references into separate
/// sets and merge them, so that neighbours falling into the same bucket (the rule in meshes
/// stored in scan order) do not wait on each other's read-modify-write of that bucket.
pub(super) struct Scratch {
    buckets: Vec<Bucket>,
}

impl Scratch {
    pub fn new() -> Self {
        Self { buckets: vec![EMPTY; 6 * MAX_BINS] }
    }
}

/// Nodes with at least this many references bin into two bucket sets.
const TWO_SETS: usize = 256;

/// How one node's centres map to buckets: bucket `floor((c - lo) * scale)` per axis.
struct Mapping {
    bins: usize,
    lo: Vec3A,
    scale: Vec3A,
}

impl Mapping {
    #[inline(always)]
    fn new(params: &BuildParams, n: usize, centers: &Bounds) -> Self {
        let bins = params.bins_for(n);
        let extent = centers.extent();
        // The largest centre lands in the last bucket, not one past it. An extent so small
        // that the scale overflows gets none: everything stays in bucket 0 on that axis.
        let scale = (bins as f32 * (1.0 - 1e-6)) / extent;
        let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO) & scale.is_finite_mask(), scale, Vec3A::ZERO);
        Self { bins, lo: centers.lo, scale }
    }

    /// Whether the centres can be told apart along `axis`.
    #[inline(always)]
    fn separates(&self, axis: usize) -> bool {
        self.scale[axis] > 0.0
    }

    /// The three bucket indices of a centre: clamped in SIMD, then truncated per lane.
    #[inline(always)]
    fn buckets(&self, c: Vec3A) -> [usize; 3] {
        let k = ((c - self.lo) * self.scale).clamp(Vec3A::ZERO, Vec3A::splat((self.bins - 1) as f32));
        // SAFETY: every lane is finite and in [0, MAX_BINS) after the clamp (NaN cannot occur:
        // centres and `scale` are finite), so the unchecked conversion is exact; the checked
        // `as` cast would add a NaN and range test per lane in the hottest loop.
        unsafe {
            [
                k.x.to_int_unchecked::<u32>() as usize,
                k.y.to_int_unchecked::<u32>() as usize,
                k.z.to_int_unchecked::<u32>() as usize,
            ]
        }
    }
}

/// Choose the cheapest bucket boundary over the axes tried and partition `refs` at it.
/// `None` when all centres coincide (no axis has extent).
#[inline(always)]
pub(super) fn split(
    params: &BuildParams,
    refs: &mut [PrimRef],
    node: &NodeBounds,
    scratch: &mut Scratch,
) -> Option<Split> {
    let map = Mapping::new(params, refs.len(), &node.centers);
    let axes: &[usize] = if params.all_axes { &[0, 1, 2] } else { &[node.centers.largest_axis()] };
    if refs.len() == 2 {
        return split_pair(refs, &map, axes);
    }
    let parallel = params.parallel && refs.len() >= PARALLEL_BINNING && rayon::current_num_threads() > 1;
    split_binned(refs, &map, axes, params.all_axes, parallel, scratch)
}

/// The general path: fill the buckets, sweep them, partition.
#[inline(always)]
fn split_binned(
    refs: &mut [PrimRef],
    map: &Mapping,
    axes: &[usize],
    all_axes: bool,
    parallel: bool,
    scratch: &mut Scratch,
) -> Option<Split> {
    let buckets = if parallel {
        fill_parallel(refs, map, axes, all_axes, scratch)
    } else {
        fill(refs, map, axes, all_axes, scratch)
    };
    let (_, axis, boundary) = cheapest_boundary(buckets, map.bins, refs.len() as u32)?;

    // The children's boxes are the unions of their buckets (exact: min and max do not round).
    let axis_buckets = &buckets[axis * map.bins..(axis + 1) * map.bins];
    let union = |bs: &[Bucket]| bs.iter().fold(Bounds::EMPTY, |u, b| u.union(b.bounds));
    let (left_box, right_box) = (union(&axis_buckets[..boundary]), union(&axis_buckets[boundary..]));
    let (mid, left_centers, right_centers) = partition(refs, axis, map, boundary as f32);
    Some(Split {
        mid,
        left: NodeBounds { boxes: left_box, centers: left_centers },
        right: NodeBounds { boxes: right_box, centers: right_centers },
    })
}

/// Nodes with at least this many references are binned in parallel chunks of half as many.
const PARALLEL_BINNING: usize = 1 << 15;

/// [`fill`] over chunks on rayon's pool, merged exactly (counts add, min and max do not
/// round), so the buckets are the serial pass's. Only the top nodes are this big, and without
/// it their binning is the serial part of a parallel build.
fn fill_parallel<'a>(
    refs: &[PrimRef],
    map: &Mapping,
    axes: &[usize],
    all_axes: bool,
    scratch: &'a mut Scratch,
) -> &'a [Bucket] {
    let used = 3 * map.bins;
    let merged = refs
        .par_chunks(PARALLEL_BINNING / 2)
        .map(|chunk| {
            let mut own = Scratch::new();
            fill(chunk, map, axes, all_axes, &mut own);
            own
        })
        .reduce_with(|mut a, b| {
            merge(&mut a.buckets[..used], &b.buckets[..used]);
            a
        });
    if let Some(merged) = merged {
        scratch.buckets[..used].copy_from_slice(&merged.buckets[..used]);
    }
    &scratch.buckets[..used]
}

/// Bin every reference on the axes tried, in one pass; the filled buckets, `bins` per axis.
#[inline(always)]
fn fill<'a>(refs: &[PrimRef], map: &Mapping, axes: &[usize], all_axes: bool, scratch: &'a mut Scratch) -> &'a [Bucket] {
    let bins = map.bins;
    let (buckets, second) = scratch.buckets.split_at_mut(3 * MAX_BINS);
    let (buckets, second) = (&mut buckets[..3 * bins], &mut second[..3 * bins]);
    buckets.fill(EMPTY);
    let add = |buckets: &mut [Bucket], slot: usize, r: &PrimRef| {
        let b = &mut buckets[slot];
        b.count += 1;
        b.bounds.grow_box(r);
    };
    if !all_axes {
        let axis = axes[0];
        for r in refs {
            add(buckets, axis * bins + map.buckets(r.center2())[axis], r);
        }
    } else if refs.len() < TWO_SETS {
        for r in refs {
            for (axis, &slot) in map.buckets(r.center2()).iter().enumerate() {
                add(buckets, axis * bins + slot, r);
            }
        }
    } else {
        second.fill(EMPTY);
        let pairs = refs.chunks_exact(2);
        if let [r] = pairs.remainder() {
            for (axis, &slot) in map.buckets(r.center2()).iter().enumerate() {
                add(buckets, axis * bins + slot, r);
            }
        }
        for pair in pairs {
            let (k0, k1) = (map.buckets(pair[0].center2()), map.buckets(pair[1].center2()));
            for axis in 0..3 {
                add(buckets, axis * bins + k0[axis], &pair[0]);
                add(second, axis * bins + k1[axis], &pair[1]);
            }
        }
        merge(buckets, second);
    }
    buckets
}

/// Add `from`'s buckets into `into`'s. Counts add and min and max do not round, so merged
/// buckets equal those of one pass over all the references: the tree is the same.
#[inline(always)]
fn merge(into: &mut [Bucket], from: &[Bucket]) {
    for (b, o) in into.iter_mut().zip(from) {
        b.count += o.count;
        b.bounds = b.bounds.union(o.bounds);
    }
}

/// The boundary with the smallest SAH cost (without constants) as `(cost, axis, boundary)`:
/// references in buckets below `boundary` go left. `None` when no axis separates them.
/// Axes that were not binned hold empty buckets, which never separate.
///
/// The three axes are swept together, as three independent dependency chains, and every
/// boundary is evaluated, empty buckets included, without branching on them. A boundary
/// beside an empty bucket repeats the next one's partition with the same cost to the bit, and
/// the choice runs axis by axis from the top boundary down, keeping the first minimum, so the
/// higher of two such boundaries is the one kept.
#[inline(always)]
fn cheapest_boundary(buckets: &[Bucket], bins: usize, n: u32) -> Option<(f32, usize, usize)> {
    let bucket = |axis: usize, j: usize| &buckets[axis * bins + j];
    // cost[j][axis]: the boundary below bucket j; first the part below it, then the whole.
    let mut cost = [[0.0f32; 3]; MAX_BINS];
    let (mut count_below, mut bound_below) = ([0u32; 3], [Bounds::EMPTY; 3]);
    for (j, row) in cost.iter_mut().enumerate().take(bins).skip(1) {
        for axis in 0..3 {
            let b = bucket(axis, j - 1);
            count_below[axis] += b.count;
            bound_below[axis] = bound_below[axis].union(b.bounds);
            row[axis] = count_below[axis] as f32 * bound_below[axis].area();
        }
    }
    let mut separates = [[false; 3]; MAX_BINS];
    let (mut count_above, mut bound_above) = ([0u32; 3], [Bounds::EMPTY; 3]);
    for j in (1..bins).rev() {
        for axis in 0..3 {
            let b = bucket(axis, j);
            count_above[axis] += b.count;
            bound_above[axis] = bound_above[axis].union(b.bounds);
            cost[j][axis] += count_above[axis] as f32 * bound_above[axis].area();
            separates[j][axis] = count_above[axis] > 0 && count_above[axis] < n;
        }
    }
    let mut best: Option<(f32, usize, usize)> = None;
    for axis in 0..3 {
        for j in (1..bins).rev() {
            if separates[j][axis] && best.is_none_or(|(c, ..)| cost[j][axis] < c) {
                best = Some((cost[j][axis], axis, j));
            }
        }
    }
    best
}

/// Move the references whose scaled centre offset along `axis` is below `plane` to the front,
/// in the order a swap-as-you-go partition gives, and measure both sides' centre bounds.
/// `floor(x) < b` iff `x < b` for integer b, so the unclamped offset puts each reference on
/// its bucket's side without recomputing the bucket. Branch-free: the side a reference takes
/// is data (unpredictable half the time), so the swap target and the bounds are selected.
#[inline(always)]
fn partition(refs: &mut [PrimRef], axis: usize, map: &Mapping, plane: f32) -> (usize, Bounds, Bounds) {
    let (lo, scale) = (map.lo[axis], map.scale[axis]);
    let (mut left, mut right) = (Bounds::EMPTY, Bounds::EMPTY);
    let mut mid = 0;
    for i in 0..refs.len() {
        let r = refs[i];
        let c = r.center2();
        let goes_left = (c[axis] - lo) * scale < plane;
        let mask = BVec3A::splat(goes_left);
        left.grow_point_masked(c, mask);
        right.grow_point_masked(c, !mask);
        // Swap with the first right-side reference, or with itself.
        let j = if goes_left { mid } else { i };
        refs[i] = refs[j];
        refs[j] = r;
        mid += goes_left as usize;
    }
    (mid, left, right)
}

/// The binned split of two references, without the buckets. Identical to the general path:
/// on every axis where the centres are apart they fall in the first and last bucket, so all
/// such axes cost the same and the first one tried wins; the lower centre goes left.
#[inline(always)]
fn split_pair(refs: &mut [PrimRef], map: &Mapping, axes: &[usize]) -> Option<Split> {
    let axis = axes.iter().copied().find(|&axis| map.separates(axis))?;
    if refs[1].center2()[axis] < refs[0].center2()[axis] {
        refs.swap(0, 1);
    }
    let side = |r: &PrimRef| {
        let mut b = NodeBounds::EMPTY;
        b.add(r, r.center2());
        b
    };
    Some(Split { mid: 1, left: side(&refs[0]), right: side(&refs[1]) })
}

#[cfg(test)]
mod tests {
    use glam::Vec3;
    use proptest::prelude::*;

    use super::*;
    use crate::geometry::Aabb;

    /// Coordinates from a few values, so that centres often coincide on some axes.
    fn coord() -> impl Strategy<Value = f32> {
        prop_oneof![Just(0.0f32), Just(1.0), Just(-2.5), -10.0f32..10.0]
    }

    fn aabb() -> impl Strategy<Value = Aabb> {
        ([coord(), coord(), coord()], [0.0f32..3.0, 0.0f32..3.0, 0.0f32..3.0]).prop_map(|(lo, size)| {
            let lo = Vec3::from_array(lo);
            Aabb::new(lo, lo + Vec3::from_array(size))
        })
    }

    proptest! {
        #[test]
        fn pair_shortcut_equals_binning(a in aabb(), b in aabb(), all_axes: bool) {
            let params = BuildParams { all_axes, ..BuildParams::default() };
            let refs = [PrimRef::new(&a, 0), PrimRef::new(&b, 1)];
            let (mut general, mut shortcut) = (refs, refs);
            let node = NodeBounds::of(&refs);
            let map = Mapping::new(&params, 2, &node.centers);
            let axes: &[usize] = if all_axes { &[0, 1, 2] } else { &[node.centers.largest_axis()] };
            let expected = split_binned(&mut general, &map, axes, all_axes, false, &mut Scratch::new());
            let got = split(&params, &mut shortcut, &node, &mut Scratch::new());
            prop_assert_eq!(general, shortcut);
            prop_assert_eq!(expected.map(|s| (s.mid, s.left, s.right)), got.map(|s| (s.mid, s.left, s.right)));
        }
    }
}
