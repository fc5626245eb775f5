//! Compiled kernels, once per device: the pipeline of each (structure kind, entry point) is
//! validated by naga and compiled the first time a structure of that kind is uploaded, then
//! shared by every later upload. A structure on the device is only its buffers and bind group,
//! so rebuilding one (the viewer does it on every parameter change) costs no shader work.

use std::collections::HashMap;
use std::sync::{Arc, Mutex};

use crate::bindings;
use crate::context::GpuError;
use crate::shaders::{self, Entry, Family, GpuLayout, TriangleTest};

/// One entry point's pipeline and the layout of its group 1 (inputs and outputs).
pub(crate) struct Kernel {
    pub pipeline: wgpu::ComputePipeline,
    pub group1: wgpu::BindGroupLayout,
}

/// Compiled kernels by structure kind, device layout, entry point and triangle test; `None`:
/// the kind has no such entry.
type Kernels = HashMap<(Family, GpuLayout, Entry, TriangleTest), Option<Arc<Kernel>>>;

/// The kernels compiled on one device, and the group-0 layout of each structure kind.
#[derive(Default)]
pub(crate) struct KernelCache {
    group0: Mutex<HashMap<(Family, GpuLayout), wgpu::BindGroupLayout>>,
    kernels: Mutex<Kernels>,
    /// Pipelines compiled so far (tests check that a second upload compiles nothing).
    compiled: std::sync::atomic::AtomicUsize,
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

impl KernelCache {
    /// Group 0 of `kind` in `layout`: the structure's buffers as [`bindings::group0`] lists
    /// them, made once per device and kind.
    pub fn group0(
        &self,
        device: &wgpu::Device,
        kind: Family,
        layout: GpuLayout,
    ) -> Result<wgpu::BindGroupLayout, GpuError> {
        let key = (kind, bindings::layout_of(kind, layout));
        let mut layouts = self.group0.lock().map_err(|_| GpuError::Device("kernel cache poisoned".into()))?;
        let made = layouts.entry(key).or_insert_with(|| {
            let entries: Vec<_> = (bindings::group0(key.0, key.1).iter())
                .map(|b| entry(b.binding, if b.uniform { UNIFORM } else { storage(true) }))
                .collect();
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("structure"),
                entries: &entries,
            })
        });
        Ok(made.clone())
    }

    /// How many pipelines this device has compiled.
    pub fn compiled(&self) -> usize {
        self.compiled.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// The kernel for `kind` in `layout`, `e` and `test`, compiled on first use; `None` when
    /// the kind has no such entry point. Shader errors (which validation in the tests rules out) come back
    /// as [`GpuError::Shader`], not panics.
    pub fn get(
        &self,
        device: &wgpu::Device,
        kind: Family,
        layout: GpuLayout,
        e: Entry,
        test: TriangleTest,
    ) -> Result<Option<Arc<Kernel>>, GpuError> {
        // Closest points test no ray: one kernel for both tests; only the BVH has layouts.
        let test = if e == Entry::Points { TriangleTest::default() } else { test };
        let key = (kind, bindings::layout_of(kind, layout), e, test);
        let mut kernels = self.kernels.lock().map_err(|_| GpuError::Device("kernel cache poisoned".into()))?;
        if let Some(k) = kernels.get(&key) {
            return Ok(k.clone());
        }
        let kernel = match shaders::kernel(key.0, key.1, key.2, key.3) {
            Some((name, source)) => {
                let group0 = self.group0(device, key.0, key.1)?;
                Some(Arc::new(self.compile(device, &name, source, e, &group0)?))
            }
            None => None,
        };
        kernels.insert(key, kernel.clone());
        Ok(kernel)
    }

    fn compile(
        &self,
        device: &wgpu::Device,
        name: &str,
        source: String,
        e: Entry,
        group0: &wgpu::BindGroupLayout,
    ) -> Result<Kernel, GpuError> {
        shaders::validate(name, &source).map_err(GpuError::Shader)?;
        let group1 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(name),
            entries: &group1_entries(e),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(name),
            bind_group_layouts: &[Some(group0), Some(&group1)],
            immediate_size: 0,
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(name),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(name),
            layout: Some(&layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        if let Some(err) = pollster::block_on(scope.pop()) {
            return Err(GpuError::Shader(format!("{name}: {err}")));
        }
        self.compiled.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Ok(Kernel { pipeline, group1 })
    }
}
