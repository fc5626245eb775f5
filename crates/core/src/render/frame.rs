//! A traced frame: each pixel's hit and the work its ray cost, from whichever tracer ran it.

use std::ops::Range;

use crate::accel::{Accel, Hit, QueryStats};
use crate::geometry::{Ray, Triangle};
use crate::shape::Shape;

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
    pub fn shadow_rays<S: Surfaces + ?Sized>(&self, triangles: &S, scale: f32) -> Vec<(usize, Ray)> {
        self.shadow_rays_in(0..self.camera.height, triangles, scale)
    }

    /// [`Self::shadow_rays`] of the pixels in rows `rows` only.
    pub fn shadow_rays_in<S: Surfaces + ?Sized>(
        &self,
        rows: Range<u32>,
        triangles: &S,
        scale: f32,
    ) -> Vec<(usize, Ray)> {
        let light = light_direction(&self.camera);
        let w = self.camera.width;
        let mut out = Vec::new();
        for y in rows {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if let Some(ray) = shadow_ray(&self.camera, x, y, &self.samples[i], triangles, scale, light) {
                    out.push((i, ray));
                }
            }
        }
        out
    }

    /// Record which pixels' shadow rays (as from [`Self::shadow_rays`]) were blocked.
    pub fn set_shadows(&mut self, rays: &[(usize, Ray)], blocked: impl IntoIterator<Item = bool>) {
        self.shadowed = vec![false; self.samples.len()];
        self.mark_shadows(rays, blocked);
    }

    /// [`Self::set_shadows`] for some pixels, leaving the others as they are (a frame traced
    /// band by band).
    pub fn mark_shadows(&mut self, rays: &[(usize, Ray)], blocked: impl IntoIterator<Item = bool>) {
        self.shadowed.resize(self.samples.len(), false);
        for ((i, _), b) in rays.iter().zip(blocked) {
            self.shadowed[*i] = b;
        }
    }

    /// A frame with nothing traced yet (every pixel a miss with no work): filled band by band
    /// by [`Self::trace_rows_cpu`] or another tracer.
    pub fn untraced(camera: PixelCamera) -> Self {
        Self::untraced_in(camera, Vec::new())
    }

    /// [`Self::untraced`] in the memory of `samples` (a finished frame's, handed back): a
    /// viewer tracing frame after frame reuses its buffers instead of faulting in new ones.
    pub fn untraced_in(camera: PixelCamera, mut samples: Vec<Sample>) -> Self {
        let n = camera.width as usize * camera.height as usize;
        samples.clear();
        samples.resize(n, Sample::default());
        Self { camera, samples, shadowed: Vec::new() }
    }

    /// Trace the pixels of rows `rows` on the CPU, counting work, and when `shadows` their
    /// shadow rays: the same samples [`Self::trace_cpu_shadowed`] gives those rows. Returns
    /// the rays traced, primary and shadow.
    ///
    /// Rows are traced in parallel straight into the frame, each ray made where it is traced:
    /// no ray or result lists. On a 2-core VM those lists (some 70 MB for a 715x720 frame
    /// with shadows) were faulted in page by page on every frame, which took longer than the
    /// tracing.
    pub fn trace_rows_cpu<S: Surfaces + ?Sized>(
        &mut self,
        accel: &dyn Accel,
        rows: Range<u32>,
        triangles: &S,
        scale: f32,
        shadows: bool,
    ) -> usize {
        use rayon::prelude::*;
        let camera = self.camera;
        let w = camera.width as usize;
        let span = rows.start as usize * w..rows.end as usize * w;
        self.samples[span.clone()].par_chunks_mut(w).zip(rows.clone()).for_each(|(out, y)| {
            for (x, slot) in out.iter_mut().enumerate() {
                let mut s = QueryStats::default();
                let hit = accel.closest_hit_counted(&camera.ray(x as u32, y), &mut s);
                *slot = Sample::from_cpu(hit, &s);
            }
        });
        let primary = span.len();
        if !shadows {
            return primary;
        }
        let light = light_direction(&camera);
        self.shadowed.resize(self.samples.len(), false);
        let samples = &self.samples[span.clone()];
        let shadow: usize = (self.shadowed[span].par_chunks_mut(w).zip(samples.par_chunks(w)).zip(rows))
            .map(|((out, row), y)| {
                let mut traced = 0;
                for (x, (blocked, sample)) in out.iter_mut().zip(row).enumerate() {
                    *blocked = false;
                    let Some(ray) = shadow_ray(&camera, x as u32, y, sample, triangles, scale, light) else {
                        continue;
                    };
                    *blocked = accel.any_hit(&ray).is_some();
                    traced += 1;
                }
                traced
            })
            .sum();
        primary + shadow
    }

    /// The first `rows` rows as a frame of their own (same rays, an image `rows` high): what
    /// a frame traced band by band can show so far.
    pub fn top_rows(&self, rows: u32) -> Self {
        let rows = rows.min(self.camera.height);
        let n = (rows * self.camera.width) as usize;
        let camera = PixelCamera { height: rows, ..self.camera };
        let shadowed = self.shadowed.get(..n).map_or_else(Vec::new, <[bool]>::to_vec);
        Self { camera, samples: self.samples[..n].to_vec(), shadowed }
    }

    /// [`Self::trace_cpu`], then, when `shadows`, [`Self::shade_cpu`]: the CPU twin of the GPU
    /// crate's `render::trace_frame`.
    pub fn trace_cpu_shadowed<S: Surfaces + ?Sized>(
        accel: &dyn Accel,
        camera: PixelCamera,
        triangles: &S,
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
    pub fn shade_cpu<S: Surfaces + ?Sized>(&mut self, accel: &dyn Accel, triangles: &S, scale: f32) {
        let rays = self.shadow_rays(triangles, scale);
        let plain: Vec<Ray> = rays.iter().map(|r| r.1).collect();
        let blocked = accel.any_hits(&plain).into_iter().map(|h| h.is_some());
        self.set_shadows(&rays, blocked);
    }
}

impl Frame {
    /// The shadow ray the shaded mode traces for pixel (x, y), if it traces one (the pixel
    /// hit a surface facing the light), for showing it on its own.
    pub fn shadow_ray_of<S: Surfaces + ?Sized>(&self, x: u32, y: u32, triangles: &S, scale: f32) -> Option<Ray> {
        let sample = self.samples.get((y * self.camera.width + x) as usize)?;
        shadow_ray(&self.camera, x, y, sample, triangles, scale, light_direction(&self.camera))
    }
}

/// The shadow ray of pixel (x, y) whose camera ray found `sample`: from just off the hit
/// towards `light`, if the hit surface faces the light (see [`Frame::shadow_rays`]).
fn shadow_ray<S: Surfaces + ?Sized>(
    camera: &PixelCamera,
    x: u32,
    y: u32,
    sample: &Sample,
    triangles: &S,
    scale: f32,
    light: glam::Vec3,
) -> Option<Ray> {
    let hit = sample.hit?;
    let ray = camera.ray(x, y);
    let n = triangles.facing_normal(hit.prim, ray.at(hit.t), ray.direction);
    (n.dot(light) > 0.0).then(|| Ray::new(ray.at(hit.t) + n * (1e-4 * scale), light))
}

/// What shading and shadow rays need of the primitives a frame hit, by primitive id: the
/// surface normal at a point. Implemented for triangle lists and for mixed [`Shape`] lists.
pub trait Surfaces: Sync {
    /// The unit geometric normal of primitive `prim` at `p` (either orientation).
    fn normal(&self, prim: u32, p: glam::Vec3) -> glam::Vec3;

    /// [`Self::normal`] flipped to face against `dir` (towards the viewer).
    fn facing_normal(&self, prim: u32, p: glam::Vec3, dir: glam::Vec3) -> glam::Vec3 {
        let n = self.normal(prim, p);
        if n.dot(dir) > 0.0 { -n } else { n }
    }
}

impl Surfaces for [Triangle] {
    fn normal(&self, prim: u32, _: glam::Vec3) -> glam::Vec3 {
        let t = &self[prim as usize];
        (t.v1 - t.v0).cross(t.v2 - t.v0).normalize_or_zero()
    }
}

impl Surfaces for [Shape] {
    fn normal(&self, prim: u32, p: glam::Vec3) -> glam::Vec3 {
        self[prim as usize].normal_at(p)
    }
}

impl<P: Sync> Surfaces for Vec<P>
where
    [P]: Surfaces,
{
    fn normal(&self, prim: u32, p: glam::Vec3) -> glam::Vec3 {
        self.as_slice().normal(prim, p)
    }
}

/// The triangle's unit geometric normal, flipped to face against `dir` (towards the viewer).
pub fn facing_normal(tri: &Triangle, dir: glam::Vec3) -> glam::Vec3 {
    let n = (tri.v1 - tri.v0).cross(tri.v2 - tri.v0).normalize_or_zero();
    if n.dot(dir) > 0.0 { -n } else { n }
}
