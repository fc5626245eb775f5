//! Full-sweep SAH (MacDonald & Booth, "Heuristics for ray tracing using space subdivision",
//! The Visual Computer 1990): sort by centre on each axis and evaluate the SAH between every
//! pair of neighbours. The best SAH a top-down object split can find; O(N log² N) overall.

use super::primref::{Bounds, PrimRef};
use super::{Split, by_center};

/// Sort `refs` along the best axis and return the cut with the smallest SAH cost.
pub(super) fn split(refs: &mut [PrimRef]) -> Option<Split> {
    let n = refs.len();
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, cut)
    let mut area_above = vec![0.0f32; n];
    for axis in 0..3 {
        refs.sort_unstable_by(by_center(axis));
        // Surface areas of the suffixes, right to left.
        let mut bound_above = Bounds::EMPTY;
        for i in (1..n).rev() {
            bound_above.grow_box(&refs[i]);
            area_above[i] = bound_above.area();
        }
        let mut bound_below = Bounds::EMPTY;
        for cut in 1..n {
            bound_below.grow_box(&refs[cut - 1]);
            let cost = cut as f32 * bound_below.area() + (n - cut) as f32 * area_above[cut];
            if best.is_none_or(|(c, ..)| cost < c) {
                best = Some((cost, axis, cut));
            }
        }
    }
    let (_, axis, cut) = best?;
    if axis != 2 {
        refs.sort_unstable_by(by_center(axis));
    }
    Some(Split::measured(refs, cut))
}
