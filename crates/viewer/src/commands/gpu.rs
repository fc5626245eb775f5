//! The `--gpu` path of `trace` and `bench`: the BVH built on the CPU, traversed by the WGSL
//! kernel through rayscope-gpu.

use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel};
use rayscope_core::geometry::Triangle;
use rayscope_core::mesh::Mesh;
use rayscope_gpu::{Backend, GpuBvh, GpuContext};

use crate::args::{AccelArgs, GpuArgs, GpuBackend};

/// A device with the mesh's BVH on it.
pub struct GpuScene {
    pub ctx: GpuContext,
    pub bvh: GpuBvh,
}

/// Open the device `args` asks for and upload the BVH named by `--accel`.
pub fn open(mesh: &Mesh, accel: &AccelArgs, args: &GpuArgs, pool: &rayon::ThreadPool) -> Result<GpuScene, String> {
    let builder = Builder::from_label(&accel.accel).ok_or_else(|| {
        format!(
            "--gpu traverses the BVH family only (--accel bvh-sah|bvh-sweep|bvh-median|bvh-midpoint), not '{}'",
            accel.accel
        )
    })?;
    if accel.watertight {
        return Err("--gpu uses the Möller–Trumbore test; drop --watertight".into());
    }
    let backend = match args.backend {
        GpuBackend::Vulkan => Backend::Vulkan,
        GpuBackend::Gl => Backend::Gl,
    };
    let ctx = GpuContext::new(backend).map_err(|e| e.to_string())?;
    if args.verbose {
        eprintln!("rayscope: GPU adapter: {}", ctx.describe());
    }
    let params = BuildParams { builder, ..accel.options()?.bvh };
    let (tris, ids) = mesh.triangles();
    let cpu: BvhAccel<Triangle> = pool.install(|| BvhAccel::build(&tris, &ids, &params));
    let bvh = GpuBvh::new(&ctx, &cpu).map_err(|e| e.to_string())?;
    Ok(GpuScene { ctx, bvh })
}
