//! A structure on the device with its compiled kernels: the object callers trace with.

use std::collections::HashMap;

use rayscope_core::select::Structure;

use crate::context::{GpuContext, GpuError};
use crate::shaders::{self, ENTRIES, Entry, StructureKind};
use crate::structure::GpuStructure;

/// A structure uploaded to the device, with one pipeline per entry point it supports.
pub struct GpuAccel {
    pub(crate) structure: GpuStructure,
    pub(crate) group0: wgpu::BindGroup,
    pub(crate) pipelines: HashMap<Entry, (wgpu::ComputePipeline, wgpu::BindGroupLayout)>,
}

fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty, count: None }
}

fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

const UNIFORM: wgpu::BindingType = wgpu::BindingType::Buffer {
    ty: wgpu::BufferBindingType::Uniform,
    has_dynamic_offset: false,
    min_binding_size: None,
};

/// Group 1 of an entry point: its inputs and outputs (see `shaders/entry_*.wgsl`).
fn group1_entries(e: Entry) -> [wgpu::BindGroupLayoutEntry; 4] {
    let input = if e == Entry::Camera { UNIFORM } else { storage(true) };
    [entry(0, input), entry(1, storage(false)), entry(2, storage(false)), entry(3, UNIFORM)]
}

impl GpuAccel {
    /// Upload `s` and compile its kernels. Shader errors (which validation in the tests
    /// should rule out) come back as [`GpuError::Shader`], not panics.
    pub fn new(ctx: &GpuContext, s: &Structure) -> Result<Self, GpuError> {
        let triangles = s.accel().stats().primitives;
        let structure = GpuStructure::upload(ctx, s).map_err(|e| match e {
            GpuError::Limit(why) => {
                GpuError::Limit(format!("a mesh of {triangles} triangles in {}: {why}", s.accel().name()))
            }
            other => other,
        })?;
        let device = &ctx.device;
        let group0_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("structure"),
            entries: &[
                entry(0, storage(true)),
                entry(1, storage(true)),
                entry(2, storage(true)),
                entry(3, storage(true)),
                entry(4, UNIFORM),
            ],
        });
        let bindings: Vec<wgpu::BindGroupEntry> = (structure.buffers.iter().enumerate())
            .map(|(i, b)| wgpu::BindGroupEntry { binding: i as u32, resource: b.as_entire_binding() })
            .collect();
        let group0 = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("structure"),
            layout: &group0_layout,
            entries: &bindings,
        });
        let mut pipelines = HashMap::new();
        for e in ENTRIES {
            let Some((name, source)) = shaders::kernel(structure.kind, e) else { continue };
            shaders::validate(&name, &source).map_err(GpuError::Shader)?;
            let group1 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(&name),
                entries: &group1_entries(e),
            });
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(&name),
                bind_group_layouts: &[Some(&group0_layout), Some(&group1)],
                immediate_size: 0,
            });
            let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
            let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(&name),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            });
            let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&name),
                layout: Some(&layout),
                module: &module,
                entry_point: Some("main"),
                compilation_options: Default::default(),
                cache: None,
            });
            if let Some(err) = pollster::block_on(scope.pop()) {
                return Err(GpuError::Shader(format!("{name}: {err}")));
            }
            pipelines.insert(e, (pipeline, group1));
        }
        Ok(Self { structure, group0, pipelines })
    }

    /// Which kernel family traverses it.
    pub fn kind(&self) -> StructureKind {
        self.structure.kind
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
