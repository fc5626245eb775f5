use glam::Vec3;

use super::{Ray, SLAB_EXIT_WIDEN};

/// An axis-aligned box. The empty box has `min = +inf`, `max = -inf`, so that union with it is
/// the identity and its surface area is zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Smallest corner.
    pub min: Vec3,
    /// Largest corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The box that contains nothing.
    pub const EMPTY: Self = Self { min: Vec3::INFINITY, max: Vec3::NEG_INFINITY };

    /// The box with these corners.
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// The smallest box holding all `points`.
    pub fn from_points(points: impl IntoIterator<Item = Vec3>) -> Self {
        points.into_iter().fold(Self::EMPTY, Self::grow)
    }

    /// True when the box holds no point.
    pub fn is_empty(&self) -> bool {
        !(self.min.cmple(self.max).all())
    }

    /// This box grown to hold `p`.
    #[inline]
    pub fn grow(self, p: Vec3) -> Self {
        Self { min: self.min.min(p), max: self.max.max(p) }
    }

    /// The smallest box holding both.
    #[inline]
    pub fn union(self, other: Self) -> Self {
        Self { min: self.min.min(other.min), max: self.max.max(other.max) }
    }

    /// `max - min` (negative for the empty box).
    #[inline]
    pub fn extent(&self) -> Vec3 {
        self.max - self.min
    }

    /// The centre.
    #[inline]
    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Surface area; zero for the empty box and for points.
    #[inline]
    pub fn surface_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Index (0, 1, 2) of the longest axis.
    pub fn largest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    /// True when `p` lies inside or on the box.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// Squared distance from `p` to the box (zero inside).
    #[inline]
    pub fn distance_squared(&self, p: Vec3) -> f32 {
        let d = (self.min - p).max(p - self.max).max(Vec3::ZERO);
        d.length_squared().min(f32::MAX) // saturated, as `geometry::distance_squared`
    }

    /// Slab test (Kay & Kajiya 1986): the interval `[t_enter, t_exit]` of the ray inside the box,
    /// clipped to `[ray.t_min, t_max]`, or `None` when it is empty.
    ///
    /// The near plane per axis is chosen by the sign of the reciprocal direction, so a `-0.0`
    /// component behaves like a negative one. An origin exactly in a face with a zero direction
    /// component yields `0·inf = NaN`; the comparisons below keep the current bound on NaN, so
    /// such an axis imposes no constraint (the ray lies in the face and touches the box).
    #[inline]
    pub fn slab(&self, ray: &Ray, t_max: f32) -> Option<(f32, f32)> {
        let (t_enter, t_exit) = self.slab_interval(ray.origin, ray.inv_direction, ray.t_min, t_max);
        (t_enter <= t_exit).then_some((t_enter, t_exit))
    }

    /// The raw clipped interval of [`Self::slab`]; empty when `t_enter > t_exit`.
    #[inline(always)]
    pub fn slab_interval(&self, origin: Vec3, inv_dir: Vec3, t_min: f32, t_max: f32) -> (f32, f32) {
        let mut t_enter = t_min;
        // Clipped to the largest finite value, so that an axis the ray runs parallel to, outside
        // the slab, which gives an entry of +inf, is a miss even for an unbounded ray.
        let mut t_exit = t_max.min(f32::MAX);
        for axis in 0..3 {
            let inv = inv_dir[axis];
            let (near, far) = if inv.is_sign_negative() {
                (self.max[axis], self.min[axis])
            } else {
                (self.min[axis], self.max[axis])
            };
            let t_near = (near - origin[axis]) * inv;
            let t_far = (far - origin[axis]) * inv * SLAB_EXIT_WIDEN;
            // `x > t_enter` is false for NaN, which keeps `t_enter`: see the doc comment.
            t_enter = if t_near > t_enter { t_near } else { t_enter };
            t_exit = if t_far < t_exit { t_far } else { t_exit };
        }
        (t_enter, t_exit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Vec3::ZERO, Vec3::ONE)
    }

    #[test]
    fn empty_box_is_identity_of_union() {
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.union(unit()), unit());
        assert_eq!(Aabb::EMPTY.surface_area(), 0.0);
        assert_eq!(unit().surface_area(), 6.0);
    }

    #[test]
    fn slab_hits_and_misses() {
        let r = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::X);
        let (t0, t1) = unit().slab(&r, f32::INFINITY).unwrap();
        assert_eq!(t0, 1.0);
        assert!((t1 - 2.0).abs() < 1e-6);
        let away = Ray::new(Vec3::new(-1.0, 0.5, 0.5), -Vec3::X);
        assert!(unit().slab(&away, f32::INFINITY).is_none());
        assert!(unit().slab(&r, 0.5).is_none(), "t_max before the box");
    }

    #[test]
    fn origin_inside_enters_at_t_min() {
        let r = Ray::new(Vec3::splat(0.5), Vec3::new(1.0, 2.0, 3.0));
        let (t0, _) = unit().slab(&r, f32::INFINITY).unwrap();
        assert_eq!(t0, 0.0);
    }

    #[test]
    fn axis_parallel_rays_with_signed_zeros() {
        for dir in [Vec3::new(1.0, 0.0, -0.0), Vec3::new(1.0, -0.0, 0.0), Vec3::new(-1.0, -0.0, -0.0)] {
            let origin = Vec3::new(0.5 - 2.0 * dir.x, 0.5, 0.5);
            assert!(unit().slab(&Ray::new(origin, dir), f32::INFINITY).is_some(), "{dir:?}");
            let outside = Vec3::new(origin.x, 1.5, 0.5);
            assert!(unit().slab(&Ray::new(outside, dir), f32::INFINITY).is_none(), "{dir:?}");
        }
    }

    #[test]
    fn ray_lying_in_a_face_touches_the_box() {
        // Origin exactly on the faces y = 0 and y = 1, direction component ±0 on that axis.
        for (y, dy) in [(0.0, 0.0), (0.0, -0.0), (1.0, 0.0), (1.0, -0.0)] {
            let r = Ray::new(Vec3::new(-1.0, y, 0.5), Vec3::new(1.0, dy, 0.0));
            assert!(unit().slab(&r, f32::INFINITY).is_some(), "y={y} dy={dy}");
        }
        // A flat box (zero thickness) with the ray in its plane.
        let flat = Aabb::new(Vec3::new(0.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 1.0));
        let r = Ray::new(Vec3::new(-1.0, 0.0, 0.5), Vec3::new(1.0, -0.0, 0.0));
        assert!(flat.slab(&r, f32::INFINITY).is_some());
    }

    #[test]
    fn parallel_ray_outside_a_slab_misses_even_unbounded() {
        // +0.0 direction on y with the origin below the box: the y entry is +inf.
        let ray = Ray::new(Vec3::new(-1.0, -0.5, 0.5), Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(unit().slab(&ray, f32::INFINITY), None);
        let ray = Ray::new(Vec3::new(-1.0, 1.5, 0.5), Vec3::new(1.0, -0.0, 0.0));
        assert_eq!(unit().slab(&ray, f32::INFINITY), None);
        let inside = Ray::new(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(1.0, 0.0, 0.0));
        assert!(unit().slab(&inside, f32::INFINITY).is_some());
    }

    #[test]
    fn distance_squared_to_box() {
        assert_eq!(unit().distance_squared(Vec3::splat(0.5)), 0.0);
        assert_eq!(unit().distance_squared(Vec3::new(2.0, 0.5, 0.5)), 1.0);
        assert_eq!(unit().distance_squared(Vec3::new(2.0, 2.0, 0.5)), 2.0);
    }
}
