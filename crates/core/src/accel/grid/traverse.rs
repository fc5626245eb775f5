//! Ray queries on the grid: walk the cells front to back; a hit found in a cell ends the walk
//! once it lies within that cell (t ≤ the cell's exit), because every cell before it has been
//! searched. Hits beyond the current cell are kept, not discarded, so a triangle tested once
//! need not be tested again: the mailbox skips repeats.

use glam::{Vec2, Vec3};

use super::Grid;
use crate::Primitive;
use crate::accel::mailbox::Mailbox;
use crate::accel::{AccelStats, Counter, Hit, PointHit, Traversal};
use crate::geometry::Ray;

impl<P: Primitive> Grid<P> {
    fn trace<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        let data = P::prepare(ray);
        let mut best_t = ray.t_max;
        let mut best: Option<(usize, Vec2)> = None;
        let mut mailbox = Mailbox::new();
        for visit in self.walk(ray, ray.t_max) {
            c.cell();
            for &p in self.cell_primitives(visit.cell) {
                if mailbox.seen(p) {
                    c.duplicate();
                    continue;
                }
                c.prim();
                if let Some((t, uv)) = self.prims[p as usize].intersect(&data, ray, best_t) {
                    best_t = t;
                    best = Some((p as usize, uv));
                    if ANY {
                        break;
                    }
                }
            }
            if best.is_some() && (ANY || best_t <= visit.t_exit) {
                break;
            }
        }
        best.map(|(i, uv)| Hit { t: best_t, prim: self.ids[i], uv })
    }
}

impl<P: Primitive> Traversal for Grid<P> {
    fn label(&self) -> &str {
        "grid"
    }

    fn closest_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, false>(ray, c)
    }

    fn any_hit_with<C: Counter>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        self.trace::<C, true>(ray, c)
    }

    fn closest_point_with<C: Counter>(&self, p: Vec3, c: &mut C) -> Option<PointHit> {
        self.closest(p, c)
    }

    fn structure_stats(&self) -> AccelStats {
        let mut histogram = Vec::new();
        let mut empty = 0;
        for w in self.cell_start.windows(2) {
            let n = (w[1] - w[0]) as usize;
            empty += (n == 0) as usize;
            if histogram.len() <= n {
                histogram.resize(n + 1, 0);
            }
            histogram[n] += 1;
        }
        let cells = self.cell_count();
        AccelStats {
            accel: "grid".into(),
            layout: format!("grid {}x{}x{}", self.res.x, self.res.y, self.res.z),
            primitives: self.prims.len(),
            nodes: cells,
            leaves: cells - empty,
            empty_leaves: empty,
            depth: 0,
            primitive_references: self.cell_prims.len(),
            memory_bytes: 4 * (self.cell_start.len() + self.cell_prims.len()) + self.prims.len() * (size_of::<P>() + 4),
            sah_cost: None,
            leaf_size_histogram: histogram,
            build_ms: self.build_time.as_secs_f64() * 1e3,
        }
    }
}
