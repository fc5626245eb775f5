//! Trace every `STEP`-th ray of one ray file of a `rayscope bench --write-workloads` folder with
//! the default structure and options, and print the median Mrays/s of `RUNS` timed passes after
//! a warm-up (to standard error, one line). It is the traversal without the command line
//! around it, so that a change to the core can be timed against the last build in seconds
//! (`bench/ab.py` alternates two such builds) and profiled alone (callgrind's
//! `--toggle-collect` on the batch loop, or perf). Built only with the `bench` feature:
//!
//! ```text
//! cargo build --release -p rayscope-core --features bench --example trace_files
//! target/release/examples/trace_files DIR primary|diffuse|random [STEP [RUNS [any]]]
//! ```

use std::path::Path;
use std::time::Instant;

use rayscope_core::geometry::Triangle;
use rayscope_core::mesh::Mesh;
use rayscope_core::select::{BuildOptions, Kind, build};
use rayscope_core::workload;

fn main() {
    if let Err(e) = run() {
        eprintln!("trace_files: {e}");
        std::process::exit(2);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: trace_files DIR primary|diffuse|random [STEP [RUNS [any]]]";
    let (dir, set) = match &args[..] {
        [dir, set, ..] => (Path::new(dir), set.as_str()),
        _ => return Err(usage.into()),
    };
    let number = |i: usize, default: usize| -> Result<usize, String> {
        args.get(i).map_or(Ok(default), |s| s.parse().map_err(|_| format!("not a count: {s}\n{usage}")))
    };
    let (step, runs, any) = (number(2, 1)?.max(1), number(3, 5)?.max(1), args.get(4).is_some_and(|s| s == "any"));
    let corners = workload::read_points(&dir.join("triangles.f32"))?;
    let triangles: Vec<_> = corners.chunks_exact(3).map(|c| Triangle::new(c[0], c[1], c[2])).collect();
    let accel = build(&Mesh::from_triangles("triangles.f32", &triangles), Kind::BvhSah, &BuildOptions::default())
        .map_err(|e| e.to_string())?;
    let rays: Vec<_> = workload::read_rays(&dir.join(format!("{set}.rays")))?.into_iter().step_by(step).collect();
    let mut answers = vec![None; rays.len()];
    let mut seconds: Vec<f64> = (0..=runs)
        .map(|_| {
            let start = Instant::now();
            match any {
                true => accel.any_hits_into(&rays, &mut answers),
                false => accel.closest_hits_into(&rays, &mut answers),
            }
            std::hint::black_box(&answers);
            start.elapsed().as_secs_f64()
        })
        .skip(1) // the warm-up
        .collect();
    seconds.sort_by(f64::total_cmp);
    let hits = answers.iter().filter(|h| h.is_some()).count();
    let query = if any { "any hit" } else { "closest hit" };
    let mrays = rays.len() as f64 / seconds[seconds.len() / 2] / 1e6;
    eprintln!("{set} {query}: {} rays, {hits} hit, {mrays:.3} Mrays/s (median of {runs})", rays.len());
    Ok(())
}
