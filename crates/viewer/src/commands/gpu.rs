//! The `--gpu` path of `trace`, `closest`, `bench` and `render`: the structure built on the
//! CPU, traversed by its WGSL kernel through rayscope-gpu.

use rayscope_core::mesh::Mesh;
use rayscope_core::select::Structure;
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
        GpuBackend::Gl => Backend::Gl,
    };
    let ctx = GpuContext::new(backend)?;
    if args.verbose {
        eprintln!("rayscope: GPU adapter: {}", ctx.describe());
    }
    Ok(ctx)
}

/// Build the structure named by `--accel` and upload it to `ctx`.
pub fn upload(
    ctx: GpuContext,
    mesh: &Mesh,
    accel: &AccelArgs,
    name: &str,
    pool: &rayon::ThreadPool,
) -> Result<GpuScene, String> {
    let options = accel.options()?;
    // Built in the mesh's unit frame, so that its unit changes nothing (see `UnitFrame`).
    let (structure, frame) = pool.install(|| Structure::build_in_frame(mesh, name, &options))?;
    let gpu = GpuAccel::new_in(&ctx, &structure, frame).map_err(|e| e.to_string())?;
    Ok(GpuScene { ctx, accel: gpu })
}

/// [`context`] then [`upload`], for the `--accel` structure.
pub fn open(mesh: &Mesh, accel: &AccelArgs, args: &GpuArgs, pool: &rayon::ThreadPool) -> Result<GpuScene, String> {
    if accel.accel == "brute" || accel.accel == "all" {
        return Err(format!(
            "--gpu traverses one structure ({}), not '{}'",
            rayscope_core::select::ACCEL_NAMES.join(", "),
            accel.accel
        ));
    }
    let ctx = context(args).map_err(|e| e.to_string())?;
    upload(ctx, mesh, accel, &accel.accel, pool)
}
