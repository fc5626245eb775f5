//! The one query interface every structure answers.

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::counter::{Counter, NoCount, QueryStats};
use super::{AccelStats, Recorder};
use crate::geometry::Ray;

/// The nearest (or, for any-hit queries, some) intersection of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Distance along the ray, in units of the direction's length.
    pub t: f32,
    /// Index of the primitive in the mesh's triangle list as loaded (see `docs/workloads.md`).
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
    /// [`Self::ray_query`], uncounted, of every ray of a batch into `out` (same length). A
    /// structure overrides it where a batch can share what each ray's call would redo (a CPU
    /// feature check, the call itself and its prologue).
    fn ray_batch<const ANY: bool>(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        ray_by_ray::<_, ANY>(self, rays, out);
    }
}

/// [`Traversal::ray_batch`] as the default has it, one ray at a time (for overrides that keep
/// it for some of their layouts).
pub(crate) fn ray_by_ray<T: Traversal + ?Sized, const ANY: bool>(t: &T, rays: &[Ray], out: &mut [Option<Hit>]) {
    each(rays, out, |r| t.ray_query::<_, ANY>(r, &mut NoCount));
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
    /// [`Self::any_hit`], recording every step into `rec`.
    fn any_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit>;
    /// Closest point of the mesh to `p`.
    fn closest_point(&self, p: Vec3) -> Option<PointHit>;
    /// [`Self::closest_point`], adding its work to `stats`.
    fn closest_point_counted(&self, p: Vec3, stats: &mut QueryStats) -> Option<PointHit>;
    /// [`Self::closest_point`], recording every step into `rec`.
    fn closest_point_recorded(&self, p: Vec3, rec: &mut Recorder) -> Option<PointHit>;

    /// [`Self::closest_hit`] for every ray, in parallel.
    fn closest_hits(&self, rays: &[Ray]) -> Vec<Option<Hit>> {
        let mut out = vec![None; rays.len()];
        self.closest_hits_into(rays, &mut out);
        out
    }
    /// [`Self::any_hit`] for every ray, in parallel.
    fn any_hits(&self, rays: &[Ray]) -> Vec<Option<Hit>> {
        let mut out = vec![None; rays.len()];
        self.any_hits_into(rays, &mut out);
        out
    }
    /// [`Self::closest_hits`] into `out` (one answer per ray; panics on another length): for
    /// callers that trace batch after batch, without a fresh allocation (and its page faults)
    /// each time.
    fn closest_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        par_answers(rays, out, &|rays, out| each(rays, out, |r| self.closest_hit(r)));
    }
    /// [`Self::any_hits`] into `out`, as [`Self::closest_hits_into`].
    fn any_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        par_answers(rays, out, &|rays, out| each(rays, out, |r| self.any_hit(r)));
    }
    /// [`Self::closest_point`] for every point, in parallel.
    fn closest_points(&self, points: &[Vec3]) -> Vec<Option<PointHit>> {
        let mut out = vec![None; points.len()];
        par_answers(points, &mut out, &|ps, out| each(ps, out, |p| self.closest_point(*p)));
        out
    }
    /// [`Self::closest_hit_counted`] for every ray, in parallel, with each ray's own counts.
    fn closest_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        let mut out = vec![(None, QueryStats::default()); rays.len()];
        par_answers(rays, &mut out, &|rays, out| each(rays, out, |r| counted(|s| self.closest_hit_counted(r, s))));
        out
    }
    /// [`Self::any_hit_counted`] for every ray, in parallel, with each ray's own counts.
    fn any_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        let mut out = vec![(None, QueryStats::default()); rays.len()];
        par_answers(rays, &mut out, &|rays, out| each(rays, out, |r| counted(|s| self.any_hit_counted(r, s))));
        out
    }
    /// [`Self::closest_point_counted`] for every point, in parallel, with each point's counts.
    fn closest_points_counted(&self, points: &[Vec3]) -> Vec<(Option<PointHit>, QueryStats)> {
        let mut out = vec![(None, QueryStats::default()); points.len()];
        par_answers(points, &mut out, &|ps, out| each(ps, out, |p| counted(|s| self.closest_point_counted(*p, s))));
        out
    }
}

/// Inputs a batch task answers at a time (rayon splits the batch into such chunks as it goes).
const BATCH_CHUNK: usize = 64;

/// `answer` of every input chunk into the matching chunk of `out`, chunks in parallel. The
/// structure hides behind `answer`, so rayon's plumbing is compiled once per input and answer
/// type instead of once per structure, primitive type and batch method (some 140 copies, over a
/// megabyte of machine code and seconds of every cold build); one indirect call per 64 inputs.
fn par_answers<I: Sync, O: Send>(inputs: &[I], out: &mut [O], answer: &(dyn Fn(&[I], &mut [O]) + Sync)) {
    assert_eq!(inputs.len(), out.len(), "one answer per input");
    inputs.par_chunks(BATCH_CHUNK).zip(out.par_chunks_mut(BATCH_CHUNK)).for_each(|(i, o)| answer(i, o));
}

/// `query` of each input into the matching answer.
#[inline(always)]
fn each<I, O>(inputs: &[I], out: &mut [O], query: impl Fn(&I) -> O) {
    for (i, o) in inputs.iter().zip(out) {
        *o = query(i);
    }
}

/// `query` with fresh counts, and the counts it made.
#[inline(always)]
fn counted<R>(query: impl FnOnce(&mut QueryStats) -> R) -> (R, QueryStats) {
    let mut s = QueryStats::default();
    (query(&mut s), s)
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
    fn any_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit> {
        self.ray_query::<_, true>(ray, rec)
    }
    fn closest_point(&self, p: Vec3) -> Option<PointHit> {
        self.closest_point_with(p, &mut NoCount)
    }
    fn closest_point_counted(&self, p: Vec3, stats: &mut QueryStats) -> Option<PointHit> {
        self.closest_point_with(p, stats)
    }
    fn closest_point_recorded(&self, p: Vec3, rec: &mut Recorder) -> Option<PointHit> {
        self.closest_point_with(p, rec)
    }
    fn closest_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        par_answers(rays, out, &|rays, out| self.ray_batch::<false>(rays, out));
    }
    fn any_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        par_answers(rays, out, &|rays, out| self.ray_batch::<true>(rays, out));
    }
}
