//! The Möller–Trumbore test (Möller & Trumbore, JGT 1997) on four triangles at once: every step
//! of [`Triangle::intersect`] on four lanes with the same operations in the same order (edges
//! from the vertices, no fused multiply-add), so each lane answers as the scalar test does, bit
//! for bit. The wide BVH layouts test leaves this way when the textbook test is chosen, as
//! they do with [`Watertight4`] for the default one; both keep the vertices alike.

use glam::Vec4;

use super::watertight4::{Hits4, Watertight4, in_range};
use super::{Ray, Splat8, Triangle};

/// Up to four triangles for the Möller–Trumbore test: their vertices lane by lane, as
/// [`Watertight4`] holds them (closest points use them too). Unused lanes are NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mt4(pub Watertight4);

/// Per-ray constants of the four- and eight-lane tests: origin, direction and `t_min`, each in
/// eight equal lanes ([`Splat8`]).
#[derive(Clone, Copy, Debug)]
pub struct Mt4Ray {
    pub(super) origin: [Splat8; 3],
    pub(super) direction: [Splat8; 3],
    pub(super) t_min: Splat8,
}

impl Mt4Ray {
    /// The constants for `ray`.
    pub fn new(ray: &Ray) -> Self {
        let (o, d) = (ray.origin, ray.direction);
        Self {
            origin: [Splat8::new(o.x), Splat8::new(o.y), Splat8::new(o.z)],
            direction: [Splat8::new(d.x), Splat8::new(d.y), Splat8::new(d.z)],
            t_min: Splat8::new(ray.t_min),
        }
    }
}

impl Mt4 {
    /// Pack up to four triangles (lane `k` is `tris[k]`).
    pub fn new(tris: &[Triangle]) -> Self {
        Self(Watertight4::new(tris))
    }

    /// The four lanes against the ray `r` was made for, hits kept in `[ray.t_min, t_max]`.
    #[inline(always)]
    pub fn intersect(&self, r: &Mt4Ray, t_max: f32) -> Hits4 {
        let v = &self.0.v;
        let at = |vertex: usize, axis: usize| Vec4::from_array(v[vertex][axis]);
        let (v0x, v0y, v0z) = (at(0, 0), at(0, 1), at(0, 2));
        let (e1x, e1y, e1z) = (at(1, 0) - v0x, at(1, 1) - v0y, at(1, 2) - v0z);
        let (e2x, e2y, e2z) = (at(2, 0) - v0x, at(2, 1) - v0y, at(2, 2) - v0z);
        let [dx, dy, dz] = r.direction.each_ref().map(Splat8::v4);
        let [ox, oy, oz] = r.origin.each_ref().map(Splat8::v4);
        // p = d × e2, det = e1 · p (glam's cross and dot, term by term).
        let (px, py, pz) = (dy * e2z - e2y * dz, dz * e2x - e2z * dx, dx * e2y - e2x * dy);
        let det = e1x * px + e1y * py + e1z * pz;
        let inv_det = Vec4::ONE / det;
        let (sx, sy, sz) = (ox - v0x, oy - v0y, oz - v0z);
        let u = (sx * px + sy * py + sz * pz) * inv_det;
        // q = s × e1.
        let (qx, qy, qz) = (sy * e1z - e1y * sz, sz * e1x - e1z * sx, sx * e1y - e1x * sy);
        let w = (dx * qx + dy * qy + dz * qz) * inv_det;
        let t = (e2x * qx + e2y * qy + e2z * qz) * inv_det;
        let zero = Vec4::ZERO;
        // As the scalar test's early outs: `det == 0`, `u` outside [0, 1], `v < 0 || u + v > 1`
        // (a NaN `v` passes that one there too).
        let inside = det.cmpne(zero) & u.cmpge(zero) & u.cmple(Vec4::ONE) & !(w.cmplt(zero) | (u + w).cmpgt(Vec4::ONE));
        let in_range = in_range(t, r.t_min.v4(), t_max);
        Hits4 { mask: (inside & in_range).bitmask(), t: t.to_array(), u: u.to_array(), v: w.to_array() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::watertight4::tests::lanes_match_scalar;

    /// Every lane answers as the scalar test does, bit for bit, on the watertight test's hard
    /// cases (shared edges, zero-area and NaN triangles, rays along the axes with ±0.0).
    #[test]
    fn each_lane_is_the_scalar_test() {
        lanes_match_scalar(
            |group, ray, t_max| Mt4::new(group).intersect(&Mt4Ray::new(ray), t_max),
            |tri, ray, t_max| tri.intersect(ray, t_max),
        );
    }
}
