//! Buffer helpers: uploads checked against the device's limits, and readback.

use bytemuck::Pod;
use wgpu::util::DeviceExt;

use crate::context::{GpuContext, GpuError};

/// A read-only storage buffer with `data` (one `dummy` element when empty: WebGPU has no empty
/// bindings), refused plainly when it exceeds the device's per-buffer limits.
pub fn storage<T: Pod>(ctx: &GpuContext, what: &str, data: &[T], dummy: T) -> Result<wgpu::Buffer, GpuError> {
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

/// A uniform buffer holding `value`.
pub fn uniform<T: Pod>(ctx: &GpuContext, what: &str, value: &T) -> wgpu::Buffer {
    ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(what),
        contents: bytemuck::bytes_of(value),
        usage: wgpu::BufferUsages::UNIFORM,
    })
}

/// A kernel output of `bytes` and the mappable buffer it is copied to.
pub struct Output {
    /// Written by the kernel.
    pub storage: wgpu::Buffer,
    /// Read by the host.
    pub readback: wgpu::Buffer,
    /// Size in bytes.
    pub bytes: u64,
}

impl Output {
    /// Allocate an output of `bytes` (checked against the limits).
    pub fn new(ctx: &GpuContext, what: &str, bytes: u64) -> Result<Self, GpuError> {
        ctx.check_buffer(what, bytes)?;
        let make = |usage| {
            ctx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(what),
                size: bytes.max(16),
                usage,
                mapped_at_creation: false,
            })
        };
        Ok(Self {
            storage: make(wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC),
            readback: make(wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST),
            bytes: bytes.max(16),
        })
    }

    /// Queue the copy to the readback buffer.
    pub fn copy(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_buffer_to_buffer(&self.storage, 0, &self.readback, 0, self.bytes);
    }

    /// Wait for the device and read the first `n` elements.
    pub fn read<T: Pod>(&self, ctx: &GpuContext, n: usize) -> Result<Vec<T>, GpuError> {
        let mut all: Vec<T> = read(ctx, &self.readback)?;
        all.truncate(n);
        Ok(all)
    }
}

/// Map a readback buffer, wait for it and copy it out.
pub fn read<T: Pod>(ctx: &GpuContext, buffer: &wgpu::Buffer) -> Result<Vec<T>, GpuError> {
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
