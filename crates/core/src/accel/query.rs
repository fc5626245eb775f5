//! The one query interface every structure answers, and its per-query work counters.

use glam::{Vec2, Vec3};
use rayon::prelude::*;
use serde::Serialize;

use super::AccelStats;
use crate::geometry::Ray;

/// The nearest (or, for any-hit queries, some) intersection of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray, in units of the direction's length.
    pub t: f32,
    /// Index of the primitive in the mesh's triangle list as loaded (see `workload.md`).
    pub prim: u32,
    /// Barycentrics (triangles) or surface parameters (other primitives).
    pub uv: Vec2,
}

/// The point of the mesh closest to a query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointHit {
    /// The closest point.
    pub point: Vec3,
    /// Its distance from the query point.
    pub distance: f32,
    /// Index of the primitive it lies on, as in [`Hit::prim`].
    pub prim: u32,
}

/// Work done by one query (or summed over many).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct QueryStats {
    /// Nodes (BVH, k-d tree, octree) whose contents were examined.
    pub nodes_visited: u32,
    /// Bounding boxes tested against the ray (or measured against the point).
    pub boxes_tested: u32,
    /// Primitive intersection (or closest-point) tests.
    pub prims_tested: u32,
    /// Grid cells walked.
    pub cells_walked: u32,
    /// Primitive tests skipped because the primitive was already tested (mailboxing).
    pub duplicates_skipped: u32,
}

impl std::ops::AddAssign for QueryStats {
    fn add_assign(&mut self, o: Self) {
        self.nodes_visited += o.nodes_visited;
        self.boxes_tested += o.boxes_tested;
        self.prims_tested += o.prims_tested;
        self.cells_walked += o.cells_walked;
        self.duplicates_skipped += o.duplicates_skipped;
    }
}

/// Work summed over many queries, in 64 bits (per-query counts are 32-bit; a million
/// brute-force queries on a large mesh overflow that).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct WorkTotals {
    /// Queries summed.
    pub queries: u64,
    /// Nodes visited.
    pub nodes_visited: u64,
    /// Boxes tested.
    pub boxes_tested: u64,
    /// Primitives tested.
    pub prims_tested: u64,
    /// Cells walked.
    pub cells_walked: u64,
    /// Repeated tests skipped.
    pub duplicates_skipped: u64,
}

impl WorkTotals {
    /// Totals of these per-query counts.
    pub fn of<'a>(stats: impl IntoIterator<Item = &'a QueryStats>) -> Self {
        let mut t = Self::default();
        for s in stats {
            t.queries += 1;
            t.nodes_visited += s.nodes_visited as u64;
            t.boxes_tested += s.boxes_tested as u64;
            t.prims_tested += s.prims_tested as u64;
            t.cells_walked += s.cells_walked as u64;
            t.duplicates_skipped += s.duplicates_skipped as u64;
        }
        t
    }

    /// `total / queries` (0 for no queries).
    pub fn mean(&self, total: u64) -> f64 {
        if self.queries == 0 { 0.0 } else { total as f64 / self.queries as f64 }
    }
}

/// Where a traversal reports its work. Implemented by [`QueryStats`] and by [`NoCount`], whose
/// empty inline methods compile away, so a query with counters off pays nothing for them.
pub trait Counter {
    /// A node was visited.
    fn node(&mut self);
    /// `n` boxes were tested.
    fn boxes(&mut self, n: u32);
    /// A primitive was tested.
    fn prim(&mut self);
    /// A grid cell was walked.
    fn cell(&mut self);
    /// A repeated primitive test was skipped.
    fn duplicate(&mut self);

    /// Node `index` was visited: [`Self::node`], with the node for a [`Recorder`].
    #[inline(always)]
    fn visit(&mut self, index: u32) {
        let _ = index;
        self.node();
    }
    /// Node `index` was culled: its box was missed, or it was entered beyond the best hit.
    #[inline(always)]
    fn cull(&mut self, index: u32) {
        let _ = index;
    }
    /// The structure's primitive `slot` was tested: [`Self::prim`], with the primitive.
    #[inline(always)]
    fn prim_at(&mut self, slot: u32) {
        let _ = slot;
        self.prim();
    }
    /// Grid cell `cell` was walked: [`Self::cell`], with the cell.
    #[inline(always)]
    fn cell_at(&mut self, cell: [u32; 3]) {
        let _ = cell;
        self.cell();
    }
}

/// One step of a recorded query, in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// A node (BVH, k-d tree, octree) was visited.
    Visit(u32),
    /// A node was culled (box missed, or entered beyond the best hit).
    Cull(u32),
    /// A primitive was tested: its slot in the structure's own primitive array.
    Prim(u32),
    /// A grid cell was walked.
    Cell([u32; 3]),
}

/// A counter that also records every step, for showing what one query did (the viewer's ray
/// inspector). Its counts equal those of [`QueryStats`] for the same query.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recorder {
    /// The counts.
    pub stats: QueryStats,
    /// The steps, in order.
    pub steps: Vec<Step>,
}

impl Counter for Recorder {
    fn node(&mut self) {
        self.stats.node();
    }
    fn boxes(&mut self, n: u32) {
        self.stats.boxes(n);
    }
    fn prim(&mut self) {
        self.stats.prim();
    }
    fn cell(&mut self) {
        self.stats.cell();
    }
    fn duplicate(&mut self) {
        self.stats.duplicate();
    }
    fn visit(&mut self, index: u32) {
        self.stats.node();
        self.steps.push(Step::Visit(index));
    }
    fn cull(&mut self, index: u32) {
        self.steps.push(Step::Cull(index));
    }
    fn prim_at(&mut self, slot: u32) {
        self.stats.prim();
        self.steps.push(Step::Prim(slot));
    }
    fn cell_at(&mut self, cell: [u32; 3]) {
        self.stats.cell();
        self.steps.push(Step::Cell(cell));
    }
}

/// The counter that counts nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoCount;

impl Counter for NoCount {
    #[inline(always)]
    fn node(&mut self) {}
    #[inline(always)]
    fn boxes(&mut self, _: u32) {}
    #[inline(always)]
    fn prim(&mut self) {}
    #[inline(always)]
    fn cell(&mut self) {}
    #[inline(always)]
    fn duplicate(&mut self) {}
}

impl Counter for QueryStats {
    #[inline(always)]
    fn node(&mut self) {
        self.nodes_visited += 1;
    }
    #[inline(always)]
    fn boxes(&mut self, n: u32) {
        self.boxes_tested += n;
    }
    #[inline(always)]
    fn prim(&mut self) {
        self.prims_tested += 1;
    }
    #[inline(always)]
    fn cell(&mut self) {
        self.cells_walked += 1;
    }
    #[inline(always)]
    fn duplicate(&mut self) {
        self.duplicates_skipped += 1;
    }
}

/// What a structure implements: the three queries, generic over the counter so that the counted
/// and uncounted versions are the same code. [`Accel`] is derived from it for every structure.
pub trait Traversal: Send + Sync {
    /// Short name as used by `--accel` (`bvh-sah`, `brute`, …).
    fn label(&self) -> &str;
    /// Nearest hit in `[ray.t_min, ray.t_max]`; with `ANY`, the first hit found (early exit).
    /// One loop serves both queries, so they cannot drift apart.
    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, counter: &mut C) -> Option<Hit>;
    /// Closest point of the mesh to `p`; `None` only for an empty structure.
    fn closest_point_with<C: Counter>(&self, p: Vec3, counter: &mut C) -> Option<PointHit>;
    /// Statistics of the built structure.
    fn structure_stats(&self) -> AccelStats;
}

/// The query interface of every acceleration structure, usable as `dyn Accel`.
///
/// Batch methods run in parallel on rayon's pool (use a local pool to pick the thread count).
pub trait Accel: Send + Sync {
    /// Short name as used by `--accel`.
    fn name(&self) -> &str;
    /// Statistics of the built structure.
    fn stats(&self) -> AccelStats;
    /// Nearest hit in `[ray.t_min, ray.t_max]`.
    fn closest_hit(&self, ray: &Ray) -> Option<Hit>;
    /// [`Self::closest_hit`], adding its work to `stats`.
    fn closest_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit>;
    /// Some hit in `[ray.t_min, ray.t_max]` (early exit).
    fn any_hit(&self, ray: &Ray) -> Option<Hit>;
    /// [`Self::any_hit`], adding its work to `stats`.
    fn any_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit>;
    /// [`Self::closest_hit`], recording every step into `rec`.
    fn closest_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit>;
    /// Closest point of the mesh to `p`.
    fn closest_point(&self, p: Vec3) -> Option<PointHit>;
    /// [`Self::closest_point`], adding its work to `stats`.
    fn closest_point_counted(&self, p: Vec3, stats: &mut QueryStats) -> Option<PointHit>;

    /// [`Self::closest_hit`] for every ray, in parallel.
    fn closest_hits(&self, rays: &[Ray]) -> Vec<Option<Hit>> {
        rays.par_iter().with_min_len(64).map(|r| self.closest_hit(r)).collect()
    }
    /// [`Self::any_hit`] for every ray, in parallel.
    fn any_hits(&self, rays: &[Ray]) -> Vec<Option<Hit>> {
        rays.par_iter().with_min_len(64).map(|r| self.any_hit(r)).collect()
    }
    /// [`Self::closest_point`] for every point, in parallel.
    fn closest_points(&self, points: &[Vec3]) -> Vec<Option<PointHit>> {
        points.par_iter().with_min_len(64).map(|&p| self.closest_point(p)).collect()
    }
    /// [`Self::closest_hit_counted`] for every ray, in parallel, with each ray's own counts.
    fn closest_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        rays.par_iter()
            .with_min_len(64)
            .map(|r| {
                let mut s = QueryStats::default();
                (self.closest_hit_counted(r, &mut s), s)
            })
            .collect()
    }
    /// [`Self::any_hit_counted`] for every ray, in parallel, with each ray's own counts.
    fn any_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        rays.par_iter()
            .with_min_len(64)
            .map(|r| {
                let mut s = QueryStats::default();
                (self.any_hit_counted(r, &mut s), s)
            })
            .collect()
    }
    /// [`Self::closest_point_counted`] for every point, in parallel, with each point's counts.
    fn closest_points_counted(&self, points: &[Vec3]) -> Vec<(Option<PointHit>, QueryStats)> {
        points
            .par_iter()
            .with_min_len(64)
            .map(|&p| {
                let mut s = QueryStats::default();
                (self.closest_point_counted(p, &mut s), s)
            })
            .collect()
    }
}

impl<T: Traversal> Accel for T {
    fn name(&self) -> &str {
        self.label()
    }
    fn stats(&self) -> AccelStats {
        self.structure_stats()
    }
    fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        self.ray_query::<_, false>(ray, &mut NoCount)
    }
    fn closest_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit> {
        self.ray_query::<_, false>(ray, stats)
    }
    fn closest_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit> {
        self.ray_query::<_, false>(ray, rec)
    }
    fn any_hit(&self, ray: &Ray) -> Option<Hit> {
        self.ray_query::<_, true>(ray, &mut NoCount)
    }
    fn any_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit> {
        self.ray_query::<_, true>(ray, stats)
    }
    fn closest_point(&self, p: Vec3) -> Option<PointHit> {
        self.closest_point_with(p, &mut NoCount)
    }
    fn closest_point_counted(&self, p: Vec3, stats: &mut QueryStats) -> Option<PointHit> {
        self.closest_point_with(p, stats)
    }
}
