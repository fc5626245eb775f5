use glam::{DVec3, Vec2, Vec3, Vec3Swizzles};

use super::exact::cross_exact;
use super::{Aabb, Ray};

/// A triangle by its three corners. Barycentrics `(u, v)` follow the Möller–Trumbore
/// convention: the hit point is `(1 - u - v)·v0 + u·v1 + v·v2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// First corner.
    pub v0: Vec3,
    /// Second corner.
    pub v1: Vec3,
    /// Third corner.
    pub v2: Vec3,
}

impl Triangle {
    /// The triangle with these corners.
    pub fn new(v0: Vec3, v1: Vec3, v2: Vec3) -> Self {
        Self { v0, v1, v2 }
    }

    /// Bounding box of the corners (exact: no rounding).
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.v0.min(self.v1).min(self.v2), self.v0.max(self.v1).max(self.v2))
    }

    /// Mean of the corners.
    pub fn centroid(&self) -> Vec3 {
        (self.v0 + self.v1 + self.v2) / 3.0
    }

    /// Unnormalised geometric normal `(v1 - v0) × (v2 - v0)`; its length is twice the area.
    pub fn normal(&self) -> Vec3 {
        (self.v1 - self.v0).cross(self.v2 - self.v0)
    }

    /// Area, computed in f64 so that tiny and huge triangles are judged alike.
    pub fn area(&self) -> f64 {
        let (a, b, c) = (self.v0.as_dvec3(), self.v1.as_dvec3(), self.v2.as_dvec3());
        0.5 * (b - a).cross(c - a).length()
    }

    /// True when every coordinate is finite and the area is not zero: the triangles a structure
    /// may hold. Loaders drop and count the others.
    pub fn is_usable(&self) -> bool {
        self.v0.is_finite() && self.v1.is_finite() && self.v2.is_finite() && self.area() > 0.0
    }

    /// Möller & Trumbore, "Fast, Minimum Storage Ray/Triangle Intersection" (JGT 1997).
    /// Two-sided; returns `(t, (u, v))` for `t ∈ [ray.t_min, t_max]`.
    #[inline(always)]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let e1 = self.v1 - self.v0;
        let e2 = self.v2 - self.v0;
        let p = ray.direction.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None; // ray parallel to the plane
        }
        let inv_det = 1.0 / det;
        let s = ray.origin - self.v0;
        let u = s.dot(p) * inv_det;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let q = s.cross(e1);
        let v = ray.direction.dot(q) * inv_det;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = e2.dot(q) * inv_det;
        // A product overflowing to infinity is no hit (huge coordinates).
        (t >= ray.t_min && t <= t_max && t.is_finite()).then_some((t, Vec2::new(u, v)))
    }

    /// Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013): no ray passes
    /// between two triangles sharing an edge, and edges and vertices are hit exactly once up to
    /// the tie rule. Slower than [`Self::intersect`]; needs the per-ray [`WatertightRay`].
    #[inline(always)]
    pub fn intersect_watertight(&self, wr: &WatertightRay, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        // The vertices relative to the origin, permuted to (kx, ky, kz): one swizzle each.
        let a = wr.permute(self.v0 - ray.origin);
        let b = wr.permute(self.v1 - ray.origin);
        let c = wr.permute(self.v2 - ray.origin);
        // Shear and scale the vertices so that the ray becomes the +z axis.
        let ax = a.x - wr.shear.x * a.z;
        let ay = a.y - wr.shear.y * a.z;
        let bx = b.x - wr.shear.x * b.z;
        let by = b.y - wr.shear.y * b.z;
        let cx = c.x - wr.shear.x * c.z;
        let cy = c.y - wr.shear.y * c.z;
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        // Edge functions that round to zero are recomputed with an exact sign (§3.3 of the
        // paper does it in f64; `cross_exact` needs only f32, so the GPU can do the same).
        if u == 0.0 || v == 0.0 || w == 0.0 {
            u = cross_exact(cx, cy, bx, by);
            v = cross_exact(ax, ay, cx, cy);
            w = cross_exact(bx, by, ax, ay);
        }
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let az = wr.shear.z * a.z;
        let bz = wr.shear.z * b.z;
        let cz = wr.shear.z * c.z;
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = 1.0 / det;
        let t = t_scaled * inv_det;
        (t >= ray.t_min && t <= t_max && t.is_finite()).then(|| (t, Vec2::new(v * inv_det, w * inv_det)))
    }

    /// The point of the triangle closest to `p`, by Voronoi regions: Ericson, *Real-Time
    /// Collision Detection* (2005), §5.1.5. Exact for degenerate (zero-area) triangles too.
    pub fn closest_point(&self, p: Vec3) -> Vec3 {
        let (a, b, c) = (self.v0, self.v1, self.v2);
        let ab = b - a;
        let ac = c - a;
        // Vertex region A.
        let ap = p - a;
        let d1 = ab.dot(ap);
        let d2 = ac.dot(ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        // Vertex region B.
        let bp = p - b;
        let d3 = ab.dot(bp);
        let d4 = ac.dot(bp);
        if d3 >= 0.0 && d4 <= d3 {
            return b;
        }
        // Edge region AB.
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return a + ab * (d1 / (d1 - d3));
        }
        // Vertex region C.
        let cp = p - c;
        let d5 = ab.dot(cp);
        let d6 = ac.dot(cp);
        if d6 >= 0.0 && d5 <= d6 {
            return c;
        }
        // Edge region AC.
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return a + ac * (d2 / (d2 - d6));
        }
        // Edge region BC.
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
            return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
        }
        // Face region.
        let denom = 1.0 / (va + vb + vc);
        a + ab * (vb * denom) + ac * (vc * denom)
    }

    /// [`Self::closest_point`] in f64 (for reference checks).
    pub fn closest_point_f64(&self, p: DVec3) -> DVec3 {
        let t = |v: Vec3| v.as_dvec3();
        let tri = [t(self.v0), t(self.v1), t(self.v2)];
        // Minimum over the face projection (if inside) and the three edges.
        let (a, b, c) = (tri[0], tri[1], tri[2]);
        let n = (b - a).cross(c - a);
        let mut best = closest_on_segment(p, a, b);
        for (s, e) in [(b, c), (c, a)] {
            let q = closest_on_segment(p, s, e);
            if q.distance_squared(p) < best.distance_squared(p) {
                best = q;
            }
        }
        if n.length_squared() > 0.0 {
            let q = p - n * ((p - a).dot(n) / n.length_squared());
            let inside = [(a, b), (b, c), (c, a)].iter().all(|&(s, e)| (e - s).cross(q - s).dot(n) >= 0.0);
            if inside && q.distance_squared(p) < best.distance_squared(p) {
                best = q;
            }
        }
        best
    }
}

fn closest_on_segment(p: DVec3, a: DVec3, b: DVec3) -> DVec3 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return a;
    }
    a + ab * ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
}

/// Per-ray constants of the watertight test: the axis permutation that makes the largest
/// direction component z (keeping the winding), and the shear that maps the ray onto +z.
#[derive(Clone, Copy, Debug)]
pub struct WatertightRay {
    axes: [usize; 3],
    shear: Vec3,
}

impl WatertightRay {
    /// Precompute the permutation and shear for `ray`.
    pub fn new(ray: &Ray) -> Self {
        let (axes, shear) = watertight_frame(ray.direction);
        Self { axes, shear }
    }

    /// `(v[kx], v[ky], v[kz])`. The permutation is one of six, the same for every triangle
    /// of the ray, so the branch is predicted and each case is a single swizzle (indexing the
    /// components one by one cost more than a tenth of a traversal).
    #[inline(always)]
    fn permute(&self, v: Vec3) -> Vec3 {
        match self.axes {
            [1, 2, 0] => v.yzx(),
            [2, 1, 0] => v.zyx(),
            [2, 0, 1] => v.zxy(),
            [0, 2, 1] => v.xzy(),
            [0, 1, 2] => v,
            [1, 0, 2] => v.yxz(),
            [kx, ky, kz] => Vec3::new(v[kx], v[ky], v[kz]),
        }
    }
}

/// The watertight test's axes `[kx, ky, kz]` for direction `d` (kz its largest component,
/// kx and ky swapped when that is negative, to keep the winding) and the shear
/// `(d[kx] / d[kz], d[ky] / d[kz], 1 / d[kz])` that maps the ray onto +z.
///
/// Written as selects, not branches: for incoherent rays each branch here was a coin toss,
/// mispredicted about every other ray.
#[inline]
pub(super) fn watertight_frame(d: Vec3) -> ([usize; 3], Vec3) {
    let a = d.abs();
    // The first of equal largest components, as `Vec3::max_position` picks.
    let y_wins = a.y > a.x;
    let kz = if a.z > a.x.max(a.y) { 2 } else { y_wins as usize };
    let d = d.to_array();
    const NEXT: [usize; 3] = [1, 2, 0];
    let (kx, ky) = (NEXT[kz], NEXT[NEXT[kz]]);
    let dz = d[kz];
    let (kx, ky) = if dz < 0.0 { (ky, kx) } else { (kx, ky) };
    ([kx, ky, kz], Vec3::new(d[kx] / dz, d[ky] / dz, 1.0 / dz))
}

/// A triangle tested with the watertight algorithm. A separate type so that the structures pick
/// the test at compile time (see [`crate::Primitive`]) instead of branching per triangle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatertightTriangle(pub Triangle);

impl From<WatertightTriangle> for Triangle {
    fn from(t: WatertightTriangle) -> Self {
        t.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri() -> Triangle {
        Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)
    }

    #[test]
    fn both_tests_agree_on_a_plain_hit() {
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
        let (t, uv) = tri().intersect(&r, f32::INFINITY).unwrap();
        let (tw, uvw) = tri().intersect_watertight(&WatertightRay::new(&r), &r, f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6 && (tw - 1.0).abs() < 1e-6);
        assert!((uv - Vec2::splat(0.25)).length() < 1e-6);
        assert!((uvw - Vec2::splat(0.25)).length() < 1e-6);
    }

    #[test]
    fn misses_and_range() {
        let r = Ray::new(Vec3::new(0.75, 0.75, 1.0), -Vec3::Z);
        assert!(tri().intersect(&r, f32::INFINITY).is_none());
        let r = Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z);
        assert!(tri().intersect(&r, 0.5).is_none());
        let parallel = Ray::new(Vec3::new(-1.0, 0.25, 0.0), Vec3::X);
        assert!(tri().intersect(&parallel, f32::INFINITY).is_none());
        assert!(tri().intersect_watertight(&WatertightRay::new(&parallel), &parallel, f32::INFINITY).is_none());
    }

    #[test]
    fn watertight_hits_a_shared_edge_from_both_sides() {
        // Two triangles sharing the diagonal of the unit square; a ray exactly on the diagonal.
        let t1 = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0));
        let t2 = Triangle::new(Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0), Vec3::Y);
        for k in 1..50 {
            let s = k as f32 / 50.0;
            let r = Ray::new(Vec3::new(s, s, 1.0), Vec3::new(0.0, -0.0, -1.0));
            let wr = WatertightRay::new(&r);
            let hits = [t1, t2].iter().filter(|t| t.intersect_watertight(&wr, &r, f32::INFINITY).is_some()).count();
            assert!(hits >= 1, "ray at {s} slipped through the shared edge");
        }
    }

    #[test]
    fn closest_point_regions() {
        let t = tri();
        assert_eq!(t.closest_point(Vec3::new(-1.0, -1.0, 0.0)), Vec3::ZERO);
        assert_eq!(t.closest_point(Vec3::new(2.0, -1.0, 0.0)), Vec3::X);
        assert_eq!(t.closest_point(Vec3::new(0.5, -1.0, 3.0)), Vec3::new(0.5, 0.0, 0.0));
        assert_eq!(t.closest_point(Vec3::new(0.2, 0.3, 5.0)), Vec3::new(0.2, 0.3, 0.0));
        let q = t.closest_point(Vec3::new(1.0, 1.0, 0.0));
        assert!((q - Vec3::new(0.5, 0.5, 0.0)).length() < 1e-6);
    }

    #[test]
    fn closest_point_matches_the_f64_reference() {
        let t = Triangle::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(2.0, 0.5, -1.0), Vec3::new(-1.0, 1.5, 0.5));
        for i in 0..200 {
            let f = i as f32;
            let p = Vec3::new((f * 0.37).sin() * 3.0, (f * 0.71).cos() * 3.0, (f * 0.13).sin() * 3.0);
            let a = t.closest_point(p);
            let b = t.closest_point_f64(p.as_dvec3()).as_vec3();
            assert!((a - b).length() < 1e-4, "{p:?}: {a:?} vs {b:?}");
        }
    }

    #[test]
    fn usability() {
        assert!(tri().is_usable());
        assert!(!Triangle::new(Vec3::ZERO, Vec3::X, 2.0 * Vec3::X).is_usable());
        assert!(!Triangle::new(Vec3::ZERO, Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)).is_usable());
        let tiny = Triangle::new(Vec3::ZERO, Vec3::X * 1e-20, Vec3::Y * 1e-20);
        assert!(tiny.is_usable(), "area computed in f64 does not underflow");
    }
}
