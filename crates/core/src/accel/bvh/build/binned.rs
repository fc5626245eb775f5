//! Binned SAH: Wald, "On fast Construction of SAH-based Bounding Volume Hierarchies"
//! (IEEE Symposium on Interactive Ray Tracing 2007).
//!
//! Centroids are projected into `B` equal buckets per axis; the SAH is evaluated only at the
//! `B - 1` bucket boundaries, in two linear sweeps.

use super::{Input, partition};
use crate::geometry::Aabb;

#[derive(Clone, Copy)]
struct Bucket {
    count: u32,
    bounds: Aabb,
}

/// Choose the cheapest bucket boundary over all axes and partition `refs` at it.
/// `None` when all centroids coincide (no axis has extent).
pub(super) fn split(input: &Input, refs: &mut [u32], centroid_bounds: &Aabb) -> Option<usize> {
    let bins = input.params.bins;
    let extent = centroid_bounds.extent();
    let lo = centroid_bounds.min;
    // Scale so that the largest centroid lands in the last bucket, not one past it.
    let scale = extent.map(|e| {
        if e > 0.0 {
            bins as f32 * (1.0 - 1e-6) / e
        } else {
            0.0
        }
    });
    let bucket_of = |r: u32, axis: usize| {
        let k = ((input.centroids[r as usize][axis] - lo[axis]) * scale[axis]) as usize;
        k.min(bins - 1)
    };

    // Fill the buckets of the three axes in one pass over the references.
    let empty = Bucket {
        count: 0,
        bounds: Aabb::EMPTY,
    };
    let mut buckets = [vec![empty; bins], vec![empty; bins], vec![empty; bins]];
    for &r in refs.iter() {
        let b = input.boxes[r as usize];
        for (axis, axis_buckets) in buckets.iter_mut().enumerate() {
            let bucket = &mut axis_buckets[bucket_of(r, axis)];
            bucket.count += 1;
            bucket.bounds = bucket.bounds.union(b);
        }
    }

    // Compute costs for splitting after each bucket, sweeping from both ends.
    let mut best: Option<(f32, usize, usize)> = None; // (cost without constants, axis, boundary)
    for (axis, axis_buckets) in buckets.iter().enumerate() {
        if extent[axis] <= 0.0 {
            continue;
        }
        let mut cost_below = vec![0.0f32; bins];
        let (mut count_below, mut bound_below) = (0u32, Aabb::EMPTY);
        for (i, bucket) in axis_buckets[..bins - 1].iter().enumerate() {
            count_below += bucket.count;
            bound_below = bound_below.union(bucket.bounds);
            cost_below[i] = count_below as f32 * bound_below.surface_area();
        }
        let (mut count_above, mut bound_above) = (0u32, Aabb::EMPTY);
        for i in (1..bins).rev() {
            count_above += axis_buckets[i].count;
            bound_above = bound_above.union(axis_buckets[i].bounds);
            let cost = cost_below[i - 1] + count_above as f32 * bound_above.surface_area();
            // Find bucket to split at that minimizes the SAH metric (first minimum wins).
            if count_above > 0
                && count_above < refs.len() as u32
                && best.is_none_or(|(c, ..)| cost < c)
            {
                best = Some((cost, axis, i));
            }
        }
    }
    let (_, axis, boundary) = best?;
    Some(partition(refs, |r| bucket_of(r, axis) < boundary))
}
