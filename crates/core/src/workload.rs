//! The standard workloads of `docs/workloads.md`: camera, ray sets, query points, and the raw
//! little-endian file formats for rays, points, hits and closest points.
//!
//! Everything derives from the mesh's vertex box, computed in f64 and rounded to f32, so that
//! other tools given the same mesh generate the same rays.

use std::path::Path;

use glam::{DVec3, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

use crate::accel::{Hit, PointHit};
use crate::geometry::{Aabb, Ray, Triangle};
use crate::output::FileError;

/// Seeds of the seeded workloads.
pub const DIFFUSE_SEED: u64 = 1;
/// Seed of the `random` ray set.
pub const RANDOM_SEED: u64 = 2;
/// Seed of the `points` set.
pub const POINTS_SEED: u64 = 3;

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye point.
    pub eye: DVec3,
    /// Unit view direction.
    pub forward: DVec3,
    /// Unit right vector.
    pub right: DVec3,
    /// Unit up vector of the image plane.
    pub up: DVec3,
    /// `tan(vertical fov / 2)`.
    pub tan_half_fov: f64,
}

impl Camera {
    /// Looking from `eye` at `target` with world up `up` and a vertical field of view in degrees.
    pub fn look_at(eye: DVec3, target: DVec3, up: DVec3, vfov_degrees: f64) -> Self {
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        Self { eye, forward, right, up, tan_half_fov: (vfov_degrees.to_radians() / 2.0).tan() }
    }

    /// The standard view of `docs/workloads.md` for a mesh with this vertex box.
    pub fn standard(bounds: &Aabb) -> Self {
        let (lo, hi) = (bounds.min.as_dvec3(), bounds.max.as_dvec3());
        let c = (lo + hi) / 2.0;
        let diag = (hi - lo).length();
        let eye = c + 1.35 * diag * DVec3::new(1.0, 0.6, 1.4).normalize();
        Self::look_at(eye, c, DVec3::Y, 45.0)
    }

    /// The ray through the centre of pixel (column `i`, row `j`, row 0 at the top) of a
    /// `width × height` image; pixels are square, the field of view is vertical.
    pub fn ray(&self, i: u32, j: u32, width: u32, height: u32) -> Ray {
        let aspect = width as f64 / height as f64;
        let sx = (2.0 * (i as f64 + 0.5) / width as f64 - 1.0) * self.tan_half_fov * aspect;
        let sy = (1.0 - 2.0 * (j as f64 + 0.5) / height as f64) * self.tan_half_fov;
        let d = (self.forward + sx * self.right + sy * self.up).normalize();
        Ray::new(self.eye.as_vec3(), d.as_vec3())
    }

    /// All rays of a `width × height` image, ray index `j · width + i`.
    pub fn rays(&self, width: u32, height: u32) -> Vec<Ray> {
        (0..height).flat_map(|j| (0..width).map(move |i| self.ray(i, j, width, height))).collect()
    }
}

/// The `primary` set at `width × height` (the standard is 1024 × 1024).
pub fn primary_rays(bounds: &Aabb, width: u32, height: u32) -> Vec<Ray> {
    Camera::standard(bounds).rays(width, height)
}

/// The `diffuse` set: for each primary ray that hit, in order, one cosine-weighted ray from the
/// hit point about the geometric normal facing the ray. `triangles` is indexed by primitive
/// index (all faces as loaded, so ids from the hits index it directly).
pub fn diffuse_rays(
    primary: &[Ray],
    hits: &[Option<Hit>],
    triangles: &[Triangle],
    bounds: &Aabb,
    seed: u64,
) -> Vec<Ray> {
    let diag = bounds.extent().as_dvec3().length();
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    primary
        .iter()
        .zip(hits)
        .filter_map(|(ray, hit)| hit.map(|h| (ray, h)))
        .map(|(ray, hit)| {
            let d = ray.direction.as_dvec3();
            let p = ray.origin.as_dvec3() + hit.t as f64 * d;
            let mut n = triangles[hit.prim as usize].normal().as_dvec3().normalize();
            if n.dot(d) > 0.0 {
                n = -n;
            }
            let origin = p + 1e-4 * diag * n;
            Ray::new(origin.as_vec3(), cosine_about(n, rng.random(), rng.random()).as_vec3())
        })
        .collect()
}

/// Cosine-weighted direction about the unit normal `n` (Malley's method) in the orthonormal
/// basis of Duff et al., "Building an Orthonormal Basis, Revisited" (JCGT 2017).
fn cosine_about(n: DVec3, u1: f64, u2: f64) -> DVec3 {
    let r = u1.sqrt();
    let phi = std::f64::consts::TAU * u2;
    let (x, y, z) = (r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt());
    let sign = 1.0f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let t = DVec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let s = DVec3::new(b, sign + n.y * n.y * a, -n.y);
    (x * t + y * s + z * n).normalize()
}

fn scaled_box(bounds: &Aabb, scale: f64) -> (DVec3, DVec3) {
    let (lo, hi) = (bounds.min.as_dvec3(), bounds.max.as_dvec3());
    let c = (lo + hi) / 2.0;
    (c - (hi - lo) * scale / 2.0, (hi - lo) * scale)
}

/// The `random` set: origins uniform in the box scaled by 1.5 about its centre, directions
/// uniform on the unit sphere.
pub fn random_rays(bounds: &Aabb, n: usize, seed: u64) -> Vec<Ray> {
    let (lo, size) = scaled_box(bounds, 1.5);
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let o = lo + size * DVec3::new(rng.random(), rng.random(), rng.random());
            let z: f64 = 2.0 * rng.random::<f64>() - 1.0;
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let r = (1.0 - z * z).max(0.0).sqrt();
            Ray::new(o.as_vec3(), DVec3::new(r * phi.cos(), r * phi.sin(), z).as_vec3())
        })
        .collect()
}

/// The `points` set: uniform in the box scaled by 1.2 about its centre.
pub fn random_points(bounds: &Aabb, n: usize, seed: u64) -> Vec<Vec3> {
    let (lo, size) = scaled_box(bounds, 1.2);
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    (0..n).map(|_| (lo + size * DVec3::new(rng.random(), rng.random(), rng.random())).as_vec3()).collect()
}

fn read_file(path: &Path) -> Result<Vec<u8>, FileError> {
    std::fs::read(path).map_err(|e| FileError::new(path, format!("cannot read: {e}")))
}

fn read_f32_records(path: &Path, floats: usize, what: &str) -> Result<Vec<f32>, FileError> {
    f32_records(path, &read_file(path)?, floats, what)
}

fn f32_records(path: &Path, bytes: &[u8], floats: usize, what: &str) -> Result<Vec<f32>, FileError> {
    let record = 4 * floats;
    if !bytes.len().is_multiple_of(record) {
        return Err(FileError::new(
            path,
            format!("{} bytes is not a whole number of {record}-byte {what} records", bytes.len()),
        ));
    }
    Ok(bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect())
}

/// Read a `.rays` file (6 × f32 per ray).
pub fn read_rays(path: &Path) -> Result<Vec<Ray>, FileError> {
    rays_from_bytes(path, &read_file(path)?)
}

/// [`read_rays`] on the file's bytes, already read (`path` names it in errors).
pub fn rays_from_bytes(path: &Path, bytes: &[u8]) -> Result<Vec<Ray>, FileError> {
    let f = f32_records(path, bytes, 6, "ray")?;
    Ok(f.chunks_exact(6).map(|r| Ray::new(Vec3::new(r[0], r[1], r[2]), Vec3::new(r[3], r[4], r[5]))).collect())
}

/// Rays no query can answer: a NaN or infinite component, or a zero direction. They come back
/// as misses; callers say how many there were. Returns the count and the first one's index.
pub fn unusable_rays(rays: &[Ray]) -> Option<(usize, usize)> {
    count_first(rays.iter().map(|r| !r.is_valid()))
}

/// Points with a NaN or infinite coordinate (answered with the empty-mesh marker): the count
/// and the first one's index.
pub fn unusable_points(points: &[Vec3]) -> Option<(usize, usize)> {
    count_first(points.iter().map(|p| !p.is_finite()))
}

fn count_first(bad: impl Iterator<Item = bool>) -> Option<(usize, usize)> {
    let (mut count, mut first) = (0, None);
    for (i, b) in bad.enumerate() {
        if b {
            count += 1;
            first.get_or_insert(i);
        }
    }
    first.map(|f| (count, f))
}

/// Read a `.points` file (3 × f32 per point).
pub fn read_points(path: &Path) -> Result<Vec<Vec3>, FileError> {
    points_from_bytes(path, &read_file(path)?)
}

/// [`read_points`] on the file's bytes, already read (`path` names it in errors).
pub fn points_from_bytes(path: &Path, bytes: &[u8]) -> Result<Vec<Vec3>, FileError> {
    let f = f32_records(path, bytes, 3, "point")?;
    Ok(f.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect())
}

/// Write little-endian words to `path`, whole or not at all.
fn write_words(path: &Path, words: impl Iterator<Item = [u8; 4]>) -> Result<(), FileError> {
    crate::output::write_whole(path, |w| words.into_iter().try_for_each(|word| w.write_all(&word)))
}

/// Write a `.rays` file.
pub fn write_rays(path: &Path, rays: &[Ray]) -> Result<(), FileError> {
    let floats = rays.iter().flat_map(|r| r.origin.to_array().into_iter().chain(r.direction.to_array()));
    write_words(path, floats.map(f32::to_le_bytes))
}

/// Write a `.points` file.
pub fn write_points(path: &Path, points: &[Vec3]) -> Result<(), FileError> {
    write_words(path, points.iter().flat_map(|p| p.to_array()).map(f32::to_le_bytes))
}

/// Write hits: t (+inf on a miss), primitive (0xFFFFFFFF on a miss), u, v.
pub fn write_hits(path: &Path, hits: &[Option<Hit>]) -> Result<(), FileError> {
    let words = hits.iter().flat_map(|h| match h {
        Some(h) => [h.t.to_le_bytes(), h.prim.to_le_bytes(), h.uv.x.to_le_bytes(), h.uv.y.to_le_bytes()],
        None => [f32::INFINITY.to_le_bytes(), u32::MAX.to_le_bytes(), 0f32.to_le_bytes(), 0f32.to_le_bytes()],
    });
    write_words(path, words)
}

/// Write closest points: x, y, z, distance, primitive (NaN point and 0xFFFFFFFF for an empty mesh).
pub fn write_closest(path: &Path, hits: &[Option<PointHit>]) -> Result<(), FileError> {
    let words = hits.iter().flat_map(|h| {
        let (p, d, prim) = h.map_or((Vec3::NAN, f32::INFINITY, u32::MAX), |h| (h.point, h.distance, h.prim));
        [p.x.to_le_bytes(), p.y.to_le_bytes(), p.z.to_le_bytes(), d.to_le_bytes(), prim.to_le_bytes()]
    });
    write_words(path, words)
}

/// Read hits written by [`write_hits`] (or another tool in the same format).
pub fn read_hits(path: &Path) -> Result<Vec<Option<Hit>>, FileError> {
    let f = read_f32_records(path, 4, "hit")?;
    Ok(f.chunks_exact(4)
        .map(|h| {
            let prim = h[1].to_bits();
            (prim != u32::MAX).then(|| Hit { t: h[0], prim, uv: glam::Vec2::new(h[2], h[3]) })
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_camera_looks_at_the_centre() {
        let b = Aabb::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let cam = Camera::standard(&b);
        assert!(((cam.eye.length()) - 1.35 * 12f64.sqrt()).abs() < 1e-9);
        // The centre pixel pair straddles the centre; the two middle rays are symmetric.
        let r = cam.ray(512, 512, 1024, 1024);
        assert!(r.direction.dot(-cam.eye.as_vec3().normalize()) > 0.9999);
        assert_eq!(primary_rays(&b, 8, 4).len(), 32);
    }

    #[test]
    fn random_sets_are_seeded_and_inside_their_boxes() {
        let b = Aabb::new(Vec3::ZERO, Vec3::ONE);
        assert_eq!(random_rays(&b, 10, 7), random_rays(&b, 10, 7));
        assert!(random_rays(&b, 1000, 7).iter().all(|r| (r.direction.length() - 1.0).abs() < 1e-5));
        let inside = Aabb::new(Vec3::splat(-0.1 - 1e-6), Vec3::splat(1.1 + 1e-6));
        assert!(random_points(&b, 1000, 3).iter().all(|p| inside.contains(*p)));
    }

    #[test]
    fn cosine_directions_face_the_normal() {
        for n in [DVec3::Z, -DVec3::Z, DVec3::X, DVec3::new(1.0, 2.0, -3.0).normalize()] {
            for k in 0..100 {
                let d = cosine_about(n, (k as f64 + 0.5) / 100.0, (k * 37 % 100) as f64 / 100.0);
                assert!(d.dot(n) >= 0.0 && (d.length() - 1.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn files_round_trip() {
        let dir = std::env::temp_dir().join(format!("rayscope-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let rays = random_rays(&Aabb::new(Vec3::ZERO, Vec3::ONE), 5, 1);
        write_rays(&dir.join("a.rays"), &rays).unwrap();
        assert_eq!(read_rays(&dir.join("a.rays")).unwrap(), rays);
        let hits = vec![Some(Hit { t: 1.5, prim: 3, uv: glam::Vec2::new(0.25, 0.5) }), None];
        write_hits(&dir.join("h"), &hits).unwrap();
        assert_eq!(read_hits(&dir.join("h")).unwrap(), hits);
        std::fs::write(dir.join("bad.rays"), [0u8; 25]).unwrap();
        let e = read_rays(&dir.join("bad.rays")).unwrap_err().to_string();
        assert!(e.contains("bad.rays") && e.contains("25 bytes"), "{e}");
        std::fs::remove_dir_all(dir).ok();
    }
}
