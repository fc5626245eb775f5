//! The `--gpu` path of `trace`, `closest`, `bench` and `render`: the structure built on the
//! CPU, traversed by its WGSL kernel through rayscope-gpu.

use rayscope_core::mesh::Mesh;
use rayscope_core::select::{Kind, Structure};
use rayscope_gpu::{Backend, GpuAccel, GpuContext, GpuError};

use crate::args::{AccelArgs, GpuArgs, GpuBackend};

/// A device with the mesh's structure on it.
pub struct GpuScene {
    pub ctx: GpuContext,
    pub accel: GpuAccel,
}

/// Open the device `args` asks for.
pub fn context(args: &GpuArgs) -> Result<GpuContext, GpuError> {
    let backend = match args.backend {
        GpuBackend::Vulkan => Backend::Vulkan,
    };
    let ctx = GpuContext::new(backend)?;
    if args.verbose {
        eprintln!("rayscope: GPU adapter: {}", ctx.describe());
    }
    Ok(ctx)
}

/// Build the structure named by `--accel` and upload it to `ctx` in the `--gpu-layout`.
pub fn upload(
    ctx: GpuContext,
    mesh: &Mesh,
    accel: &AccelArgs,
    device: &GpuArgs,
    kind: Kind,
    pool: &rayon::ThreadPool,
) -> Result<GpuScene, String> {
    let options = accel.options()?;
    // Built in the mesh's unit frame, so that its unit changes nothing (see `UnitFrame`).
    let (structure, frame) =
        pool.install(|| Structure::build_in_frame(mesh, kind, &options)).map_err(|e| e.to_string())?;
    let gpu = GpuAccel::with_layout(&ctx, &structure, frame, device.gpu_layout.into()).map_err(|e| e.to_string())?;
    Ok(GpuScene { ctx, accel: gpu })
}

/// [`context`] then [`upload`], for the `--accel` structure.
pub fn open(mesh: &Mesh, accel: &AccelArgs, args: &GpuArgs, pool: &rayon::ThreadPool) -> Result<GpuScene, String> {
    let kind = accel.kind()?;
    let ctx = context(args).map_err(|e| e.to_string())?;
    // The triangles alone (36 bytes each) must fit one buffer: said before a build that
    // could take gigabytes and minutes, which the device would refuse anyway.
    let triangles = mesh.kept.len() as u64;
    ctx.check_buffer(&format!("a mesh of {triangles} triangles (its triangle array alone)"), 36 * triangles)
        .map_err(|e| e.to_string())?;
    upload(ctx, mesh, accel, args, kind, pool)
}
