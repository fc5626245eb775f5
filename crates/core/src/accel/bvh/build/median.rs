//! The two median splits, for teaching and as the fallback of the others.

use super::primref::{NodeBounds, PrimRef};
use super::{Split, by_center, partition};

/// Equal counts: the lower half by centre along the longest centre axis goes left. Always
/// separates (`mid = n / 2`), so it is also the fallback when another strategy fails.
pub(super) fn object_median(refs: &mut [PrimRef], bounds: &NodeBounds) -> Split {
    let axis = bounds.centers.largest_axis();
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, by_center(axis));
    Split::measured(refs, mid)
}

/// The midpoint of the centre extent along its longest axis. `None` when every centre is the
/// same point; may put everything on one side when the extent is a few ulps wide, which the
/// work loop treats as a failed split.
pub(super) fn spatial_median(refs: &mut [PrimRef], bounds: &NodeBounds) -> Option<Split> {
    let axis = bounds.centers.largest_axis();
    if bounds.centers.extent()[axis] <= 0.0 {
        return None;
    }
    let plane = 0.5 * (bounds.centers.lo[axis] + bounds.centers.hi[axis]);
    let mid = partition(refs, |r| r.center2()[axis] < plane);
    Some(Split::measured(refs, mid))
}
