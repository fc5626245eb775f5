//! Ray queries on the grid: walk the cells front to back; a hit found in a cell ends the walk
//! once it lies within that cell (t ≤ the cell's exit), because every cell before it has been
//! searched. Hits beyond the current cell are kept, not discarded, so a triangle tested once
//! need not be tested again: the mailbox skips repeats.

use glam::Vec3;

use super::Grid;
use crate::Primitive;
use crate::accel::candidates::RayCandidates;
use crate::accel::{AccelStats, Counter, Hit, PointHit, Stop, Traversal};
use crate::geometry::Ray;

impl<P: Primitive> Grid<P> {
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        let mut found = RayCandidates::new(&self.prims, ray);
        for visit in self.walk(ray, ray.t_max) {
            c.cell(&visit);
            found.test(self.cell_primitives(visit.cell), ray, ANY, c);
            if found.found() && (ANY || found.best_t <= visit.t_exit) {
                c.stop(if ANY { Stop::AnyHit } else { Stop::HitInside { t: found.best_t, exit: visit.t_exit } });
                return found.into_hit(&self.ids);
            }
        }
        c.stop(Stop::Exhausted);
        found.into_hit(&self.ids)
    }
}

impl<P: Primitive> Traversal for Grid<P> {
    fn label(&self) -> &str {
        "grid"
    }

    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, ANY>(ray, c)
    }

    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        self.closest(p, c)
    }

    fn structure_stats(&self) -> AccelStats {
        let cells = self.cell_count();
        let mut s = AccelStats {
            accel: "grid".into(),
            layout: format!("grid {}x{}x{}", self.res.x, self.res.y, self.res.z),
            primitives: self.prims.len(),
            nodes: cells,
            depth: 0,
            primitive_references: self.cell_prims.len(),
            memory_bytes: 4 * (self.cell_start.len() + self.cell_prims.len()) + self.prims.len() * (size_of::<P>() + 4),
            sah_cost: None,
            build_ms: self.build_time.as_secs_f64() * 1e3,
            ..Default::default()
        };
        for w in self.cell_start.windows(2) {
            s.add_leaf((w[1] - w[0]) as usize);
        }
        // Leaves of a grid are its non-empty cells.
        s.leaves -= s.empty_leaves;
        if let Some(a) = self.coarsened_from {
            s.notes.push(format!(
                "grid built at {}x{}x{} instead of {}x{}x{}: the finer grid would list more than its budget of {} references per primitive",
                self.res.x,
                self.res.y,
                self.res.z,
                a.x,
                a.y,
                a.z,
                super::REFS_PER_PRIMITIVE
            ));
        }
        s
    }
}
