//! `rayscope trace` and `rayscope closest`: batch queries from files to files, written whole
//! (`core::output`), with one line on what was written.

use std::path::Path;
use std::time::Instant;

use rayscope_core::output::check_output;
use rayscope_core::workload;

use super::{build, emit};
use crate::args::{ClosestArgs, TraceArgs};
use crate::mesh_source;
use crate::progress::Progress;

/// Run `rayscope trace`.
pub fn run_trace(args: &TraceArgs) -> Result<(), String> {
    args.accel.kind()?;
    check_output(&args.out, &[Path::new(&args.mesh), &args.rays])?;
    let start = Instant::now();
    let mesh = mesh_source::load(&args.mesh)?;
    let rays = workload::read_rays(&args.rays)?;
    let unusable = workload::unusable_rays(&rays);
    warn_unusable(
        &args.rays,
        unusable,
        rays.len(),
        "rays have a NaN or infinite component or a zero direction",
        "ray",
        "misses",
    );
    let pool = args.accel.pool()?;
    let (hits, device) = if args.gpu.gpu {
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        (scene.accel.trace(&scene.ctx, &rays, args.any_hit).map_err(|e| e.to_string())?.hits, "gpu")
    } else {
        let (accel, _) = build(&mesh, args.accel.kind()?, &args.accel, &pool)?;
        let bar = Progress::bar(rays.len(), format!("tracing with {}", accel.name()));
        let hits = bar.map_steps(&rays, |part| {
            pool.install(|| if args.any_hit { accel.any_hits(part) } else { accel.closest_hits(part) })
        });
        (hits, "cpu")
    };
    workload::write_hits(&args.out, &hits)?;
    let found = hits.iter().filter(|h| h.is_some()).count();
    let what = if args.any_hit { "any hits" } else { "closest hits" };
    let skipped = unusable.map_or(String::new(), |(n, _)| format!(", {n} unusable rays"));
    done(&args.out, format!("{} {what} ({found} hit{skipped}) of {} on the {device}", hits.len(), mesh.name), start)
}

/// Run `rayscope closest`.
pub fn run_closest(args: &ClosestArgs) -> Result<(), String> {
    let kind = args.accel.kind()?;
    if args.gpu.gpu && !kind.is_bvh() {
        // Said before the mesh is loaded and built, which the answer would not use.
        return Err(format!(
            "closest --gpu: closest points have a GPU kernel for the BVH structures only, not '{kind}'; drop --gpu to answer them on the CPU"
        ));
    }
    check_output(&args.out, &[Path::new(&args.mesh), &args.points])?;
    let start = Instant::now();
    let mesh = mesh_source::load(&args.mesh)?;
    let points = workload::read_points(&args.points)?;
    let unusable = workload::unusable_points(&points);
    warn_unusable(
        &args.points,
        unusable,
        points.len(),
        "points have a NaN or infinite coordinate",
        "point",
        "no answer",
    );
    let pool = args.accel.pool()?;
    let (hits, device) = if args.gpu.gpu {
        // Said before the build and upload, which the answer would not use.
        let scene = super::gpu::open(&mesh, &args.accel, &args.gpu, &pool)?;
        (scene.accel.closest_points(&scene.ctx, &points).map_err(|e| e.to_string())?.hits, "gpu")
    } else {
        let (accel, _) = build(&mesh, args.accel.kind()?, &args.accel, &pool)?;
        let bar = Progress::bar(points.len(), format!("closest points with {}", accel.name()));
        (bar.map_steps(&points, |part| pool.install(|| accel.closest_points(part))), "cpu")
    };
    workload::write_closest(&args.out, &hits)?;
    let skipped = unusable.map_or(String::new(), |(n, _)| format!(" ({n} unusable points)"));
    done(&args.out, format!("{} closest points{skipped} on {} on the {device}", hits.len(), mesh.name), start)
}

/// One warning line for the records of `file` no query can answer (`found`: their count and
/// the first one's index).
fn warn_unusable(file: &Path, found: Option<(usize, usize)>, total: usize, what: &str, one: &str, written: &str) {
    if let Some((n, first)) = found {
        eprintln!(
            "rayscope: warning: {}: {n} of {total} {what} (the first is {one} {first}): written as {written}",
            file.display()
        );
    }
}

/// One line on success: the file, what it holds, the time taken.
fn done(out: &Path, what: String, start: Instant) -> Result<(), String> {
    emit(&format!("{}: {what} in {:.0} ms\n", out.display(), start.elapsed().as_secs_f64() * 1e3))
}
