use glam::{Vec3, Vec4};

/// A ray `origin + t·direction` restricted to `t ∈ [t_min, t_max]`.
///
/// The reciprocal direction is computed once here, because every slab test needs it. A zero
/// component gives `±inf` with the sign of the zero (IEEE 754 division), and the slab test in
/// [`crate::geometry::Aabb::slab`] is written so that such axes, even for an origin lying exactly
/// in a box face, constrain the interval correctly instead of producing NaN misses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Direction; need not be unit length (t is measured in units of its length).
    pub direction: Vec3,
    /// `1 / direction`, component-wise.
    pub inv_direction: Vec3,
    /// Smallest accepted hit distance.
    pub t_min: f32,
    /// Largest accepted hit distance.
    pub t_max: f32,
}

impl Ray {
    /// A ray over `t ∈ [0, +∞)`.
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self::with_range(origin, direction, 0.0, f32::INFINITY)
    }

    /// A ray over `t ∈ [t_min, t_max]`.
    pub fn with_range(origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> Self {
        Self { origin, direction, inv_direction: direction.recip(), t_min, t_max }
    }

    /// The point at distance `t`.
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + t * self.direction
    }

    /// True when origin and direction are finite and the direction is not zero: the only rays
    /// that the structures answer meaningfully. Others miss everything.
    ///
    /// Checked per ray before every traversal, so in two four-lane tests: origin and direction
    /// are six consecutive floats, read as lanes 0–3 and 2–5; `|x| < ∞` fails for infinities
    /// and NaN.
    #[inline]
    pub fn is_valid(&self) -> bool {
        let (o, d) = (self.origin, self.direction);
        let low = Vec4::new(o.x, o.y, o.z, d.x).abs();
        let high = Vec4::new(o.z, d.x, d.y, d.z).abs();
        let finite = (low.cmplt(Vec4::INFINITY) & high.cmplt(Vec4::INFINITY)).all();
        let nonzero = high.cmpgt(Vec4::ZERO).bitmask() & 0b1110 != 0;
        finite & nonzero & !self.t_min.is_nan() & !self.t_max.is_nan()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reciprocal_keeps_the_sign_of_zero() {
        let r = Ray::new(Vec3::ZERO, Vec3::new(0.0, -0.0, 2.0));
        assert_eq!(r.inv_direction.x, f32::INFINITY);
        assert_eq!(r.inv_direction.y, f32::NEG_INFINITY);
        assert_eq!(r.inv_direction.z, 0.5);
    }

    #[test]
    fn validity() {
        assert!(Ray::new(Vec3::ZERO, Vec3::X).is_valid());
        assert!(!Ray::new(Vec3::ZERO, Vec3::ZERO).is_valid());
        assert!(!Ray::new(Vec3::NAN, Vec3::X).is_valid());
        // Every component position, each way of not being finite; zeros of both signs.
        for k in 0..3 {
            for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
                let mut v = Vec3::ONE;
                v[k] = bad;
                assert!(!Ray::new(v, Vec3::X).is_valid(), "origin {v}");
                assert!(!Ray::new(Vec3::ZERO, v).is_valid(), "direction {v}");
            }
        }
        assert!(!Ray::new(Vec3::ZERO, Vec3::new(-0.0, 0.0, -0.0)).is_valid());
        // One nonzero direction component is enough, wherever it is, however small.
        for k in 0..3 {
            for small in [-f32::MIN_POSITIVE / 4.0, f32::MIN_POSITIVE / 4.0, -1.0] {
                let mut d = Vec3::ZERO;
                d[k] = small;
                assert!(Ray::new(Vec3::ZERO, d).is_valid(), "direction {d}");
            }
        }
        assert!(Ray::new(Vec3::splat(f32::MAX), Vec3::new(0.0, -0.0, f32::MIN_POSITIVE / 4.0)).is_valid());
        assert!(!Ray::with_range(Vec3::ZERO, Vec3::X, f32::NAN, 1.0).is_valid());
        assert!(!Ray::with_range(Vec3::ZERO, Vec3::X, 0.0, f32::NAN).is_valid());
    }
}
