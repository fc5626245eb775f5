//! Batches on a [`GpuAccel`]: rays from a buffer, camera rays made on the device, closest
//! points. Batches larger than one dispatch or one buffer allows are split; each part is timed
//! with timestamp queries where the device has them.

use glam::{Vec2, Vec3};
use rayscope_core::accel::{Hit, PointHit};
use rayscope_core::geometry::{self, Ray, UnitFrame};
use rayscope_core::render::{Frame, PixelCamera, Sample};

use crate::accel::GpuAccel;
use crate::buffers::{Output, read, storage, uniform};
use crate::context::{GpuContext, GpuError};
use crate::layout::{GpuCamera, GpuCounters, GpuHit, GpuPointResult, GpuRay, Query};
use crate::shaders::Entry;

/// How long the device worked on a batch.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timing {
    /// Wall time of upload, dispatch and readback, in seconds.
    pub wall_s: f64,
    /// Time between the compute passes' timestamps, summed, when the device has them.
    pub kernel_s: Option<f64>,
}

impl Timing {
    /// The kernel time if measured, else the wall time, and which it is.
    pub fn best(&self) -> (f64, &'static str) {
        match self.kernel_s {
            Some(k) => (k, "gpu-timestamps"),
            None => (self.wall_s, "wall-clock"),
        }
    }

    /// A batch of parts: kernel time only when every part was timed.
    fn total(wall_s: f64, parts: &[Option<f64>]) -> Self {
        Self { wall_s, kernel_s: parts.iter().copied().sum() }
    }
}

/// Results of a ray batch.
#[derive(Clone, Debug, Default)]
pub struct GpuTrace {
    /// One answer per ray.
    pub hits: Vec<Option<Hit>>,
    /// Per ray: the work its kernel counted ([`GpuCounters`]).
    pub counters: Vec<GpuCounters>,
    /// Time taken.
    pub timing: Timing,
}

/// Results of a closest-point batch.
#[derive(Clone, Debug, Default)]
pub struct GpuPoints {
    /// One answer per point.
    pub hits: Vec<Option<PointHit>>,
    /// Per point: nodes visited, primitives measured and memory work ([`GpuCounters`]).
    pub counters: Vec<GpuCounters>,
    /// Time taken.
    pub timing: Timing,
}

/// What one dispatch returns: results, counters, kernel seconds if timed.
type Dispatched<T> = (Vec<T>, Vec<GpuCounters>, Option<f64>);

const WORKGROUP: usize = 64;

impl GpuAccel {
    /// Closest hits (or any hits) of `rays`.
    pub fn trace(&self, ctx: &GpuContext, rays: &[Ray], any_hit: bool) -> Result<GpuTrace, GpuError> {
        let start = std::time::Instant::now();
        let per_dispatch = ctx.limits.max_compute_workgroups_per_dimension as usize * WORKGROUP;
        let chunk = per_dispatch.min(ctx.max_elements(size_of::<GpuRay>().max(size_of::<GpuHit>()))).max(1);
        let mut out = GpuTrace::default();
        let mut kernel = Vec::new();
        for part in rays.chunks(chunk) {
            let local: Vec<(Ray, i32)> = part.iter().map(|r| self.frame.ray_in(r)).collect();
            let gpu: Vec<GpuRay> = local.iter().map(|(r, _)| GpuRay::from(r)).collect();
            let input = storage(ctx, "rays", &gpu, GpuRay::default())?;
            let query = Query { count: part.len() as u32, any_hit: any_hit as u32, width: 0, height: 0 };
            let groups = [part.len().div_ceil(WORKGROUP) as u32, 1];
            let (hits, counters, k) = self.dispatch::<GpuHit>(ctx, Entry::Rays, &input, query, groups, part.len())?;
            out.hits.extend(hits.iter().zip(&local).map(|(h, (_, k))| to_hit(h).map(|h| t_out(h, *k))));
            out.counters.extend(counters);
            kernel.push(k);
        }
        out.timing = Timing::total(start.elapsed().as_secs_f64(), &kernel);
        Ok(out)
    }

    /// Trace a camera's image, its rays made on the device: the frame the renderers shade.
    pub fn trace_camera(&self, ctx: &GpuContext, camera: &PixelCamera) -> Result<(Frame, Timing), GpuError> {
        let start = std::time::Instant::now();
        let (w, h) = (camera.width, camera.height);
        let n = (w as usize) * (h as usize);
        let max_side = ctx.limits.max_compute_workgroups_per_dimension * 8;
        if w > max_side || h > max_side || n > ctx.max_elements(size_of::<GpuHit>()) {
            return Err(GpuError::Limit(format!("a {w}x{h} image exceeds this adapter's dispatch or buffer limits")));
        }
        let cam = GpuCamera {
            eye: self.frame.point_in(camera.eye).into(),
            sx_scale: camera.sx_scale,
            forward: camera.forward.into(),
            sx_bias: camera.sx_bias,
            right: camera.right.into(),
            sy_scale: camera.sy_scale,
            up: camera.up.into(),
            sy_bias: camera.sy_bias,
        };
        let input = uniform(ctx, "camera", &cam);
        let query = Query { count: n as u32, any_hit: 0, width: w, height: h };
        let (hits, counters, k) =
            self.dispatch::<GpuHit>(ctx, Entry::Camera, &input, query, [w.div_ceil(8), h.div_ceil(8)], n)?;
        // The camera's directions are not rescaled: t leaves the frame as a length does.
        let to_t = -self.frame.exponent;
        let samples = (hits.iter().zip(&counters))
            .map(|(hit, c)| Sample { hit: to_hit(hit).map(|h| t_out(h, to_t)), nodes: c.visited, prims: c.tested })
            .collect();
        let timing = Timing { wall_s: start.elapsed().as_secs_f64(), kernel_s: k };
        Ok((Frame { camera: *camera, samples, shadowed: Vec::new() }, timing))
    }

    /// Closest points on the mesh (BVH structures; others say so).
    pub fn closest_points(&self, ctx: &GpuContext, points: &[Vec3]) -> Result<GpuPoints, GpuError> {
        if !self.has_points() && self.kind() == crate::shaders::Family::Bvh {
            return Err(GpuError::Unsupported(format!(
                "closest points have no GPU kernel on the {} layout yet; use --gpu-layout bvh2, or drop --gpu to answer them on the CPU",
                self.layout().name()
            )));
        }
        if !self.has_points() {
            return Err(GpuError::Unsupported(format!(
                "closest points have a GPU kernel for the BVH structures only, not the {}; drop --gpu to answer them on the CPU",
                self.kind().label()
            )));
        }
        let start = std::time::Instant::now();
        let per_dispatch = ctx.limits.max_compute_workgroups_per_dimension as usize * WORKGROUP;
        let chunk = per_dispatch.min(ctx.max_elements(16)).max(1);
        let mut out = GpuPoints::default();
        let mut kernel = Vec::new();
        for part in points.chunks(chunk) {
            let gpu: Vec<[f32; 4]> = part.iter().map(|&p| self.frame.point_in(p).extend(0.0).to_array()).collect();
            let input = storage(ctx, "points", &gpu, [0.0; 4])?;
            let query = Query { count: part.len() as u32, any_hit: 0, width: 0, height: 0 };
            let groups = [part.len().div_ceil(WORKGROUP) as u32, 1];
            let (results, counters, k) =
                self.dispatch::<GpuPointResult>(ctx, Entry::Points, &input, query, groups, part.len())?;
            // Non-finite points have no answer on the CPU either.
            out.hits.extend(results.iter().zip(part).map(|(r, p)| {
                let point = self.frame.point_out(Vec3::from_array(r.point));
                (r.prim != u32::MAX && p.is_finite()).then(|| PointHit {
                    point,
                    distance: geometry::distance(point, *p),
                    prim: r.prim,
                })
            }));
            out.counters.extend(counters);
            kernel.push(k);
        }
        out.timing = Timing::total(start.elapsed().as_secs_f64(), &kernel);
        Ok(out)
    }

    /// One dispatch of `entry` over `groups` workgroups; returns the `n` results, the counters
    /// and the kernel time if the device measures it.
    fn dispatch<T: bytemuck::Pod>(
        &self,
        ctx: &GpuContext,
        entry: Entry,
        input: &wgpu::Buffer,
        query: Query,
        groups: [u32; 2],
        n: usize,
    ) -> Result<Dispatched<T>, GpuError> {
        let device = &ctx.device;
        let kernel = &self.pipelines[&entry];
        let (pipeline, layout) = (&kernel.pipeline, &kernel.group1);
        let results = Output::new(ctx, "results", (n * size_of::<T>()) as u64)?;
        let counters = Output::new(ctx, "counters", (n * size_of::<GpuCounters>()) as u64)?;
        let query_buf = uniform(ctx, "query", &query);
        let buffers = [input, &results.storage, &counters.storage, &query_buf];
        let entries: Vec<wgpu::BindGroupEntry> = (buffers.iter().enumerate())
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let group1 = device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout, entries: &entries });
        let timer = ctx.timestamps.then(|| Timer::new(ctx));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("rayscope") });
        {
            let timestamp_writes = timer.as_ref().map(|t| wgpu::ComputePassTimestampWrites {
                query_set: &t.set,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: None, timestamp_writes });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, &self.group0, &[]);
            pass.set_bind_group(1, &group1, &[]);
            pass.dispatch_workgroups(groups[0], groups[1], 1);
        }
        results.copy(&mut encoder);
        counters.copy(&mut encoder);
        if let Some(t) = &timer {
            t.resolve(&mut encoder);
        }
        ctx.queue.submit([encoder.finish()]);
        let values = results.read::<T>(ctx, n)?;
        let counts = counters.read::<GpuCounters>(ctx, n)?;
        ctx.check()?;
        let kernel = match &timer {
            Some(t) => Some(t.seconds(ctx)?),
            None => None,
        };
        Ok((values, counts, kernel))
    }
}

/// A hit of the frame with `t` in world units (`k` as in [`UnitFrame::ray_in`]).
fn t_out(h: Hit, k: i32) -> Hit {
    Hit { t: UnitFrame::t_out(h.t, k), ..h }
}

fn to_hit(h: &GpuHit) -> Option<Hit> {
    (h.prim != u32::MAX).then(|| Hit { t: h.t, prim: h.prim, uv: Vec2::new(h.u, h.v) })
}

/// Two timestamps around a compute pass.
struct Timer {
    set: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    readback: wgpu::Buffer,
}

impl Timer {
    fn new(ctx: &GpuContext) -> Self {
        let set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass time"),
            ty: wgpu::QueryType::Timestamp,
            count: 2,
        });
        let buffer = |usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Self {
            set,
            resolved: buffer(wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC),
            readback: buffer(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
        }
    }

    fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.set, 0..2, &self.resolved, 0);
        encoder.copy_buffer_to_buffer(&self.resolved, 0, &self.readback, 0, 16);
    }

    fn seconds(&self, ctx: &GpuContext) -> Result<f64, GpuError> {
        let ticks: Vec<u64> = read(ctx, &self.readback)?;
        let period_ns = ctx.queue.get_timestamp_period() as f64;
        Ok(ticks[1].saturating_sub(ticks[0]) as f64 * period_ns * 1e-9)
    }
}
