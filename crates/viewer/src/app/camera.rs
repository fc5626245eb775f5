//! The viewer's camera: orbit about a target (drag), pan (right or middle drag), zoom (wheel),
//! fly (WASD, Q/E), frame the model, and the standard view of `docs/workloads.md`.

use glam::DVec3;
use rayscope_core::geometry::Aabb;
use rayscope_core::workload::Camera;

/// An orbiting pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// The point orbited and looked at.
    pub target: DVec3,
    /// Distance of the eye from the target.
    pub distance: f64,
    /// Angle about the world up axis, radians.
    pub yaw: f64,
    /// Elevation, radians (kept within ±89°).
    pub pitch: f64,
    /// Vertical field of view, degrees.
    pub fov: f64,
}

const PITCH_LIMIT: f64 = 89.0 * std::f64::consts::PI / 180.0;

impl OrbitCamera {
    /// The standard view of `docs/workloads.md` for a mesh with this box.
    pub fn standard(bounds: &Aabb) -> Self {
        let cam = Camera::standard(bounds);
        let c = if bounds.is_empty() { DVec3::ZERO } else { (bounds.min.as_dvec3() + bounds.max.as_dvec3()) / 2.0 };
        let offset = cam.eye - c;
        let distance = offset.length().max(1e-6);
        Self {
            target: c,
            distance,
            yaw: offset.x.atan2(offset.z),
            pitch: (offset.y / distance).clamp(-1.0, 1.0).asin(),
            fov: 45.0,
        }
    }

    /// Look at the whole box from the current direction.
    pub fn frame(&mut self, bounds: &Aabb) {
        let standard = Self::standard(bounds);
        self.target = standard.target;
        self.distance = standard.distance;
    }

    /// The eye position.
    pub fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + self.distance * DVec3::new(cp * sy, sp, cp * cy)
    }

    /// The camera the ray caster shoots.
    pub fn camera(&self) -> Camera {
        Camera::look_at(self.eye(), self.target, DVec3::Y, self.fov)
    }

    /// Orbit by a mouse drag of `(dx, dy)` pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw -= dx as f64 * 0.008;
        self.pitch = (self.pitch + dy as f64 * 0.008).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }

    /// Pan by a drag of `(dx, dy)` pixels in a view `height` pixels tall.
    pub fn pan(&mut self, dx: f32, dy: f32, height: f32) {
        let cam = self.camera();
        let per_pixel = 2.0 * self.distance * cam.tan_half_fov / height.max(1.0) as f64;
        self.target += (-dx as f64 * cam.right + dy as f64 * cam.up) * per_pixel;
    }

    /// Zoom by `steps` wheel notches (positive: closer).
    pub fn zoom(&mut self, steps: f32) {
        self.distance = (self.distance * (-steps as f64 * 0.1).exp()).max(1e-6);
    }

    /// Fly: move eye and target together along the view (`forward`), right and up axes, by
    /// fractions of the distance.
    pub fn fly(&mut self, forward: f32, right: f32, up: f32) {
        let cam = self.camera();
        let step = self.distance;
        self.target += (forward as f64 * cam.forward + right as f64 * cam.right + up as f64 * DVec3::Y) * step;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn standard_orbit_reproduces_the_standard_camera() {
        let b = Aabb::new(Vec3::new(-1.0, 0.0, 2.0), Vec3::new(3.0, 1.0, 5.0));
        let (orbit, standard) = (OrbitCamera::standard(&b).camera(), Camera::standard(&b));
        assert!((orbit.eye - standard.eye).length() < 1e-9);
        assert!((orbit.forward - standard.forward).length() < 1e-9);
    }

    #[test]
    fn orbit_keeps_distance_and_pitch_limits() {
        let mut c = OrbitCamera::standard(&Aabb::new(Vec3::ZERO, Vec3::ONE));
        let d = (c.eye() - c.target).length();
        c.orbit(100.0, 1e6);
        assert!((c.pitch - PITCH_LIMIT).abs() < 1e-12);
        assert!(((c.eye() - c.target).length() - d).abs() < 1e-9);
        c.zoom(5.0);
        assert!(c.distance < d);
    }
}
