//! The running best answer of a query over lists of primitive indices (the leaves and cells of
//! the space partitions), with mailboxing: one primitive sits in many cells, so a query
//! remembers what it has tested (Amanatides & Woo 1987) in a small direct-mapped cache, which
//! keeps queries thread-safe and allocation-free. A cache miss only costs a repeated test,
//! never a wrong answer.

use glam::{Vec2, Vec3};

use super::{Counter, Hit, PointHit};
use crate::Primitive;
use crate::geometry::{self, Ray};

/// The last primitive tested in each of 16 slots.
struct Mailbox([u32; 16]);

impl Mailbox {
    fn new() -> Self {
        Self([u32::MAX; 16])
    }

    /// True if `prim` was seen (and remembers it otherwise).
    #[inline(always)]
    fn seen(&mut self, prim: u32) -> bool {
        let slot = &mut self.0[prim as usize & 15];
        if *slot == prim {
            return true;
        }
        *slot = prim;
        false
    }
}

/// Nearest hit so far of one ray.
pub(crate) struct RayCandidates<'a, P: Primitive> {
    prims: &'a [P],
    data: P::RayData,
    mailbox: Mailbox,
    /// Distance of the best hit (the ray's `t_max` while there is none).
    pub best_t: f32,
    best: Option<(u32, Vec2)>,
}

impl<'a, P: Primitive> RayCandidates<'a, P> {
    pub fn new(prims: &'a [P], ray: &Ray) -> Self {
        Self { prims, data: P::prepare(ray), mailbox: Mailbox::new(), best_t: ray.t_max, best: None }
    }

    /// True once a hit was found.
    pub fn found(&self) -> bool {
        self.best.is_some()
    }

    /// Test the listed primitives not tested before; with `any`, stop at the first hit.
    #[inline(always)]
    pub fn test<C: Counter>(&mut self, list: &[u32], ray: &Ray, any: bool, c: &mut C) {
        for &p in list {
            if self.mailbox.seen(p) {
                c.repeat(p);
                continue;
            }
            let hit = self.prims[p as usize].intersect(&self.data, ray, self.best_t);
            c.prim(p, hit.map(|h| h.0));
            if let Some((t, uv)) = hit {
                self.best_t = t;
                self.best = Some((p, uv));
                if any {
                    return;
                }
            }
        }
    }

    /// The answer, with the primitive reported by its mesh id.
    pub fn into_hit(self, ids: &[u32]) -> Option<Hit> {
        self.best.map(|(i, uv)| Hit { t: self.best_t, prim: ids[i as usize], uv })
    }
}

/// Closest point so far to one query point.
pub(crate) struct PointCandidates<'a, P: Primitive> {
    prims: &'a [P],
    mailbox: Mailbox,
    /// Squared distance of the best point (infinite while there is none).
    pub best_d2: f32,
    best: Option<(u32, Vec3)>,
}

impl<'a, P: Primitive> PointCandidates<'a, P> {
    pub fn new(prims: &'a [P]) -> Self {
        Self { prims, mailbox: Mailbox::new(), best_d2: f32::INFINITY, best: None }
    }

    /// Measure the listed primitives not measured before.
    #[inline(always)]
    pub fn test<C: Counter>(&mut self, list: &[u32], p: Vec3, c: &mut C) {
        for &i in list {
            if self.mailbox.seen(i) {
                c.repeat(i);
                continue;
            }
            let q = self.prims[i as usize].closest_point(p);
            let d2 = geometry::distance_squared(q, p);
            c.prim_distance(i, d2);
            if d2 < self.best_d2 {
                self.best_d2 = d2;
                self.best = Some((i, q));
            }
        }
    }

    /// The answer for query point `p`, with the primitive reported by its mesh id.
    pub fn into_hit(self, ids: &[u32], p: Vec3) -> Option<PointHit> {
        self.best.map(|(i, point)| PointHit { point, distance: geometry::distance(point, p), prim: ids[i as usize] })
    }
}
