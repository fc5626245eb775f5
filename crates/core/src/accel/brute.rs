//! The reference: every query tests every primitive. Tests compare all structures against it.

use glam::Vec3;

use super::{AccelStats, Counter, Hit, PointHit, Stop, Traversal};
use crate::Primitive;
use crate::geometry::{self, Ray};

/// Brute force over a list of primitives.
#[derive(Clone, Debug)]
pub struct BruteForce<P> {
    prims: Vec<P>,
    ids: Vec<u32>,
}

impl<P: Primitive> BruteForce<P> {
    /// Hold `prims`, reported with the ids `ids` (same length).
    pub fn new(prims: Vec<P>, ids: Vec<u32>) -> Self {
        assert_eq!(prims.len(), ids.len(), "one id per primitive");
        Self { prims, ids }
    }
}

impl<P: Primitive> Traversal for BruteForce<P> {
    fn label(&self) -> &str {
        "brute"
    }

    fn ray_query<C: Counter, const ANY: bool>(&self, ray: &Ray, c: &mut C) -> Option<Hit> {
        if !ray.is_valid() {
            return None;
        }
        let data = P::prepare(ray);
        let mut best: Option<Hit> = None;
        let mut t_max = ray.t_max;
        for (slot, (p, &id)) in self.prims.iter().zip(&self.ids).enumerate() {
            let hit = p.intersect(&data, ray, t_max);
            c.prim(slot as u32, hit.map(|h| h.0));
            if let Some((t, uv)) = hit {
                // Ties keep the first primitive found in list order.
                if best.is_none_or(|b| t < b.t) {
                    best = Some(Hit { t, prim: id, uv });
                    t_max = t;
                }
                if ANY {
                    c.stop(Stop::AnyHit);
                    return best;
                }
            }
        }
        c.stop(Stop::Exhausted);
        best
    }

    fn closest_point_with<C: Counter>(&self, q: Vec3, c: &mut C) -> Option<PointHit> {
        let mut best: Option<(f32, PointHit)> = None;
        for (slot, (p, &id)) in self.prims.iter().zip(&self.ids).enumerate() {
            let point = p.closest_point(q);
            let d2 = geometry::distance_squared(point, q);
            c.prim_distance(slot as u32, d2);
            if best.is_none_or(|(b2, _)| d2 < b2) {
                best = Some((d2, PointHit { point, distance: geometry::distance(point, q), prim: id }));
            }
        }
        c.stop(Stop::Exhausted);
        best.map(|b| b.1)
    }

    fn structure_stats(&self) -> AccelStats {
        AccelStats {
            accel: "brute".into(),
            primitives: self.prims.len(),
            nodes: 1,
            leaves: 1,
            primitive_references: self.prims.len(),
            memory_bytes: self.prims.len() * (size_of::<P>() + 4),
            ..Default::default()
        }
    }
}
