//! Binned SAH: Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies"
//! (IEEE Symposium on Interactive Ray Tracing 2007).
//!
//! Centres are projected into `B` equal buckets per axis; the SAH is evaluated only at bucket
//! boundaries, in two linear sweeps over box areas. Empty buckets are skipped (a cut beside an
//! empty bucket gives the same partition as the next one), which keeps the many small nodes
//! near the leaves cheap. The children's boxes and centre bounds are gathered by the
//! partition pass itself.

use glam::Vec3A;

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

/// Choose the cheapest bucket boundary over all axes and partition `refs` at it.
/// `None` when all centres coincide (no axis has extent).
pub(super) fn split(
    params: &BuildParams,
    refs: &mut [PrimRef],
    node: &NodeBounds,
    scratch: &mut Scratch,
) -> Option<Split> {
    // A node of n primitives fills at most n buckets, and near the leaves the per-bucket work
    // (clearing, scanning, sweeping three axes) outweighs the per-primitive work: below 2B
    // primitives, n/2 buckets (at least 4). Measured on the dragon (202k triangles): 6% faster
    // build for a SAH cost 0.006% higher.
    let bins = params.bins.min((refs.len() / 2).max(4));
    let extent = node.centers.extent();
    let lo = node.centers.lo;
    // Scale so that the largest centre lands in the last bucket, not one past it.
    let scale = Vec3A::select(extent.cmpgt(Vec3A::ZERO), (bins as f32 * (1.0 - 1e-6)) / extent, Vec3A::ZERO);
    let last = Vec3A::splat((bins - 1) as f32);
    let bucket_of = |c: Vec3A| bucket_index((c - lo) * scale, last);

    // Fill the buckets of the axes tried, in one pass over the references.
    let axes: &[usize] = if params.all_axes { &[0, 1, 2] } else { &[node.centers.largest_axis()] };
    let two_sets = params.all_axes && refs.len() >= TWO_SETS;
    let (buckets, second) = scratch.buckets.split_at_mut(3 * MAX_BINS);
    let (buckets, second) = (&mut buckets[..3 * bins], &mut second[..3 * bins]);
    for &axis in axes {
        buckets[axis * bins..(axis + 1) * bins].fill(EMPTY);
    }
    let add = |buckets: &mut [Bucket], slot: usize, r: &PrimRef| {
        let b = &mut buckets[slot];
        b.count += 1;
        b.bounds.grow_box(r);
    };
    if two_sets {
        second.fill(EMPTY);
        let pairs = refs.chunks_exact(2);
        let rest = pairs.remainder();
        for pair in pairs {
            let (k0, k1) = (bucket_of(pair[0].center2()), bucket_of(pair[1].center2()));
            for axis in 0..3 {
                add(buckets, axis * bins + k0[axis], &pair[0]);
                add(second, axis * bins + k1[axis], &pair[1]);
            }
        }
        for r in rest {
            let k = bucket_of(r.center2());
            for (axis, &slot) in k.iter().enumerate() {
                add(buckets, axis * bins + slot, r);
            }
        }
        // Min and max are exact, so the merged buckets equal one set's: the tree is the same.
        for (b, o) in buckets.iter_mut().zip(second.iter()) {
            b.count += o.count;
            b.bounds = b.bounds.union(o.bounds);
        }
    } else if params.all_axes {
        for r in refs.iter() {
            let k = bucket_of(r.center2());
            for (axis, &slot) in k.iter().enumerate() {
                add(buckets, axis * bins + slot, r);
            }
        }
    } else {
        let axis = axes[0];
        let (axis_lo, axis_scale, top) = (lo[axis], scale[axis], (bins - 1) as f32);
        for r in refs.iter() {
            let x = ((r.center2()[axis] - axis_lo) * axis_scale).clamp(0.0, top);
            add(buckets, axis * bins + x as usize, r);
        }
    }

    // Compute costs for splitting before each non-empty bucket, sweeping from both ends.
    let mut best: Option<(f32, usize, usize)> = None; // (cost without constants, axis, boundary)
    for &axis in axes {
        if extent[axis] <= 0.0 {
            continue;
        }
        let axis_buckets = &buckets[axis * bins..(axis + 1) * bins];
        let mut used = [0u8; MAX_BINS];
        let mut m = 0;
        for (i, b) in axis_buckets.iter().enumerate() {
            if b.count > 0 {
                used[m] = i as u8;
                m += 1;
            }
        }
        let mut cost_below = [0.0f32; MAX_BINS];
        let (mut count_below, mut bound_below) = (0u32, Bounds::EMPTY);
        for j in 0..m.saturating_sub(1) {
            let b = &axis_buckets[used[j] as usize];
            count_below += b.count;
            bound_below = bound_below.union(b.bounds);
            cost_below[j] = count_below as f32 * bound_below.area();
        }
        let (mut count_above, mut bound_above) = (0u32, Bounds::EMPTY);
        for j in (1..m).rev() {
            let b = &axis_buckets[used[j] as usize];
            count_above += b.count;
            bound_above = bound_above.union(b.bounds);
            let cost = cost_below[j - 1] + count_above as f32 * bound_above.area();
            // Find the bucket to split at that minimizes the SAH metric (first minimum wins).
            if best.is_none_or(|(c, ..)| cost < c) {
                best = Some((cost, axis, used[j] as usize));
            }
        }
    }
    let (_, axis, boundary) = best?;

    // Partition, measuring both sides as the references go by. `floor(x) < b` iff `x < b` for
    // integer b, so comparing the unclamped scaled offset puts each reference in its bucket's
    // side without recomputing the bucket.
    let (mut left, mut right) = (NodeBounds::EMPTY, NodeBounds::EMPTY);
    let (axis_lo, axis_scale, plane) = (lo[axis], scale[axis], boundary as f32);
    let mut mid = 0;
    for i in 0..refs.len() {
        let r = refs[i];
        let c = r.center2();
        if (c[axis] - axis_lo) * axis_scale < plane {
            left.add(&r, c);
            refs.swap(i, mid);
            mid += 1;
        } else {
            right.add(&r, c);
        }
    }
    Some(Split { mid, left, right })
}

/// Bucket indices of a scaled centre offset: clamped in SIMD, then truncated per lane.
#[inline(always)]
fn bucket_index(scaled: Vec3A, last: Vec3A) -> [usize; 3] {
    let k = scaled.clamp(Vec3A::ZERO, last);
    // SAFETY: every lane is finite and in [0, MAX_BINS) after the clamp (NaN cannot occur:
    // centres are finite and `scale` is finite), so the unchecked conversion is exact; the
    // checked `as` cast would add a NaN and range test per lane in the hottest loop.
    unsafe {
        [
            k.x.to_int_unchecked::<u32>() as usize,
            k.y.to_int_unchecked::<u32>() as usize,
            k.z.to_int_unchecked::<u32>() as usize,
        ]
    }
}
