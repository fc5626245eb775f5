//! The flat BVH2 on the GPU: upload once, trace batches of rays with `shaders/bvh_trace.wgsl`.

use std::time::Instant;

use bytemuck::Pod;
use glam::Vec2;
use rayscope_core::accel::Hit;
use rayscope_core::accel::bvh::BvhAccel;
use rayscope_core::geometry::{Ray, Triangle};
use wgpu::util::DeviceExt;

use crate::context::{GpuContext, GpuError};
use crate::layout::{BvhNode, GpuHit, GpuRay, GpuTriangle, Params};
use crate::shaders;

const WORKGROUP: u32 = 64;

/// Results of one batch.
#[derive(Clone, Debug, Default)]
pub struct GpuTrace {
    /// One answer per ray.
    pub hits: Vec<Option<Hit>>,
    /// Per ray: nodes visited and primitives tested, counted as the CPU counts them.
    pub counters: Vec<[u32; 2]>,
    /// Wall time of upload, dispatch and readback, in seconds.
    pub seconds: f64,
}

/// A BVH uploaded to the device, with its pipeline.
pub struct GpuBvh {
    nodes: wgpu::Buffer,
    triangles: wgpu::Buffer,
    ids: wgpu::Buffer,
    node_count: u32,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

fn storage<T: Pod>(ctx: &GpuContext, what: &str, data: &[T], dummy: T) -> Result<wgpu::Buffer, GpuError> {
    let one = [dummy];
    let data: &[T] = if data.is_empty() { &one } else { data };
    let bytes: &[u8] = bytemuck::cast_slice(data);
    ctx.check_buffer(what, bytes.len() as u64)?;
    Ok(ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(what),
        contents: bytes,
        usage: wgpu::BufferUsages::STORAGE,
    }))
}

impl GpuBvh {
    /// Upload the nodes, the triangles in leaf order and their mesh ids.
    pub fn new(ctx: &GpuContext, bvh: &BvhAccel<Triangle>) -> Result<Self, GpuError> {
        let tris: Vec<GpuTriangle> = bvh.primitives().iter().map(GpuTriangle::from).collect();
        let nodes = storage(ctx, "BVH nodes", &bvh.bvh().nodes, BvhNode::default())?;
        let triangles = storage(ctx, "triangles", &tris, GpuTriangle::default())?;
        let ids = storage(ctx, "primitive ids", bvh.ids(), 0u32)?;
        let source =
            shaders::kernels().into_iter().find(|(n, _)| *n == "bvh_trace.wgsl").map(|(_, s)| s).unwrap_or_default();
        shaders::validate("bvh_trace.wgsl", &source).map_err(GpuError::Shader)?;
        let module = ctx.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("bvh_trace.wgsl"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty,
            count: None,
        };
        let buffer = |read_only| wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let uniform = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let layout = ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("bvh_trace"),
            entries: &[
                entry(0, buffer(true)),
                entry(1, buffer(true)),
                entry(2, buffer(true)),
                entry(3, buffer(true)),
                entry(4, buffer(false)),
                entry(5, buffer(false)),
                entry(6, uniform),
            ],
        });
        let pipeline_layout = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("bvh_trace"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = ctx.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("bvh_trace"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("trace"),
            compilation_options: Default::default(),
            cache: None,
        });
        Ok(Self { nodes, triangles, ids, node_count: bvh.bvh().nodes.len() as u32, pipeline, layout })
    }

    /// Trace `rays` (closest hit, or any hit), in as many dispatches as the device's
    /// workgroup-count limit needs.
    pub fn trace(&self, ctx: &GpuContext, rays: &[Ray], any_hit: bool) -> Result<GpuTrace, GpuError> {
        let start = Instant::now();
        let per_dispatch = (ctx.limits.max_compute_workgroups_per_dimension as usize * WORKGROUP as usize).max(1);
        let mut out = GpuTrace::default();
        for chunk in rays.chunks(per_dispatch) {
            let (hits, counters) = self.trace_chunk(ctx, chunk, any_hit)?;
            out.hits.extend(
                hits.iter()
                    .map(|h| (h.prim != u32::MAX).then(|| Hit { t: h.t, prim: h.prim, uv: Vec2::new(h.u, h.v) })),
            );
            out.counters.extend(counters);
        }
        out.seconds = start.elapsed().as_secs_f64();
        Ok(out)
    }

    fn trace_chunk(
        &self,
        ctx: &GpuContext,
        rays: &[Ray],
        any_hit: bool,
    ) -> Result<(Vec<GpuHit>, Vec<[u32; 2]>), GpuError> {
        if rays.is_empty() {
            return Ok((Vec::new(), Vec::new()));
        }
        let device = &ctx.device;
        let gpu_rays: Vec<GpuRay> = rays.iter().map(GpuRay::from).collect();
        let ray_buf = storage(ctx, "rays", &gpu_rays, GpuRay::default())?;
        let hit_bytes = (rays.len() * size_of::<GpuHit>()) as u64;
        let counter_bytes = (rays.len() * 8) as u64;
        ctx.check_buffer("hits", hit_bytes)?;
        let out_buffer = |label, size, usage| {
            device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
        };
        let storage_out = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
        let readback = wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST;
        let hits = out_buffer("hits", hit_bytes, storage_out);
        let counters = out_buffer("counters", counter_bytes, storage_out);
        let hits_read = out_buffer("hits readback", hit_bytes, readback);
        let counters_read = out_buffer("counters readback", counter_bytes, readback);
        let params =
            Params { ray_count: rays.len() as u32, any_hit: any_hit as u32, node_count: self.node_count, pad: 0 };
        let params = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let buffers = [&self.nodes, &self.triangles, &self.ids, &ray_buf, &hits, &counters, &params];
        let entries: Vec<wgpu::BindGroupEntry> = buffers
            .iter()
            .enumerate()
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("bvh_trace"),
            layout: &self.layout,
            entries: &entries,
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bvh_trace") });
        {
            let mut pass = encoder
                .begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("bvh_trace"), timestamp_writes: None });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups((rays.len() as u32).div_ceil(WORKGROUP), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&hits, 0, &hits_read, 0, hit_bytes);
        encoder.copy_buffer_to_buffer(&counters, 0, &counters_read, 0, counter_bytes);
        ctx.queue.submit([encoder.finish()]);
        let hits: Vec<GpuHit> = read(ctx, &hits_read)?;
        let counters: Vec<[u32; 2]> = read(ctx, &counters_read)?;
        Ok((hits, counters))
    }
}

/// Map a readback buffer and copy it out.
fn read<T: Pod>(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<T>, GpuError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| GpuError::Device(e.to_string()))?;
    rx.recv().map_err(|e| GpuError::Device(e.to_string()))?.map_err(|e| GpuError::Device(e.to_string()))?;
    let data = slice.get_mapped_range().map_err(|e| GpuError::Device(e.to_string()))?;
    let out = bytemuck::cast_slice(&data).to_vec();
    drop(data);
    buffer.unmap();
    Ok(out)
}
