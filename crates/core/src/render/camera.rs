//! The pinhole camera as images use it: in f32, with a formula the GPU camera kernel
//! (`shaders/entry_camera.wgsl`) repeats operation for operation, so that the CPU and GPU
//! renderers shoot the same rays.

use glam::{DVec3, Vec3};

use crate::geometry::Ray;
use crate::workload::Camera;

/// Pixel rays of a `width × height` image seen through a [`Camera`].
///
/// The ray through pixel (x, y), row 0 at the top, starts at `eye` with direction
/// `forward + sx·right + sy·up`, `sx = (2x + 1)·sx_scale - sx_bias`,
/// `sy = sy_bias - (2y + 1)·sy_scale`. It is not normalised (no square root or division to round
/// differently on a device), so t is measured in units of its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PixelCamera {
    /// Eye point.
    pub eye: Vec3,
    /// Unit view direction.
    pub forward: Vec3,
    /// Unit right vector.
    pub right: Vec3,
    /// Unit up vector of the image plane.
    pub up: Vec3,
    /// `tan(fov/2)·aspect / width`.
    pub sx_scale: f32,
    /// `tan(fov/2)·aspect`.
    pub sx_bias: f32,
    /// `tan(fov/2) / height`.
    pub sy_scale: f32,
    /// `tan(fov/2)`.
    pub sy_bias: f32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl PixelCamera {
    /// The camera's rays for a `width × height` image (square pixels, vertical field of view).
    pub fn new(camera: &Camera, width: u32, height: u32) -> Self {
        let (w, h) = (width.max(1) as f64, height.max(1) as f64);
        let tan = camera.tan_half_fov;
        Self {
            eye: camera.eye.as_vec3(),
            forward: camera.forward.as_vec3(),
            right: camera.right.as_vec3(),
            up: camera.up.as_vec3(),
            sx_scale: (tan * w / h / w) as f32,
            sx_bias: (tan * w / h) as f32,
            sy_scale: (tan / h) as f32,
            sy_bias: tan as f32,
            width,
            height,
        }
    }

    /// The ray through the centre of pixel (x, y).
    pub fn ray(&self, x: u32, y: u32) -> Ray {
        let sx = (2 * x + 1) as f32 * self.sx_scale - self.sx_bias;
        let sy = self.sy_bias - (2 * y + 1) as f32 * self.sy_scale;
        Ray::new(self.eye, self.forward + self.right * sx + self.up * sy)
    }

    /// Every pixel's ray, index `y · width + x`.
    pub fn rays(&self) -> Vec<Ray> {
        self.row_rays(0..self.height)
    }

    /// The rays of rows `rows`, index `(y - rows.start) · width + x`.
    pub fn row_rays(&self, rows: std::ops::Range<u32>) -> Vec<Ray> {
        rows.flat_map(|y| (0..self.width).map(move |x| self.ray(x, y))).collect()
    }
}

/// Parse `eye,target,up,fov` (ten comma-separated numbers: three points and the vertical field
/// of view in degrees) into a camera.
pub fn parse_camera(text: &str) -> Result<Camera, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>().map_err(|_| format!("'{s}' is not a number")))
        .collect::<Result<_, _>>()
        .map_err(|e| format!("--camera {text}: {e}"))?;
    if v.len() != 10 || v.iter().any(|x| !x.is_finite()) {
        return Err(format!("--camera {text}: expected eye,target,up,fov: ten finite numbers"));
    }
    let (eye, target, up) = (DVec3::new(v[0], v[1], v[2]), DVec3::new(v[3], v[4], v[5]), DVec3::new(v[6], v[7], v[8]));
    let forward = target - eye;
    if forward.length_squared() == 0.0 || forward.cross(up).length_squared() == 0.0 {
        return Err(format!("--camera {text}: eye equals target, or up is parallel to the view"));
    }
    if !(v[9] > 0.0 && v[9] < 180.0) {
        return Err(format!("--camera {text}: the field of view must be between 0 and 180 degrees"));
    }
    Ok(Camera::look_at(eye, target, up, v[9]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aabb;

    #[test]
    fn centre_ray_points_at_the_target() {
        let cam = Camera::standard(&Aabb::new(Vec3::ZERO, Vec3::ONE));
        let pc = PixelCamera::new(&cam, 2, 2);
        // The four central pixels are symmetric about the view direction.
        let sum: Vec3 = (0..2).flat_map(|y| (0..2).map(move |x| (x, y))).map(|(x, y)| pc.ray(x, y).direction).sum();
        assert!((sum / 4.0 - pc.forward).length() < 1e-6);
    }

    #[test]
    fn camera_strings() {
        let cam = parse_camera("0,0,5, 0,0,0, 0,1,0, 60").unwrap();
        assert!((cam.forward - DVec3::NEG_Z).length() < 1e-12);
        assert!(parse_camera("0,0,5,0,0,0,0,1,0").is_err());
        assert!(parse_camera("0,0,0,0,0,0,0,1,0,60").is_err());
        assert!(parse_camera("0,0,5,0,0,0,1,0,0,60").is_ok());
        assert!(parse_camera("0,0,5,0,0,0,0,0,1,60").is_err());
        assert!(parse_camera("0,0,5,0,0,0,0,0,-1,200").is_err());
        assert!(parse_camera("a,0,5,0,0,0,0,0,1,60").is_err());
    }
}
