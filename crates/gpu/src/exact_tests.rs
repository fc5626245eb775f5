//! The watertight kernel's exact-sign fallback (`cross_exact` in
//! `shaders/triangle_watertight.wgsl`) run on the device against its CPU twin
//! (`rayscope_core::geometry::cross_exact`), bit for bit, on inputs where the plain difference
//! of products cancels. Without the `opaque` guard, lavapipe's compiler folds the error-free
//! steps away and this fails.

use rayscope_core::geometry::cross_exact;

use crate::buffers::{Output, read, storage, uniform};
use crate::context::{Backend, GpuContext};
use crate::layout::StructureInfo;
use crate::shaders::FILES;

const ENTRY: &str = "
@group(1) @binding(0) var<storage, read> probe_in: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read_write> probe_out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i < arrayLength(&probe_in)) {
        let q = probe_in[i];
        probe_out[i] = cross_exact(q.x, q.y, q.z, q.w);
    }
}
";

fn file(name: &str) -> &'static str {
    FILES.iter().find(|(n, _)| *n == name).map(|(_, s)| *s).expect("a shader file")
}

/// Quadruples whose products `px·qy` and `py·qx` agree to within a few ulps.
fn inputs() -> Vec<[f32; 4]> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32 * 8.0 - 4.0
    };
    (0..65_536)
        .map(|k| {
            let (px, qy, qx) = (next(), next(), next());
            let py = (px as f64 * qy as f64 / qx as f64) as f32;
            let py = f32::from_bits((py.to_bits() as i32 + (k % 5) - 2) as u32);
            [px, py, qx, qy]
        })
        .collect()
}

#[test]
fn gpu_cross_exact_equals_the_cpu_bit_for_bit() {
    let ctx = GpuContext::new(Backend::Auto).unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"));
    let source = [file("common.wgsl"), file("triangle_watertight.wgsl"), ENTRY].join("\n");
    crate::shaders::validate("cross_exact probe", &source).unwrap_or_else(|e| panic!("{e}"));
    let device = &ctx.device;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("cross_exact probe"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("cross_exact probe"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let data = inputs();
    let info = uniform(&ctx, "structure info", &StructureInfo::default());
    let input = storage(&ctx, "probe inputs", &data, [0.0; 4]).unwrap();
    let out = Output::new(&ctx, "probe outputs", (data.len() * 4) as u64).unwrap();
    let group = |i: u32, entries: &[(u32, &wgpu::Buffer)]| {
        let entries: Vec<_> = entries
            .iter()
            .map(|&(binding, b)| wgpu::BindGroupEntry { binding, resource: b.as_entire_binding() })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(i),
            entries: &entries,
        })
    };
    let (g0, g1) = (group(0, &[(4, &info)]), group(1, &[(0, &input), (1, &out.storage)]));
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &g0, &[]);
        pass.set_bind_group(1, &g1, &[]);
        pass.dispatch_workgroups((data.len() as u32).div_ceil(64), 1, 1);
    }
    out.copy(&mut encoder);
    ctx.queue.submit([encoder.finish()]);
    let got: Vec<f32> = read(&ctx, &out.readback).unwrap();
    let mut differ = 0;
    for (q, g) in data.iter().zip(&got) {
        let want = cross_exact(q[0], q[1], q[2], q[3]);
        if want.to_bits() != g.to_bits() {
            if differ < 5 {
                eprintln!("{q:?}: cpu {want:e}, gpu {g:e}");
            }
            differ += 1;
        }
    }
    assert_eq!(differ, 0, "{differ} of {} results differ from the CPU", data.len());
}
