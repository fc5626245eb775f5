use glam::Vec3;

use super::Ray;

/// The plane `normal · p = offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Normal (need not be unit length).
    pub normal: Vec3,
    /// `normal · p` for every point of the plane.
    pub offset: f32,
}

impl Plane {
    /// The plane through `point` with this normal.
    pub fn from_point_normal(point: Vec3, normal: Vec3) -> Self {
        Self { normal, offset: normal.dot(point) }
    }

    /// Distance along the ray to the plane, if it lies in `[ray.t_min, t_max]`; `None` for a ray
    /// parallel to the plane.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<f32> {
        let denom = self.normal.dot(ray.direction);
        if denom == 0.0 {
            return None;
        }
        let t = (self.offset - self.normal.dot(ray.origin)) / denom;
        (t >= ray.t_min && t <= t_max).then_some(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_hit_and_parallel() {
        let p = Plane::from_point_normal(Vec3::new(0.0, 2.0, 0.0), Vec3::Y);
        assert_eq!(p.intersect(&Ray::new(Vec3::ZERO, Vec3::Y), f32::INFINITY), Some(2.0));
        assert_eq!(p.intersect(&Ray::new(Vec3::ZERO, -Vec3::Y), f32::INFINITY), None);
        assert_eq!(p.intersect(&Ray::new(Vec3::ZERO, Vec3::X), f32::INFINITY), None);
    }
}
