use glam::{DVec3, Vec3};

use super::{Aabb, Ray};

/// A change of unit by an exact power of two, so that every mesh is traced at the same size
/// whatever unit it was modelled in.
///
/// The ray–triangle test multiplies three coordinates together (`e2 · (s × e1)`), the SAH
/// multiplies two, closest-point queries square distances: in `f32` a mesh near 1e13 overflows
/// and one near 1e-15 underflows, and every ray misses. Scaling by `2^k` is exact in binary
/// floating point (only the exponent changes) as long as no value overflows or becomes
/// subnormal. A structure built over the mesh scaled so that its largest coordinate lies in
/// `[1, 2)`, queried with the rays scaled alike, sees the same numbers whether the mesh was
/// given at scale 1 or `2^k`: scaled back, the answers are bit for bit the same for every `k`
/// (tested from `2^-100` to `2^100`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UnitFrame {
    /// World coordinates are multiplied by `2^exponent` to enter the frame.
    pub exponent: i32,
}

/// `2^k` as an `f32`, where it is a normal one.
fn pow2(k: i32) -> Option<f32> {
    (-126..=127).contains(&k).then(|| f32::from_bits(((k + 127) as u32) << 23))
}

/// `x · 2^k`, exact whenever the result is a normal `f32`: one `f32` multiply where `2^k` is an
/// `f32` (every frame of a finite mesh), else in `f64`. Both round the exact product once, so
/// they agree bit for bit.
fn scale(x: f32, k: i32) -> f32 {
    pow2(k).map_or_else(|| (x as f64 * 2f64.powi(k)) as f32, |f| x * f)
}

fn scale3(v: Vec3, k: i32) -> Vec3 {
    pow2(k).map_or_else(|| (v.as_dvec3() * 2f64.powi(k)).as_vec3(), |f| v * f)
}

/// Directions whose largest component lies within `2^±DIRECTION_WINDOW` are traced as given
/// (no rescale, no new reciprocal: the per-ray cost of the frame stays one multiply of the
/// origin); only tiny or huge ones are brought to unit size.
const DIRECTION_WINDOW: i32 = 60;

/// The binary exponent of `x` (`x = m · 2^e` with `1 ≤ m < 2`), read from its bits so that
/// `exponent(x · 2^k) = exponent(x) + k` exactly; `None` for zero and non-finite values.
fn exponent(x: f32) -> Option<i32> {
    let x = x.abs() as f64; // subnormal f32s are normal f64s
    (x > 0.0 && x.is_finite()).then(|| ((x.to_bits() >> 52) & 0x7ff) as i32 - 1023)
}

/// The exponent of the largest finite magnitude among the components.
fn max_exponent(v: Vec3) -> Option<i32> {
    exponent(v.abs().max_element())
}

impl UnitFrame {
    /// The frame that changes nothing.
    pub const IDENTITY: UnitFrame = UnitFrame { exponent: 0 };

    /// The frame that brings the largest coordinate of `bounds` into `[1, 2)`; the identity
    /// for empty or non-finite bounds.
    pub fn for_bounds(bounds: &Aabb) -> UnitFrame {
        if bounds.is_empty() || !bounds.min.is_finite() || !bounds.max.is_finite() {
            return UnitFrame::IDENTITY;
        }
        let e = max_exponent(bounds.min.abs().max(bounds.max.abs()));
        UnitFrame { exponent: e.map_or(0, |e| -e) }
    }

    /// True when entering the frame changes nothing.
    pub fn is_identity(&self) -> bool {
        self.exponent == 0
    }

    /// A world point in the frame.
    pub fn point_in(&self, p: Vec3) -> Vec3 {
        scale3(p, self.exponent)
    }

    /// A point of the frame in world coordinates.
    pub fn point_out(&self, p: Vec3) -> Vec3 {
        scale3(p, -self.exponent)
    }

    /// A world length in the frame.
    pub fn length_in(&self, d: f32) -> f32 {
        scale(d, self.exponent)
    }

    /// A box in the frame.
    pub fn box_in(&self, b: &Aabb) -> Aabb {
        Aabb::new(self.point_in(b.min), self.point_in(b.max))
    }

    /// A length of the frame in world units.
    pub fn length_out(&self, d: f32) -> f32 {
        scale(d, -self.exponent)
    }

    /// The ray in the frame, and the exponent `k` with `t_world = t_frame · 2^k`. A direction
    /// beyond `2^±60` is scaled into `[1, 2)` too, so that tiny or huge directions trace alike.
    #[inline]
    pub fn ray_in(&self, ray: &Ray) -> (Ray, i32) {
        let q = match max_exponent(ray.direction) {
            Some(e) if e.abs() > DIRECTION_WINDOW => -e,
            _ => 0,
        };
        let to_t = q - self.exponent; // t_world = t_frame · 2^(q - e)
        let (direction, inv_direction) = if q == 0 {
            (ray.direction, ray.inv_direction)
        } else {
            let d = scale3(ray.direction, q);
            (d, d.recip())
        };
        let local = Ray {
            origin: scale3(ray.origin, self.exponent),
            direction,
            inv_direction,
            t_min: scale(ray.t_min, -to_t),
            t_max: scale(ray.t_max, -to_t),
        };
        (local, to_t)
    }

    /// A distance along a ray of the frame, in world units (`k` from [`Self::ray_in`]).
    pub fn t_out(t: f32, k: i32) -> f32 {
        scale(t, k)
    }
}

/// Squared distance between two points, saturated at `f32::MAX` so that points too far apart
/// to square in `f32` still compare (as equally far) instead of becoming infinite.
pub fn distance_squared(a: Vec3, b: Vec3) -> f32 {
    a.distance_squared(b).min(f32::MAX)
}

/// Distance between two points computed in `f64`: exact to `f32` rounding for any two finite
/// points, however far apart.
pub fn distance(a: Vec3, b: Vec3) -> f32 {
    DVec3::distance(a.as_dvec3(), b.as_dvec3()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_shift_exactly_with_the_scale() {
        for x in [1.0f32, 1.5, 0.75, 3.0e-40, 1.0e38, f32::MIN_POSITIVE, 0.1] {
            let e = exponent(x).unwrap();
            assert!((1.0..2.0).contains(&(x as f64 / 2f64.powi(e))), "{x}");
            for k in [-20, -1, 1, 20] {
                let y = scale(x, k);
                if y.is_normal() && x.is_normal() {
                    assert_eq!(exponent(y), Some(e + k), "{x} · 2^{k}");
                }
            }
        }
        assert_eq!(exponent(0.0), None);
        assert_eq!(exponent(f32::INFINITY), None);
    }

    #[test]
    fn the_frame_brings_the_largest_coordinate_into_one_to_two() {
        let b = Aabb::new(Vec3::new(-3.0e20, 0.0, 1.0), Vec3::new(5.0, 2.0e20, 7.0));
        let f = UnitFrame::for_bounds(&b);
        let m = f.point_in(b.min).abs().max(f.point_in(b.max).abs()).max_element();
        assert!((1.0..2.0).contains(&m), "{m}");
        assert_eq!(UnitFrame::for_bounds(&Aabb::EMPTY), UnitFrame::IDENTITY);
    }

    #[test]
    fn rays_and_lengths_round_trip() {
        let f = UnitFrame { exponent: 90 };
        let ray = Ray::with_range(Vec3::new(1e-20, -3e-25, 2e-27), Vec3::new(0.0, -0.0, 3e-30), 1e-5, 7.0);
        let (local, k) = f.ray_in(&ray);
        assert_eq!(f.point_out(local.origin), ray.origin);
        assert!((1.0..2.0).contains(&local.direction.abs().max_element()), "a direction near 2^-98 is rescaled");
        assert_eq!(local.direction.y.to_bits(), (-0.0f32).to_bits(), "the sign of zero survives");
        assert_eq!(UnitFrame::t_out(local.t_min, k), ray.t_min);
        assert_eq!(UnitFrame::t_out(local.t_max, k), ray.t_max);
        assert_eq!(f.length_out(f.point_in(Vec3::splat(3e-21)).x), 3e-21);
    }

    #[test]
    fn far_points_still_compare() {
        let far = Vec3::new(3e19, 0.0, 0.0);
        assert_eq!(distance_squared(far, Vec3::ZERO), f32::MAX);
        assert_eq!(distance(far, Vec3::ZERO), 3e19);
    }
}
