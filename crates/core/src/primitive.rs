//! What a structure needs to know about the things it holds.
//!
//! Builders only see boxes; traversal calls [`Primitive::intersect`] at leaves and
//! [`Primitive::closest_point`] for point queries. Triangles are the fast path; spheres show the
//! abstraction is real.

use glam::{Vec2, Vec3};

#[cfg(target_arch = "x86_64")]
use crate::geometry::{Closest8, Hits8};

use crate::geometry::{
    Aabb, Closest4, Hits4, Mt4, Mt4Ray, Ray, Sphere, Triangle, UnitFrame, Watertight4, Watertight4Ray, WatertightRay,
    WatertightTriangle, clip_triangle_bounds, triangle_box_overlap,
};

/// A primitive a structure can hold.
pub trait Primitive: Copy + Send + Sync + 'static {
    /// Per-ray data computed once per query and passed to every [`Self::intersect`] call
    /// (the watertight test's shear, say). `()` when none is needed.
    type RayData: Copy;
    /// How the wide BVH layouts store leaves of this primitive: four at a time for one SIMD
    /// test, or [`Unpacked`] (leaves then test one primitive at a time).
    type Pack: Pack<Self>;

    /// Precompute [`Self::RayData`] for a ray.
    fn prepare(ray: &Ray) -> Self::RayData;
    /// Bounding box.
    fn bounds(&self) -> Aabb;
    /// Nearest hit `(t, uv)` with `t ∈ [ray.t_min, t_max]`.
    fn intersect(&self, data: &Self::RayData, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)>;
    /// Point of the primitive closest to `p`.
    fn closest_point(&self, p: Vec3) -> Vec3;
    /// The primitive in `frame` (an exact change of unit: see [`UnitFrame`]).
    fn in_frame(&self, frame: &UnitFrame) -> Self;
    /// True when the primitive may share a point with the box: exact for triangles, so that
    /// spatial subdivisions reference a triangle only in the cells it really crosses.
    fn overlaps(&self, b: &Aabb) -> bool {
        let own = self.bounds();
        own.min.cmple(b.max).all() && own.max.cmpge(b.min).all()
    }
    /// Bounds of the part of the primitive inside `b` (empty if none): the "perfect split"
    /// boxes of k-d tree construction. Defaults to the box intersection.
    fn clipped_bounds(&self, b: &Aabb) -> Aabb {
        let own = self.bounds();
        let clipped = Aabb::new(own.min.max(b.min), own.max.min(b.max));
        if clipped.is_empty() { Aabb::EMPTY } else { clipped }
    }
}

/// Up to [`crate::geometry::LANES`] primitives of a leaf stored lane by lane and tested at
/// once, each lane answering exactly as [`Primitive::intersect`] would.
pub trait Pack<P>: Copy + Send + Sync + std::fmt::Debug + 'static {
    /// False for [`Unpacked`], which nothing is packed into.
    const PACKED: bool;
    /// Per-ray constants of the packed test.
    type RayData: Copy;
    /// Pack `prims` (at most four) into lanes `0..prims.len()`.
    fn new(prims: &[P]) -> Self;
    /// The per-ray constants for `ray`.
    fn prepare(ray: &Ray) -> Self::RayData;
    /// Every lane against the ray, hits kept in `[ray.t_min, t_max]`.
    fn intersect(&self, data: &Self::RayData, t_max: f32) -> Hits4;
    /// Every lane's closest point to `p`, each as [`Primitive::closest_point`] gives it.
    fn closest_points(&self, p: Vec3) -> Closest4;
    /// Two packs of one leaf at once, lanes 0..4 of `self` and 4..8 of `next`, each lane as
    /// [`Self::intersect`] answers it (where AVX2 has eight lanes, one test instead of two).
    /// The default tests the two one after the other.
    ///
    /// # Safety
    /// The CPU has AVX2 (an implementation may use it).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn intersect_pair(&self, next: &Self, data: &Self::RayData, t_max: f32) -> Hits8 {
        let (a, b) = (self.intersect(data, t_max), next.intersect(data, t_max));
        let join = |x: [f32; 4], y: [f32; 4]| std::array::from_fn(|k| if k < 4 { x[k] } else { y[k - 4] });
        Hits8 { mask: a.mask | b.mask << 4, t: join(a.t, b.t), u: join(a.u, b.u), v: join(a.v, b.v) }
    }
    /// Closest points on two packs of one leaf at once, lanes as in [`Self::intersect_pair`],
    /// each as [`Self::closest_points`] gives it. The default tests the two one after the other.
    ///
    /// # Safety
    /// The CPU has AVX2 (an implementation may use it).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn closest_points_pair(&self, next: &Self, p: Vec3) -> Closest8 {
        let (a, b) = (self.closest_points(p), next.closest_points(p));
        let join = |x: [f32; 4], y: [f32; 4]| std::array::from_fn(|k| if k < 4 { x[k] } else { y[k - 4] });
        Closest8 { d2: join(a.d2, b.d2), point: std::array::from_fn(|axis| join(a.point[axis], b.point[axis])) }
    }
}

/// The pack of primitives without a packed test: holds nothing, never used to test.
#[derive(Clone, Copy, Debug)]
pub struct Unpacked;

impl<P> Pack<P> for Unpacked {
    const PACKED: bool = false;
    type RayData = ();
    fn new(_: &[P]) -> Self {
        Unpacked
    }
    fn prepare(_: &Ray) {}
    fn intersect(&self, _: &(), _: f32) -> Hits4 {
        Hits4 { mask: 0, t: [f32::NAN; 4], u: [0.0; 4], v: [0.0; 4] }
    }
    fn closest_points(&self, _: Vec3) -> Closest4 {
        Closest4 { d2: [f32::NAN; 4], point: [[f32::NAN; 4]; 3] }
    }
}

impl Pack<Triangle> for Mt4 {
    const PACKED: bool = true;
    type RayData = Mt4Ray;
    fn new(prims: &[Triangle]) -> Self {
        Mt4::new(prims)
    }
    #[inline(always)]
    fn prepare(ray: &Ray) -> Mt4Ray {
        Mt4Ray::new(ray)
    }
    #[inline(always)]
    fn intersect(&self, data: &Mt4Ray, t_max: f32) -> Hits4 {
        Mt4::intersect(self, data, t_max)
    }
    #[inline(always)]
    fn closest_points(&self, p: Vec3) -> Closest4 {
        self.0.closest_points(p)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline] // into the traversal loop, as the watertight pair
    unsafe fn intersect_pair(&self, next: &Self, data: &Mt4Ray, t_max: f32) -> Hits8 {
        crate::geometry::mt_intersect_pair(self, next, data, t_max)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_points_pair(&self, next: &Self, p: Vec3) -> Closest8 {
        crate::geometry::closest_points_pair(&self.0, &next.0, p)
    }
}

impl Pack<WatertightTriangle> for Watertight4 {
    const PACKED: bool = true;
    type RayData = Watertight4Ray;
    fn new(prims: &[WatertightTriangle]) -> Self {
        Watertight4::from_triangles(prims.iter().map(|t| t.0))
    }
    #[inline(always)]
    fn prepare(ray: &Ray) -> Watertight4Ray {
        Watertight4Ray::new(ray)
    }
    #[inline(always)]
    fn intersect(&self, data: &Watertight4Ray, t_max: f32) -> Hits4 {
        Watertight4::intersect(self, data, t_max)
    }
    #[inline(always)]
    fn closest_points(&self, p: Vec3) -> Closest4 {
        Watertight4::closest_points(self, p)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[inline] // into the traversal loop, as the test it calls (see there)
    unsafe fn intersect_pair(&self, next: &Self, data: &Watertight4Ray, t_max: f32) -> Hits8 {
        crate::geometry::intersect_pair(self, next, data, t_max)
    }
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn closest_points_pair(&self, next: &Self, p: Vec3) -> Closest8 {
        crate::geometry::closest_points_pair(self, next, p)
    }
}

impl Primitive for Triangle {
    type RayData = ();
    type Pack = Mt4;
    #[inline(always)]
    fn prepare(_: &Ray) {}
    #[inline]
    fn bounds(&self) -> Aabb {
        Triangle::bounds(self)
    }
    #[inline(always)]
    fn intersect(&self, _: &(), ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        Triangle::intersect(self, ray, t_max)
    }
    fn closest_point(&self, p: Vec3) -> Vec3 {
        Triangle::closest_point(self, p)
    }
    fn in_frame(&self, f: &UnitFrame) -> Self {
        Triangle::new(f.point_in(self.v0), f.point_in(self.v1), f.point_in(self.v2))
    }
    fn overlaps(&self, b: &Aabb) -> bool {
        triangle_box_overlap(self, b)
    }
    fn clipped_bounds(&self, b: &Aabb) -> Aabb {
        clip_triangle_bounds(self, b)
    }
}

impl Primitive for WatertightTriangle {
    type RayData = WatertightRay;
    type Pack = Watertight4;
    #[inline(always)]
    fn prepare(ray: &Ray) -> WatertightRay {
        WatertightRay::new(ray)
    }
    fn bounds(&self) -> Aabb {
        self.0.bounds()
    }
    #[inline(always)]
    fn intersect(&self, data: &WatertightRay, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        self.0.intersect_watertight(data, ray, t_max)
    }
    fn closest_point(&self, p: Vec3) -> Vec3 {
        self.0.closest_point(p)
    }
    fn in_frame(&self, f: &UnitFrame) -> Self {
        WatertightTriangle(self.0.in_frame(f))
    }
    fn overlaps(&self, b: &Aabb) -> bool {
        triangle_box_overlap(&self.0, b)
    }
    fn clipped_bounds(&self, b: &Aabb) -> Aabb {
        clip_triangle_bounds(&self.0, b)
    }
}

impl Primitive for Sphere {
    type RayData = ();
    type Pack = Unpacked;
    fn prepare(_: &Ray) {}
    fn bounds(&self) -> Aabb {
        Sphere::bounds(self)
    }
    fn intersect(&self, _: &(), ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        Sphere::intersect(self, ray, t_max)
    }
    fn closest_point(&self, p: Vec3) -> Vec3 {
        Sphere::closest_point(self, p)
    }
    fn in_frame(&self, f: &UnitFrame) -> Self {
        Sphere::new(f.point_in(self.center), f.length_in(self.radius))
    }
    fn overlaps(&self, b: &Aabb) -> bool {
        b.distance_squared(self.center) <= self.radius * self.radius
    }
}
