use glam::{Vec2, Vec3};

use super::{Aabb, Ray};

/// A sphere: an implicit surface `|p - centre|² = radius²`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (positive).
    pub radius: f32,
}

impl Sphere {
    /// The sphere with this centre and radius.
    pub fn new(center: Vec3, radius: f32) -> Self {
        Self { center, radius }
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.center - Vec3::splat(self.radius), self.center + Vec3::splat(self.radius))
    }

    /// Nearest root of `|o + t·d - c|² = r²` in `[ray.t_min, t_max]`.
    ///
    /// Uses the stable quadratic form (Press et al., *Numerical Recipes* §5.6;
    /// *Ray Tracing Gems* ch. 7): `q = -(b + sign(b)·√Δ)/2`, roots `q/a` and `c/q`, which avoids
    /// the cancellation of `-b ± √Δ` when one root is small. The "uv" returned are the
    /// spherical angles (θ/π, φ/2π) of the hit, for shading.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec2)> {
        let oc = ray.origin - self.center;
        let a = ray.direction.length_squared();
        let half_b = oc.dot(ray.direction);
        // Δ/4 computed as r² - |oc - (oc·d̂)d̂|²·a, the form of Ray Tracing Gems §7.2 that keeps
        // precision for distant spheres.
        let perp = oc - ray.direction * (half_b / a);
        let disc = a * (self.radius * self.radius - perp.length_squared());
        if disc < 0.0 {
            return None;
        }
        let c = oc.length_squared() - self.radius * self.radius;
        let q = -(half_b + disc.sqrt().copysign(half_b));
        let (mut t0, mut t1) = (c / q, q / a);
        if q == 0.0 {
            (t0, t1) = (0.0, 0.0);
        }
        if t0 > t1 {
            std::mem::swap(&mut t0, &mut t1);
        }
        let t = if t0 >= ray.t_min { t0 } else { t1 };
        if !(t >= ray.t_min && t <= t_max) {
            return None;
        }
        let n = (ray.at(t) - self.center) / self.radius;
        let uv = Vec2::new(
            n.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
            (n.z.atan2(n.x) / std::f32::consts::TAU).rem_euclid(1.0),
        );
        Some((t, uv))
    }

    /// The point of the sphere surface closest to `p`.
    pub fn closest_point(&self, p: Vec3) -> Vec3 {
        let d = p - self.center;
        let len = d.length();
        if len == 0.0 {
            return self.center + Vec3::X * self.radius;
        }
        self.center + d * (self.radius / len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_from_outside_and_inside() {
        let s = Sphere::new(Vec3::ZERO, 1.0);
        let (t, _) = s.intersect(&Ray::new(Vec3::new(0.0, 0.0, -5.0), Vec3::Z), f32::INFINITY).unwrap();
        assert!((t - 4.0).abs() < 1e-5);
        let (t, _) = s.intersect(&Ray::new(Vec3::ZERO, Vec3::X), f32::INFINITY).unwrap();
        assert!((t - 1.0).abs() < 1e-6);
        assert!(s.intersect(&Ray::new(Vec3::new(0.0, 2.0, -5.0), Vec3::Z), f32::INFINITY).is_none());
    }

    #[test]
    fn distant_small_sphere_keeps_precision() {
        let s = Sphere::new(Vec3::new(0.0, 0.0, 1.0e4), 0.01);
        let (t, _) = s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z), f32::INFINITY).unwrap();
        assert!((t - (1.0e4 - 0.01)).abs() < 2e-3, "{t}");
    }
}
