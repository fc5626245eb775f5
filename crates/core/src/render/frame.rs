//! A traced frame: each pixel's hit and the work its ray cost, from whichever tracer ran it.

use crate::accel::{Accel, Hit, QueryStats};
use crate::geometry::{Ray, Triangle};

use super::PixelCamera;

/// One pixel: the closest hit of its camera ray and the traversal's work.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// The closest hit, if any.
    pub hit: Option<Hit>,
    /// Nodes visited (k-d tree, BVH, octree) or cells walked (grid).
    pub nodes: u32,
    /// Primitives tested.
    pub prims: u32,
}

impl Sample {
    /// The sample of a CPU query with counters.
    pub fn from_cpu(hit: Option<Hit>, s: &QueryStats) -> Self {
        Self { hit, nodes: s.nodes_visited + s.cells_walked, prims: s.prims_tested }
    }
}

/// Every pixel of an image, row 0 at the top, index `y · width + x`.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The camera that shot it.
    pub camera: PixelCamera,
    /// One sample per pixel.
    pub samples: Vec<Sample>,
    /// Per pixel, whether the light is blocked (shaded mode only; empty otherwise).
    pub shadowed: Vec<bool>,
}

/// Where the light of the shaded mode comes from, relative to the camera: above, a little to
/// the left and behind the eye, so shadows fall visibly below and to the right.
pub fn light_direction(camera: &PixelCamera) -> glam::Vec3 {
    (0.8 * camera.up - 0.4 * camera.right - 0.45 * camera.forward).normalize()
}

impl Frame {
    /// Trace the camera's rays with the CPU structure, counting work.
    pub fn trace_cpu(accel: &dyn Accel, camera: PixelCamera) -> Self {
        let rays = camera.rays();
        let samples = accel.closest_hits_counted(&rays).into_iter().map(|(h, s)| Sample::from_cpu(h, &s)).collect();
        Self { camera, samples, shadowed: Vec::new() }
    }

    /// One shadow ray per lit-facing hit pixel, towards [`light_direction`], starting a little
    /// off the surface (`1e-4 · scale` along the normal facing the viewer, as the workload's
    /// diffuse rays do). `triangles` is indexed by mesh primitive id. Returns (pixel, ray).
    pub fn shadow_rays(&self, triangles: &[Triangle], scale: f32) -> Vec<(usize, Ray)> {
        let light = light_direction(&self.camera);
        let (w, h) = (self.camera.width, self.camera.height);
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = (y * w + x) as usize;
                let Some(hit) = self.samples[i].hit else { continue };
                let ray = self.camera.ray(x, y);
                let n = facing_normal(&triangles[hit.prim as usize], ray.direction);
                if n.dot(light) > 0.0 {
                    out.push((i, Ray::new(ray.at(hit.t) + n * (1e-4 * scale), light)));
                }
            }
        }
        out
    }

    /// Record which pixels' shadow rays (as from [`Self::shadow_rays`]) were blocked.
    pub fn set_shadows(&mut self, rays: &[(usize, Ray)], blocked: impl IntoIterator<Item = bool>) {
        self.shadowed = vec![false; self.samples.len()];
        for ((i, _), b) in rays.iter().zip(blocked) {
            self.shadowed[*i] = b;
        }
    }

    /// [`Self::trace_cpu`], then, when `shadows`, [`Self::shade_cpu`]: the CPU twin of the GPU
    /// crate's `render::trace_frame`.
    pub fn trace_cpu_shadowed(
        accel: &dyn Accel,
        camera: PixelCamera,
        triangles: &[Triangle],
        scale: f32,
        shadows: bool,
    ) -> Self {
        let mut frame = Self::trace_cpu(accel, camera);
        if shadows {
            frame.shade_cpu(accel, triangles, scale);
        }
        frame
    }

    /// Trace the shadow rays on the CPU (any hit).
    pub fn shade_cpu(&mut self, accel: &dyn Accel, triangles: &[Triangle], scale: f32) {
        let rays = self.shadow_rays(triangles, scale);
        let plain: Vec<Ray> = rays.iter().map(|r| r.1).collect();
        let blocked = accel.any_hits(&plain).into_iter().map(|h| h.is_some());
        self.set_shadows(&rays, blocked);
    }
}

/// The triangle's unit geometric normal, flipped to face against `dir` (towards the viewer).
pub fn facing_normal(tri: &Triangle, dir: glam::Vec3) -> glam::Vec3 {
    let n = (tri.v1 - tri.v0).cross(tri.v2 - tri.v0).normalize_or_zero();
    if n.dot(dir) > 0.0 { -n } else { n }
}
