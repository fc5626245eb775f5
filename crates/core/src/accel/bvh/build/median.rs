//! The two median splits, for teaching and as the fallback of the others.

use super::{Input, by_centroid, partition};
use crate::geometry::Aabb;

/// Equal counts: the lower half by centroid along the longest centroid axis goes left. Always
/// separates (`mid = n / 2`), so it is also the fallback when another strategy fails.
pub(super) fn object_median(input: &Input, refs: &mut [u32], centroid_bounds: &Aabb) -> usize {
    let axis = centroid_bounds.largest_axis();
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, by_centroid(input, axis));
    mid
}

/// The midpoint of the centroid extent along its longest axis. `None` when every centroid is
/// the same point; may put everything on one side when the extent is a few ulps wide, which the
/// work loop treats as a failed split.
pub(super) fn spatial_median(
    input: &Input,
    refs: &mut [u32],
    centroid_bounds: &Aabb,
) -> Option<usize> {
    let axis = centroid_bounds.largest_axis();
    if centroid_bounds.extent()[axis] <= 0.0 {
        return None;
    }
    let plane = centroid_bounds.centroid()[axis];
    Some(partition(refs, |r| {
        input.centroids[r as usize][axis] < plane
    }))
}
