//! Full-sweep SAH (MacDonald & Booth, "Heuristics for ray tracing using space subdivision",
//! The Visual Computer 1990): sort by centroid on each axis and evaluate the SAH between every
//! pair of neighbours. The best SAH a top-down object split can find; O(N log² N) overall.

use super::{Input, by_centroid};
use crate::geometry::Aabb;

/// Sort `refs` along the best axis and return the cut with the smallest SAH cost.
pub(super) fn split(input: &Input, refs: &mut [u32]) -> Option<usize> {
    let n = refs.len();
    let mut best: Option<(f32, usize, usize)> = None; // (cost, axis, cut)
    let mut sorted = refs.to_vec();
    let mut area_above = vec![0.0f32; n];
    for axis in 0..3 {
        sorted.sort_unstable_by(by_centroid(input, axis));
        // Surface areas of the suffixes, right to left.
        let mut bound_above = Aabb::EMPTY;
        for i in (1..n).rev() {
            bound_above = bound_above.union(input.boxes[sorted[i] as usize]);
            area_above[i] = bound_above.surface_area();
        }
        let mut bound_below = Aabb::EMPTY;
        for cut in 1..n {
            bound_below = bound_below.union(input.boxes[sorted[cut - 1] as usize]);
            let cost = cut as f32 * bound_below.surface_area() + (n - cut) as f32 * area_above[cut];
            if best.is_none_or(|(c, ..)| cost < c) {
                best = Some((cost, axis, cut));
            }
        }
    }
    let (_, axis, cut) = best?;
    refs.sort_unstable_by(by_centroid(input, axis));
    Some(cut)
}
