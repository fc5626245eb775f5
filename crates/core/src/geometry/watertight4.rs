//! The watertight test (Woop, Benthin & Wald, JCGT 2013) on four triangles at once: the
//! vertices stored lane by lane, every step of [`Triangle::intersect_watertight`] done on four
//! lanes with the same operations in the same order, so each lane's answer is that of the
//! scalar test bit for bit. Edge functions that round to zero (rare) are recomputed lane by
//! lane with [`cross_exact`], as the scalar test does. The wide BVH layouts test their leaves
//! this way (one test per four triangles instead of four).
//!
//! glam's `Vec4` is SSE2 on x86-64 and NEON on AArch64 (scalar elsewhere), all IEEE-exact, so
//! no run-time dispatch is needed.

use glam::{BVec4A, Vec4};

use super::{Ray, Splat8, Triangle, cross_exact};

/// How many triangles one [`Watertight4`] holds.
pub const LANES: usize = 4;

/// Up to four triangles, coordinate by coordinate: `v[vertex][axis][lane]`. Unused lanes hold
/// NaN vertices, which no ray hits.
#[repr(C, align(16))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Watertight4 {
    pub(super) v: [[[f32; LANES]; 3]; 3],
}

/// Per-ray constants of the four- and eight-lane tests: the axis permutation, and the permuted
/// origin, the shear and `t_min`, each in eight equal lanes ([`Splat8`]).
#[derive(Clone, Copy, Debug)]
pub struct Watertight4Ray {
    pub(super) axes: [Axis; 3],
    pub(super) origin: [Splat8; 3],
    pub(super) shear: [Splat8; 3],
    pub(super) t_min: Splat8,
}

impl Watertight4Ray {
    /// The constants for `ray` (the same permutation and shear as [`super::WatertightRay`]).
    pub fn new(ray: &Ray) -> Self {
        let (axes, shear) = super::triangle::watertight_frame(ray.direction);
        let shear = shear.to_array().map(Splat8::new);
        let o = ray.origin.to_array();
        let origin = axes.map(|k| Splat8::new(o[k]));
        Self { axes: axes.map(|k| [Axis::X, Axis::Y, Axis::Z][k]), origin, shear, t_min: Splat8::new(ray.t_min) }
    }
}

/// An axis as an index the compiler knows to be below 3, so that a leaf's vertex loads by the
/// ray's axes need no bounds checks.
#[derive(Clone, Copy, Debug)]
pub(super) enum Axis {
    X,
    Y,
    Z,
}

/// What a test of `L` lanes found: the lanes hit (bit `k` for lane `k`) and each lane's `t`
/// and barycentric `(u, v)` (meaningful where hit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hits<const L: usize> {
    /// Lanes hit within the ray's range.
    pub mask: u32,
    /// Distance along the ray, per lane.
    pub t: [f32; L],
    /// Barycentric weight of the second vertex, per lane.
    pub u: [f32; L],
    /// Barycentric weight of the third vertex, per lane.
    pub v: [f32; L],
}

/// What one [`Watertight4`] test found.
pub type Hits4 = Hits<LANES>;

impl<const L: usize> Hits<L> {
    /// The lane of `mask` (non-empty) that a scalar loop over the lanes in order would keep as
    /// nearest: the smallest `t`, and of equal ones the last, since each later lane at the
    /// best `t` replaces the one before.
    #[inline(always)]
    pub fn nearest(&self, mask: u32) -> usize {
        let mut pick = mask.trailing_zeros() as usize;
        for lane in pick + 1..L {
            if mask & (1 << lane) != 0 && self.t[lane] <= self.t[pick] {
                pick = lane;
            }
        }
        pick
    }
}

impl Watertight4 {
    /// Pack up to four triangles (lane `k` is `tris[k]`).
    pub fn new(tris: &[Triangle]) -> Self {
        Self::from_triangles(tris.iter().copied())
    }

    /// Pack up to four triangles, lane `k` the `k`-th.
    pub fn from_triangles(tris: impl ExactSizeIterator<Item = Triangle>) -> Self {
        assert!(tris.len() <= LANES, "at most four triangles per pack");
        let mut v = [[[f32::NAN; LANES]; 3]; 3];
        for (lane, t) in tris.enumerate() {
            for (vertex, p) in [t.v0, t.v1, t.v2].into_iter().enumerate() {
                for axis in 0..3 {
                    v[vertex][axis][lane] = p[axis];
                }
            }
        }
        Self { v }
    }

    /// Vertex `vertex` of every lane, relative to the ray origin, in the ray's permuted axes
    /// (written out: `array::map` here was left as a call in the hot loop).
    #[inline(always)]
    fn relative(&self, r: &Watertight4Ray, vertex: usize) -> [Vec4; 3] {
        let p = &self.v[vertex];
        let [kx, ky, kz] = r.axes;
        [
            Vec4::from_array(p[kx as usize]) - r.origin[0].v4(),
            Vec4::from_array(p[ky as usize]) - r.origin[1].v4(),
            Vec4::from_array(p[kz as usize]) - r.origin[2].v4(),
        ]
    }

    /// The four lanes against the ray `r` was made for, hits kept in `[ray.t_min, t_max]`.
    #[inline(always)]
    pub fn intersect(&self, r: &Watertight4Ray, t_max: f32) -> Hits4 {
        let (a, b, c) = (self.relative(r, 0), self.relative(r, 1), self.relative(r, 2));
        let shear = r.shear.each_ref().map(Splat8::v4);
        // Shear so that the ray becomes +z (x and y only; z is scaled below).
        let ax = a[0] - shear[0] * a[2];
        let ay = a[1] - shear[1] * a[2];
        let bx = b[0] - shear[0] * b[2];
        let by = b[1] - shear[1] * b[2];
        let cx = c[0] - shear[0] * c[2];
        let cy = c[1] - shear[1] * c[2];
        let mut u = cx * by - cy * bx;
        let mut v = ax * cy - ay * cx;
        let mut w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let rounded_to_zero = (u.cmpeq(zero) | v.cmpeq(zero) | w.cmpeq(zero)).bitmask();
        if rounded_to_zero != 0 {
            let edges = [ax, ay, bx, by, cx, cy].map(|x| x.to_array());
            [u, v, w] = exact_lanes(rounded_to_zero, edges, [u, v, w].map(|x| x.to_array())).map(Vec4::from_array);
        }
        let negative = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
        let positive = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
        let det = u + v + w;
        let az = shear[2] * a[2];
        let bz = shear[2] * b[2];
        let cz = shear[2] * c[2];
        let t_scaled = u * az + v * bz + w * cz;
        let inv_det = Vec4::ONE / det;
        let t = t_scaled * inv_det;
        let inside = !(negative & positive) & det.cmpne(zero);
        let in_range = in_range(t, r.t_min.v4(), t_max);
        Hits4 {
            mask: (inside & in_range).bitmask(),
            t: t.to_array(),
            u: (v * inv_det).to_array(),
            v: (w * inv_det).to_array(),
        }
    }
}

/// Lanes whose `t` lies in `[t_min, t_max]` and is finite (the scalar tests' range check).
#[inline(always)]
pub(super) fn in_range(t: Vec4, t_min: Vec4, t_max: f32) -> BVec4A {
    t.cmpge(t_min) & t.cmple(Vec4::splat(t_max)) & t.abs().cmplt(Vec4::splat(f32::INFINITY))
}

/// The edge functions of the lanes in `lanes` recomputed with an exact sign (the scalar test's
/// fallback, lane by lane).
#[cold]
#[inline(never)]
pub(super) fn exact_lanes<const L: usize>(
    lanes: u32,
    [ax, ay, bx, by, cx, cy]: [[f32; L]; 6],
    [mut u, mut v, mut w]: [[f32; L]; 3],
) -> [[f32; L]; 3] {
    for k in (0..L).filter(|k| lanes & (1 << k) != 0) {
        u[k] = cross_exact(cx[k], cy[k], bx[k], by[k]);
        v[k] = cross_exact(ax[k], ay[k], cx[k], cy[k]);
        w[k] = cross_exact(bx[k], by[k], ax[k], ay[k]);
    }
    [u, v, w]
}

#[cfg(test)]
pub(super) mod tests {
    use glam::Vec3;

    use super::*;
    use crate::geometry::WatertightRay;

    /// A small deterministic generator (xorshift), so the test needs no seed crate.
    struct Rng(u64);
    impl Rng {
        fn f(&mut self) -> f32 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
        }
        fn v(&mut self) -> Vec3 {
            Vec3::new(self.f(), self.f(), self.f())
        }
    }

    /// Random triangles and rays, plus the hard cases: a fan around the z axis (shared edges
    /// and a shared vertex, hit through them: the exact fallback), a line and a point (zero
    /// area), a triangle with a NaN corner, and rays along the axes with ±0.0 components.
    pub(in crate::geometry) fn hard_cases() -> (Vec<Triangle>, Vec<Ray>) {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut tris: Vec<Triangle> = (0..4000).map(|_| Triangle::new(rng.v(), rng.v(), rng.v())).collect();
        let ring = |k: f32| Vec3::new((k * 0.9).cos(), (k * 0.9).sin(), 0.3);
        for k in 0..7 {
            tris.push(Triangle::new(Vec3::new(0.0, 0.0, 0.3), ring(k as f32), ring(k as f32 + 1.0)));
        }
        tris.push(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0));
        tris.push(Triangle::new(Vec3::ONE, Vec3::ONE, Vec3::ONE));
        tris.push(Triangle::new(Vec3::NAN, Vec3::X, Vec3::Y));
        let mut rays: Vec<Ray> = (0..300).map(|_| Ray::new(rng.v() * 2.0, rng.v())).collect();
        for axis in 0..3 {
            for (sign, zero) in [(1.0, 0.0), (-1.0, -0.0)] {
                let mut d = Vec3::splat(zero);
                d[axis] = sign;
                rays.push(Ray::new(Vec3::new(0.0, 0.0, 0.3) - d, d));
                rays.push(Ray::new(ring(1.0) - d, d));
            }
        }
        rays.push(Ray::new(Vec3::new(0.0, 0.0, -1.0), Vec3::Z));
        (tris, rays)
    }

    /// Every lane of `packed` (a test of up to four triangles) answers as `scalar` does, bit
    /// for bit, on [`hard_cases`], both range limits; unused lanes never hit.
    pub(in crate::geometry) fn lanes_match_scalar(
        packed: impl Fn(&[Triangle], &Ray, f32) -> Hits4,
        scalar: impl Fn(&Triangle, &Ray, f32) -> Option<(f32, glam::Vec2)>,
    ) {
        let (tris, rays) = hard_cases();
        let mut hits = 0;
        for ray in &rays {
            for (i, group) in tris.chunks(LANES).enumerate() {
                let t_max = if i % 3 == 0 { 0.5 } else { f32::INFINITY };
                let got = packed(group, ray, t_max);
                for (lane, tri) in group.iter().enumerate() {
                    let want = scalar(tri, ray, t_max);
                    assert_eq!(got.mask & (1 << lane) != 0, want.is_some(), "{tri:?} {ray:?}");
                    if let Some((t, uv)) = want {
                        hits += 1;
                        assert_eq!(got.t[lane].to_bits(), t.to_bits(), "{tri:?} {ray:?}");
                        assert_eq!([got.u[lane], got.v[lane]].map(f32::to_bits), uv.to_array().map(f32::to_bits));
                    }
                }
                assert_eq!(got.mask >> group.len(), 0, "unused lanes never hit");
            }
        }
        assert!(hits > 1000, "the rays hit something ({hits})");
    }

    #[test]
    fn each_lane_is_the_scalar_test() {
        lanes_match_scalar(
            |group, ray, t_max| Watertight4::new(group).intersect(&Watertight4Ray::new(ray), t_max),
            |tri, ray, t_max| tri.intersect_watertight(&WatertightRay::new(ray), ray, t_max),
        );
    }

    #[test]
    fn nearest_keeps_the_last_of_equal_distances() {
        let h = Hits4 { mask: 0b1111, t: [5.0, 3.0, 3.0, 4.0], u: [0.0; 4], v: [0.0; 4] };
        assert_eq!(h.nearest(0b1111), 2);
        assert_eq!(h.nearest(0b1001), 3);
        assert_eq!(h.nearest(0b0001), 0);
    }
}
