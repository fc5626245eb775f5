//! Closest point on the grid's primitives: search shells of cells around the point's cell,
//! nearest shell first, until no cell outside the searched block can be closer than the best
//! point found.

use glam::{UVec3, Vec3};

use super::Grid;
use crate::Primitive;
use crate::accel::candidates::PointCandidates;
use crate::accel::{Counter, Cull, NodeRef, PointHit, Stop};
use crate::geometry::Aabb;

impl<P: Primitive> Grid<P> {
    pub(super) fn closest<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        if self.cell_count() == 0 || !p.is_finite() {
            return None;
        }
        let start = self.cell_of(p);
        let last = self.res - 1;
        let mut found = PointCandidates::new(&self.prims);
        for k in 0.. {
            // The block of cells within Chebyshev distance k of the start, and the previous one.
            let lo = start.saturating_sub(UVec3::splat(k));
            let hi = (start + k).min(last);
            let inner = (k > 0).then(|| (start.saturating_sub(UVec3::splat(k - 1)), (start + k - 1).min(last)));
            for z in lo.z..=hi.z {
                for y in lo.y..=hi.y {
                    // Where this row crosses the previous block, its cells were searched: only
                    // the cells either side of it are new (the same cells, in the same order,
                    // as walking the whole row and skipping those, without the walk).
                    let searched = inner.filter(|(a, b)| (a.y..=b.y).contains(&y) && (a.z..=b.z).contains(&z));
                    let (before, after) = searched.map_or((hi.x + 1, hi.x + 1), |(a, b)| (a.x, b.x + 1));
                    for x in (lo.x..before).chain(after..hi.x + 1) {
                        let cell = UVec3::new(x, y, z);
                        let d2 = self.cell_box(cell).distance_squared(p);
                        let node = NodeRef::Cell(cell.to_array());
                        c.box_distance(node, d2);
                        if d2 >= found.best_d2 {
                            c.cull(node, Cull::Farther { d2, best: found.best_d2 });
                            continue;
                        }
                        c.visit(node, d2, f32::NAN);
                        found.test(self.cell_primitives(cell), p, c);
                    }
                }
            }
            if lo == UVec3::ZERO && hi == last || found.best_d2 <= self.outside_distance_squared(p, lo, hi) {
                break;
            }
        }
        c.stop(Stop::Exhausted);
        found.into_hit(&self.ids, p)
    }

    /// Squared distance from `p` to the nearest grid cell outside the block `lo..=hi`: the
    /// nearest of the (up to six) slabs of the grid beyond the block's faces.
    fn outside_distance_squared(&self, p: Vec3, lo: UVec3, hi: UVec3) -> f32 {
        let block = Aabb::new(self.cell_box(lo).min, self.cell_box(hi).max);
        let mut nearest = f32::INFINITY;
        for a in 0..3 {
            if lo[a] > 0 {
                let mut slab = self.bounds;
                slab.max[a] = block.min[a];
                nearest = nearest.min(slab.distance_squared(p));
            }
            if hi[a] < self.res[a] - 1 {
                let mut slab = self.bounds;
                slab.min[a] = block.max[a];
                nearest = nearest.min(slab.distance_squared(p));
            }
        }
        nearest
    }
}
