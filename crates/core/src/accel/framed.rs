//! A structure built in a [`UnitFrame`]: queries enter the frame and answers leave it, so that the
//! mesh's unit (1e-30 or 1e30) changes nothing but the exponent of the results.

use glam::Vec3;
use rayon::prelude::*;

use super::{Accel, AccelStats, Hit, PointHit, QueryStats, Recorder};
use crate::geometry::{Ray, UnitFrame};

/// Frames beyond this exponent are reported in the stats' notes.
const NOTEWORTHY: i32 = 24;

/// `inner`, built over primitives in `frame`, answering queries in world units.
///
/// Counts are unit-free and pass through unchanged; a [`Recorder`]'s distances stay in the
/// frame's units (the viewer's inspectors hold structures in world units and never see this).
pub struct Framed {
    inner: Box<dyn Accel>,
    frame: UnitFrame,
}

impl Framed {
    /// `inner` answering in world units; it must have been built over primitives in `frame`.
    pub fn new(inner: Box<dyn Accel>, frame: UnitFrame) -> Self {
        Self { inner, frame }
    }

    fn ray(&self, ray: &Ray, query: impl FnOnce(&Ray) -> Option<Hit>) -> Option<Hit> {
        let (local, k) = self.frame.ray_in(ray);
        query(&local).map(|h| Hit { t: UnitFrame::t_out(h.t, k), ..h })
    }

    fn point(&self, p: Vec3, query: impl FnOnce(Vec3) -> Option<PointHit>) -> Option<PointHit> {
        query(self.frame.point_in(p)).map(|h| PointHit {
            point: self.frame.point_out(h.point),
            distance: self.frame.length_out(h.distance),
            prim: h.prim,
        })
    }
}

impl Accel for Framed {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn stats(&self) -> AccelStats {
        let mut s = self.inner.stats();
        // Worth saying only where f32 would have failed without it (see `UnitFrame`).
        if self.frame.exponent.abs() > NOTEWORTHY {
            s.notes.push(format!(
                "the mesh's coordinates reach 2^{}: built and traced scaled by 2^{} (exact), so that \
                 products of coordinates neither overflow nor underflow f32",
                -self.frame.exponent, self.frame.exponent
            ));
        }
        s
    }
    fn closest_hit(&self, ray: &Ray) -> Option<Hit> {
        self.ray(ray, |r| self.inner.closest_hit(r))
    }
    fn closest_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit> {
        self.ray(ray, |r| self.inner.closest_hit_counted(r, stats))
    }
    fn any_hit(&self, ray: &Ray) -> Option<Hit> {
        self.ray(ray, |r| self.inner.any_hit(r))
    }
    fn any_hit_counted(&self, ray: &Ray, stats: &mut QueryStats) -> Option<Hit> {
        self.ray(ray, |r| self.inner.any_hit_counted(r, stats))
    }
    fn closest_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit> {
        self.ray(ray, |r| self.inner.closest_hit_recorded(r, rec))
    }
    fn any_hit_recorded(&self, ray: &Ray, rec: &mut Recorder) -> Option<Hit> {
        self.ray(ray, |r| self.inner.any_hit_recorded(r, rec))
    }
    fn closest_point(&self, p: Vec3) -> Option<PointHit> {
        self.point(p, |q| self.inner.closest_point(q))
    }
    fn closest_point_counted(&self, p: Vec3, stats: &mut QueryStats) -> Option<PointHit> {
        self.point(p, |q| self.inner.closest_point_counted(q, stats))
    }
    fn closest_point_recorded(&self, p: Vec3, rec: &mut Recorder) -> Option<PointHit> {
        self.point(p, |q| self.inner.closest_point_recorded(q, rec))
    }

    // Batches go to the inner structure's batch methods (its parallel loop, statically
    // dispatched per ray), the rays entering the frame a chunk at a time.
    fn closest_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        self.rays_into(rays, out, |local, out| self.inner.closest_hits_into(local, out));
    }
    fn any_hits_into(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        self.rays_into(rays, out, |local, out| self.inner.any_hits_into(local, out));
    }
    fn closest_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        self.rays(rays, |local| self.inner.closest_hits_counted(local))
    }
    fn any_hits_counted(&self, rays: &[Ray]) -> Vec<(Option<Hit>, QueryStats)> {
        self.rays(rays, |local| self.inner.any_hits_counted(local))
    }
}

/// A batch answer's hit, for [`Framed::rays`].
trait HasHit {
    fn hit_mut(&mut self) -> &mut Option<Hit>;
}

impl HasHit for Option<Hit> {
    fn hit_mut(&mut self) -> &mut Option<Hit> {
        self
    }
}

impl HasHit for (Option<Hit>, QueryStats) {
    fn hit_mut(&mut self) -> &mut Option<Hit> {
        &mut self.0
    }
}

/// Rays entering the frame at a time in [`Framed::rays_into`]: a copy that stays in cache,
/// instead of a second copy of the whole batch (40 bytes a ray).
const CHUNK: usize = 1024;

impl Framed {
    /// `batch` over `rays` a chunk at a time (chunks in parallel), each entering the frame
    /// just before, its hits' distances leaving it just after.
    fn rays_into(&self, rays: &[Ray], out: &mut [Option<Hit>], batch: impl Fn(&[Ray], &mut [Option<Hit>]) + Sync) {
        assert_eq!(rays.len(), out.len(), "one answer per ray");
        rays.par_chunks(CHUNK).zip(out.par_chunks_mut(CHUNK)).for_each(|(rays, out)| {
            let (local, to_t) = self.enter(rays);
            batch(&local, out);
            leave(out, to_t);
        });
    }

    fn rays<R: HasHit>(&self, rays: &[Ray], batch: impl FnOnce(&[Ray]) -> Vec<R>) -> Vec<R> {
        let (local, to_t) = self.enter(rays);
        let mut out = batch(&local);
        leave(&mut out, to_t);
        out
    }

    /// `rays` in the frame, and for each the exponent that takes its distances back out.
    fn enter(&self, rays: &[Ray]) -> (Vec<Ray>, Vec<i32>) {
        rays.iter().map(|r| self.frame.ray_in(r)).unzip()
    }
}

/// The hits of `answers` back in world units (`to_t` from [`Framed::enter`]).
fn leave<R: HasHit>(answers: &mut [R], to_t: Vec<i32>) {
    for (answer, k) in answers.iter_mut().zip(to_t) {
        if let Some(h) = answer.hit_mut() {
            h.t = UnitFrame::t_out(h.t, k);
        }
    }
}
