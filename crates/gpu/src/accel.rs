//! A structure on the device with its kernels: the object callers trace with.

use std::collections::HashMap;
use std::sync::Arc;

use rayscope_core::geometry::UnitFrame;
use rayscope_core::select::{Structure, TriangleTest};

use crate::context::{GpuContext, GpuError};
use crate::kernels::Kernel;
use crate::shaders::{ENTRIES, Entry, Family, GpuLayout};
use crate::structure::GpuStructure;

/// A structure uploaded to the device, with the kernel of each entry point it supports (compiled
/// once per device and kind, see `kernels.rs`).
pub struct GpuAccel {
    pub(crate) structure: GpuStructure,
    pub(crate) group0: wgpu::BindGroup,
    pub(crate) pipelines: HashMap<Entry, Arc<Kernel>>,
    /// The triangle test its kernels run (the structure's).
    pub(crate) test: TriangleTest,
    /// The frame the structure was built in: queries enter it on the host, answers leave it.
    pub(crate) frame: UnitFrame,
}

impl GpuAccel {
    /// Upload `s`; its kernels come from the context's cache (compiled on first use).
    pub fn new(ctx: &GpuContext, s: &Structure) -> Result<Self, GpuError> {
        Self::new_in(ctx, s, UnitFrame::IDENTITY)
    }

    /// Upload `s`, built in `frame` ([`Structure::build_in_frame`]): rays and points are
    /// scaled into the frame before the kernels see them and the answers scaled back, so that
    /// a mesh modelled near 1e30 or 1e-30 traces like one near 1.
    pub fn new_in(ctx: &GpuContext, s: &Structure, frame: UnitFrame) -> Result<Self, GpuError> {
        Self::with_layout(ctx, s, frame, GpuLayout::default())
    }

    /// [`Self::new_in`] with a BVH's nodes in `layout` (ignored by the other structures).
    pub fn with_layout(ctx: &GpuContext, s: &Structure, frame: UnitFrame, layout: GpuLayout) -> Result<Self, GpuError> {
        let triangles = s.accel().stats().primitives;
        let structure = GpuStructure::upload(ctx, s, layout).map_err(|e| match e {
            GpuError::Limit(why) => {
                GpuError::Limit(format!("a mesh of {triangles} triangles in {}: {why}", s.accel().name()))
            }
            other => other,
        })?;
        let device = &ctx.device;
        let list = crate::bindings::group0(structure.kind, structure.layout);
        let bindings: Vec<wgpu::BindGroupEntry> = (list.iter().zip(&structure.buffers))
            .map(|(b, buffer)| wgpu::BindGroupEntry { binding: b.binding, resource: buffer.as_entire_binding() })
            .collect();
        let group0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("structure"),
            layout: &ctx.kernels.group0(device, structure.kind, structure.layout)?,
            entries: &bindings,
        });
        let mut pipelines = HashMap::new();
        for e in ENTRIES {
            if let Some(kernel) = ctx.kernels.get(device, structure.kind, structure.layout, e, s.test())? {
                pipelines.insert(e, kernel);
            }
        }
        Ok(Self { structure, group0, pipelines, test: s.test(), frame })
    }

    /// Which kernel family traverses it.
    pub fn kind(&self) -> Family {
        self.structure.kind
    }

    /// How its nodes lie in device memory.
    pub fn layout(&self) -> GpuLayout {
        self.structure.layout
    }

    /// The triangle test its ray kernels run.
    pub fn test(&self) -> TriangleTest {
        self.test
    }

    /// Bytes of the structure on the device.
    pub fn device_bytes(&self) -> u64 {
        self.structure.bytes
    }

    /// True when closest-point queries run on the device for this structure.
    pub fn has_points(&self) -> bool {
        self.pipelines.contains_key(&Entry::Points)
    }
}
