//! `rayscope trace` and `rayscope closest`: batch queries from files to files, written whole
//! (`core::output`), with one line on what was written.

use std::path::Path;
use std::time::Instant;

use rayscope_core::output::check_output;
use rayscope_core::workload;

use super::{build, emit};
use crate::args::{ClosestArgs, TraceArgs};
use crate::mesh_source;

/// Run `rayscope trace`.
pub fn run_trace(args: &TraceArgs) -> Result<(), String> {
    check_output(&args.out, &[Path::new(&args.mesh), &args.rays])?;
    let start = Instant::now();
    let mesh = mesh_source::load(&args.mesh)?;
    let rays = workload::read_rays(&args.rays)?;
    let unusable = workload::unusable_rays(&rays);
    if let Some((n, first)) = unusable {
        eprintln!(
            "rayscope: warning: {}: {n} of {} rays have a NaN or infinite component or a zero direction (the first is ray {first}): written as misses",
            args.rays.display(),
            rays.len()
        );
    }
    let pool = args.accel.pool()?;
    let (hits, device) = if args.gpu.gpu {
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        (scene.accel.trace(&scene.ctx, &rays, args.any_hit).map_err(|e| e.to_string())?.hits, "gpu")
    } else {
        let (accel, _) = build(&mesh, &args.accel.accel, &args.accel, &pool)?;
        (pool.install(|| if args.any_hit { accel.any_hits(&rays) } else { accel.closest_hits(&rays) }), "cpu")
    };
    workload::write_hits(&args.out, &hits)?;
    let found = hits.iter().filter(|h| h.is_some()).count();
    let what = if args.any_hit { "any hits" } else { "closest hits" };
    let skipped = unusable.map_or(String::new(), |(n, _)| format!(", {n} unusable rays"));
    done(&args.out, format!("{} {what} ({found} hit{skipped}) of {} on the {device}", hits.len(), mesh.name), start)
}

/// Run `rayscope closest`.
pub fn run_closest(args: &ClosestArgs) -> Result<(), String> {
    check_output(&args.out, &[Path::new(&args.mesh), &args.points])?;
    let start = Instant::now();
    let mesh = mesh_source::load(&args.mesh)?;
    let points = workload::read_points(&args.points)?;
    let unusable = workload::unusable_points(&points);
    if let Some((n, first)) = unusable {
        eprintln!(
            "rayscope: warning: {}: {n} of {} points have a NaN or infinite coordinate (the first is point {first}): written as no answer",
            args.points.display(),
            points.len()
        );
    }
    let pool = args.accel.pool()?;
    let (hits, device) = if args.gpu.gpu {
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        (scene.accel.closest_points(&scene.ctx, &points).map_err(|e| e.to_string())?.hits, "gpu")
    } else {
        let (accel, _) = build(&mesh, &args.accel.accel, &args.accel, &pool)?;
        (pool.install(|| accel.closest_points(&points)), "cpu")
    };
    workload::write_closest(&args.out, &hits)?;
    let skipped = unusable.map_or(String::new(), |(n, _)| format!(" ({n} unusable points)"));
    done(&args.out, format!("{} closest points{skipped} on {} on the {device}", hits.len(), mesh.name), start)
}

/// One line on success: the file, what it holds, the time taken.
fn done(out: &Path, what: String, start: Instant) -> Result<(), String> {
    emit(&format!("{}: {what} in {:.0} ms\n", out.display(), start.elapsed().as_secs_f64() * 1e3))
}
