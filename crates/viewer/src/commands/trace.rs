//! `rayscope trace` and `rayscope closest`: batch queries from files to files.

use rayscope_core::workload;

use super::build;
use crate::args::{ClosestArgs, TraceArgs};
use crate::mesh_source;

/// Run `rayscope trace`.
pub fn run_trace(args: &TraceArgs) -> Result<(), String> {
    let mesh = mesh_source::load(&args.mesh)?;
    let rays = workload::read_rays(&args.rays)?;
    let pool = args.accel.pool()?;
    if args.gpu.gpu {
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        let traced = scene.accel.trace(&scene.ctx, &rays, args.any_hit).map_err(|e| e.to_string())?;
        return workload::write_hits(&args.out, &traced.hits);
    }
    let (accel, _) = build(&mesh, &args.accel.accel, &args.accel, &pool)?;
    let hits = pool.install(|| if args.any_hit { accel.any_hits(&rays) } else { accel.closest_hits(&rays) });
    workload::write_hits(&args.out, &hits)
}

/// Run `rayscope closest`.
pub fn run_closest(args: &ClosestArgs) -> Result<(), String> {
    let mesh = mesh_source::load(&args.mesh)?;
    let points = workload::read_points(&args.points)?;
    let pool = args.accel.pool()?;
    if args.gpu.gpu {
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        let found = scene.accel.closest_points(&scene.ctx, &points).map_err(|e| e.to_string())?;
        return workload::write_closest(&args.out, &found.hits);
    }
    let (accel, _) = build(&mesh, &args.accel.accel, &args.accel, &pool)?;
    let hits = pool.install(|| accel.closest_points(&points));
    workload::write_closest(&args.out, &hits)
}
