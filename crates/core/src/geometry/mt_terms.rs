//! The Möller–Trumbore test written out term by term, for teaching: every intermediate value
//! of [`Triangle::intersect`] and the test that decided, computed with the same arithmetic in the
//! same order (a test checks the two agree to the bit).

use glam::Vec3;

use super::{Ray, Triangle};

/// Why a Möller–Trumbore test ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MtVerdict {
    /// `det = 0`: the ray is parallel to the triangle's plane.
    Parallel,
    /// `u` outside `[0, 1]`: the ray passes beside the edge opposite `v1`.
    OutsideU,
    /// `v < 0` or `u + v > 1`: outside one of the other two edges.
    OutsideV,
    /// Inside the triangle, but `t` is outside the ray's `[t_min, t_max]` (or not finite).
    OutOfRange,
    /// A hit at `t`.
    Hit,
}

/// The terms of one Möller–Trumbore test (Möller & Trumbore, JGT 1997): the edges, the
/// determinant, the barycentric coordinates and t. Terms after the deciding test are NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MtTerms {
    /// `e1 = v1 - v0`.
    pub e1: Vec3,
    /// `e2 = v2 - v0`.
    pub e2: Vec3,
    /// `p = d × e2`.
    pub p: Vec3,
    /// `det = e1 · p`: zero when the ray is parallel to the plane; its sign tells the side.
    pub det: f32,
    /// `u = (o - v0) · p / det`: the weight of `v1`.
    pub u: f32,
    /// `v = d · ((o - v0) × e1) / det`: the weight of `v2`.
    pub v: f32,
    /// `t = e2 · ((o - v0) × e1) / det`.
    pub t: f32,
    /// What decided.
    pub verdict: MtVerdict,
}

impl MtTerms {
    /// The test of `ray` against `tri` up to `t_max`.
    pub fn of(tri: &Triangle, ray: &Ray, t_max: f32) -> Self {
        let e1 = tri.v1 - tri.v0;
        let e2 = tri.v2 - tri.v0;
        let p = ray.direction.cross(e2);
        let det = e1.dot(p);
        let mut terms = Self { e1, e2, p, det, u: f32::NAN, v: f32::NAN, t: f32::NAN, verdict: MtVerdict::Parallel };
        if det == 0.0 {
            return terms;
        }
        let inv_det = 1.0 / det;
        let s = ray.origin - tri.v0;
        terms.u = s.dot(p) * inv_det;
        if !(0.0..=1.0).contains(&terms.u) {
            terms.verdict = MtVerdict::OutsideU;
            return terms;
        }
        let q = s.cross(e1);
        terms.v = ray.direction.dot(q) * inv_det;
        if terms.v < 0.0 || terms.u + terms.v > 1.0 {
            terms.verdict = MtVerdict::OutsideV;
            return terms;
        }
        terms.t = e2.dot(q) * inv_det;
        let t = terms.t;
        terms.verdict =
            if t >= ray.t_min && t <= t_max && t.is_finite() { MtVerdict::Hit } else { MtVerdict::OutOfRange };
        terms
    }

    /// `w = 1 - u - v`: the weight of `v0`.
    pub fn w(&self) -> f32 {
        1.0 - self.u - self.v
    }

    /// The verdict in words.
    pub fn explain(&self) -> &'static str {
        match self.verdict {
            MtVerdict::Parallel => "det = 0: the ray is parallel to the triangle's plane",
            MtVerdict::OutsideU => "u outside [0, 1]: the ray passes outside the edge opposite v1",
            MtVerdict::OutsideV => "v < 0 or u + v > 1: the ray passes outside an edge",
            MtVerdict::OutOfRange => "inside the edges, but t lies outside the ray's [t_min, t_max]",
            MtVerdict::Hit => "u, v ≥ 0 and u + v ≤ 1: a hit at t",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::scenes;
    use crate::workload;

    #[test]
    fn the_terms_decide_as_the_test_does_to_the_bit() {
        let mesh = scenes::soup(200, 0.4, 5);
        let (tris, _) = mesh.triangles();
        let rays = workload::random_rays(&mesh.vertex_bounds(), 200, 6);
        let mut hits = 0;
        for ray in &rays {
            for tri in &tris {
                let terms = MtTerms::of(tri, ray, ray.t_max);
                let hit = tri.intersect(ray, ray.t_max);
                assert_eq!(terms.verdict == MtVerdict::Hit, hit.is_some());
                if let Some((t, uv)) = hit {
                    hits += 1;
                    assert_eq!((terms.t, terms.u, terms.v), (t, uv.x, uv.y));
                }
            }
        }
        assert!(hits > 50, "{hits} hits");
    }
}
