//! `rayscope bench`: the build and the standard workloads of `docs/workloads.md`, timed.
//!
//! Each figure is the median of `--runs` timed runs after one warm-up. Counters (nodes and
//! primitives per ray) come from one extra counted run, so the timed runs pay nothing for them.

use std::time::Instant;

use super::bench_report::{MemoryWork, PointsRow, RayRow, Report, Workloads, table};
use super::{build, emit};
use crate::args::{BenchArgs, Workload};
use crate::mesh_source;
use rayscope_core::accel::{Accel, QueryStats, WorkTotals};
use rayscope_core::geometry::{Aabb, Ray};
use rayscope_core::mesh::Mesh;
use rayscope_core::render::PixelCamera;
use rayscope_core::select::Kind;
use rayscope_core::workload;
use rayscope_core::workload::Camera;
use rayscope_gpu::{GpuCounters, Timing};

/// The standard inputs, generated from the mesh's vertex box.
struct Inputs {
    bounds: Aabb,
    primary: Vec<Ray>,
    diffuse: Vec<Ray>,
    random: Vec<Ray>,
    points: Vec<glam::Vec3>,
}

/// Run `rayscope bench`.
pub fn run(args: &BenchArgs) -> Result<(), String> {
    crate::progress::set_json(args.json);
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    if let Some(dir) = &args.write_workloads {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: cannot create the folder: {e}", dir.display()))?;
        rayscope_core::output::check_output(&dir.join("triangles.f32"), &[std::path::Path::new(&args.mesh)])?;
    }
    let start = Instant::now();
    let mesh = mesh_source::load(&args.mesh)?;
    let pool = args.accel.pool()?;
    let mut results = Vec::new();
    let kinds = args.accel.kinds();
    let bar = crate::progress::Progress::bar(kinds.len(), "bench");
    for kind in kinds {
        bar.say(format!("bench {kind}: builds and workloads"));
        let (build_ms, accel) = time_build(&mesh, kind, args, &pool)?;
        let inputs = pool.install(|| generate(&mesh, accel.as_ref(), args));
        if let Some(dir) = &args.write_workloads {
            let files = write_workloads(dir, &mesh, &inputs)?;
            let ms = start.elapsed().as_secs_f64() * 1e3;
            return super::emit(&format!("{}: wrote {} in {ms:.0} ms\n", dir.display(), files.join(", ")));
        }
        let s = accel.stats();
        let (device, timing, workloads, layout, device_bytes) = if args.gpu.gpu {
            let ctx = super::gpu::context(&args.gpu).map_err(|e| e.to_string())?;
            let scene = super::gpu::upload(ctx, &mesh, &args.accel, &args.gpu, kind, &pool)?;
            let (workloads, clock) = measure_gpu(&scene, &inputs, args)?;
            // The layout the device traverses (a BVH's own; the others have one).
            let layout = if kind.is_bvh() { scene.accel.layout().name().to_string() } else { s.layout.clone() };
            (scene.ctx.describe(), clock, workloads, layout, Some(scene.accel.device_bytes()))
        } else {
            let workloads = pool.install(|| measure(accel.as_ref(), &inputs, args));
            ("cpu".to_string(), "wall-clock", workloads, s.layout.clone(), None)
        };
        results.push(Report {
            mesh: mesh.name.clone(),
            triangles: mesh.faces.len(),
            accel: kind.name(),
            layout,
            triangle_test: args.accel.options()?.triangle_test.name(),
            threads: pool.current_num_threads(),
            device,
            timing,
            build_ms,
            memory_bytes: s.memory_bytes,
            device_bytes,
            sah_cost: s.sah_cost,
            runs: args.runs,
            workloads,
        });
        bar.inc(1);
    }
    drop(bar);
    if args.json {
        let json = match &results[..] {
            [one] => serde_json::to_string_pretty(one),
            all => serde_json::to_string_pretty(all),
        };
        emit(&(json.map_err(|e| e.to_string())? + "\n"))
    } else {
        emit(&table(&results))
    }
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Median wall time of `runs` builds after a warm-up, and the last structure built.
fn time_build(
    mesh: &Mesh,
    kind: Kind,
    args: &BenchArgs,
    pool: &rayon::ThreadPool,
) -> Result<(f64, Box<dyn Accel>), String> {
    // The warm-up build, then timed ones. Each replaces the last, which is dropped first, so
    // that every timed build finds its memory as the steady state of a build loop leaves it
    // (as Embree's commit loop in bench/compare_embree.py does).
    let (mut accel, _) = build(mesh, kind, &args.accel, pool)?;
    let mut samples = Vec::new();
    for _ in 0..args.runs {
        drop(accel);
        let (a, ms) = build(mesh, kind, &args.accel, pool)?;
        samples.push(ms);
        accel = a;
    }
    Ok((median(samples), accel))
}

fn generate(mesh: &Mesh, accel: &dyn Accel, args: &BenchArgs) -> Inputs {
    let bounds = mesh.vertex_bounds();
    let wants = |w: Workload| args.workload == Workload::All || args.workload == w;
    let primary = if wants(Workload::Primary) || wants(Workload::Diffuse) {
        workload::primary_rays(&bounds, args.size.0, args.size.1)
    } else {
        Vec::new()
    };
    let diffuse = if wants(Workload::Diffuse) {
        let hits = accel.closest_hits(&primary);
        workload::diffuse_rays(&primary, &hits, &mesh.all_triangles(), &bounds, workload::DIFFUSE_SEED)
    } else {
        Vec::new()
    };
    let primary = if wants(Workload::Primary) { primary } else { Vec::new() };
    let random = if wants(Workload::Random) {
        workload::random_rays(&bounds, args.count, workload::RANDOM_SEED)
    } else {
        Vec::new()
    };
    let points = if wants(Workload::Points) {
        workload::random_points(&bounds, args.count, workload::POINTS_SEED)
    } else {
        Vec::new()
    };
    Inputs { bounds, primary, diffuse, random, points }
}

/// Write the rays and points, plus `triangles.f32` (every face as loaded, 9 × f32, so that the
/// position of a face in the file is its primitive index) for tools that cannot read the mesh.
/// Returns what was written, file by file ("primary.rays (1000 rays)").
fn write_workloads(dir: &std::path::Path, mesh: &Mesh, inputs: &Inputs) -> Result<Vec<String>, String> {
    let corners: Vec<glam::Vec3> = mesh.all_triangles().iter().flat_map(|t| [t.v0, t.v1, t.v2]).collect();
    workload::write_points(&dir.join("triangles.f32"), &corners)?;
    let mut files = vec![format!("triangles.f32 ({} triangles)", corners.len() / 3)];
    for (name, rays) in [("primary", &inputs.primary), ("diffuse", &inputs.diffuse), ("random", &inputs.random)] {
        if !rays.is_empty() {
            workload::write_rays(&dir.join(format!("{name}.rays")), rays)?;
            files.push(format!("{name}.rays ({} rays)", rays.len()));
        }
    }
    if !inputs.points.is_empty() {
        workload::write_points(&dir.join("points.points"), &inputs.points)?;
        files.push(format!("points.points ({} points)", inputs.points.len()));
    }
    Ok(files)
}

/// Median seconds of `runs` calls of `f` after a warm-up.
fn time<R>(runs: usize, mut f: impl FnMut() -> R) -> f64 {
    std::hint::black_box(f());
    median(
        (0..runs)
            .map(|_| {
                let start = Instant::now();
                std::hint::black_box(f());
                start.elapsed().as_secs_f64()
            })
            .collect(),
    )
}

const RAY_SETS: [&str; 3] = ["primary", "diffuse", "random"];

fn ray_sets(inputs: &Inputs) -> impl Iterator<Item = (&'static str, &Vec<Ray>)> {
    RAY_SETS.into_iter().zip([&inputs.primary, &inputs.diffuse, &inputs.random]).filter(|(_, r)| !r.is_empty())
}

/// Where a ray set's row goes.
fn row_of<'a>(out: &'a mut Workloads, name: &str) -> &'a mut Option<RayRow> {
    match name {
        "primary" => &mut out.primary,
        "diffuse" => &mut out.diffuse,
        _ => &mut out.random,
    }
}

fn measure(accel: &dyn Accel, inputs: &Inputs, args: &BenchArgs) -> Workloads {
    let mut out = Workloads::default();
    for (name, rays) in ray_sets(inputs) {
        // One answer buffer for every run, as a renderer keeps its frame buffer: the timed
        // runs then trace, not fault in fresh pages.
        let mut answers = vec![None; rays.len()];
        let seconds = time(args.runs, || accel.closest_hits_into(rays, &mut answers));
        let any_seconds = time(args.runs, || accel.any_hits_into(rays, &mut answers));
        let counted = accel.closest_hits_counted(rays);
        let hits = counted.iter().filter(|(h, _)| h.is_some()).count();
        let work = WorkTotals::of(counted.iter().map(|(_, s)| s));
        *row_of(&mut out, name) = Some(RayRow::new(rays, seconds, Some(any_seconds), &work, hits));
    }
    if !inputs.points.is_empty() {
        let points = &inputs.points;
        let seconds = time(args.runs, || accel.closest_points(points));
        let work = WorkTotals::of(accel.closest_points_counted(points).iter().map(|(_, s)| s));
        out.points = Some(PointsRow::new(points.len(), seconds, &work));
    }
    out
}

/// The workloads on the GPU: the ray sets uploaded as batches (closest and any hit), the
/// primary image again with its rays made on the device (`primary_raygen`, no upload), and
/// closest points where the structure has a kernel. Times are GPU timestamps around the compute
/// passes where the adapter has them, else wall time around upload, dispatch and readback.
fn measure_gpu(
    scene: &super::gpu::GpuScene,
    inputs: &Inputs,
    args: &BenchArgs,
) -> Result<(Workloads, &'static str), String> {
    let (ctx, gpu) = (&scene.ctx, &scene.accel);
    let err = |e: rayscope_gpu::GpuError| e.to_string();
    let mut out = Workloads::default();
    let mut clock = "wall-clock";
    let mut timed = |f: &mut dyn FnMut() -> Result<Timing, String>| -> Result<f64, String> {
        f()?;
        let mut samples = Vec::new();
        for _ in 0..args.runs {
            let (s, how) = f()?.best();
            clock = how;
            samples.push(s);
        }
        Ok(median(samples))
    };
    for (name, rays) in ray_sets(inputs) {
        let counted = gpu.trace(ctx, rays, false).map_err(err)?;
        let seconds = timed(&mut || Ok(gpu.trace(ctx, rays, false).map_err(err)?.timing))?;
        let any_seconds = timed(&mut || Ok(gpu.trace(ctx, rays, true).map_err(err)?.timing))?;
        let hits = counted.hits.iter().filter(|h| h.is_some()).count();
        let counters = &counted.counters;
        let mut row = RayRow::new(rays, seconds, Some(any_seconds), &totals(counters, gpu.kind()), hits);
        if gpu.kind() == rayscope_gpu::shaders::Family::Bvh {
            row.memory = Some(memory_work(counters));
        }
        *row_of(&mut out, name) = Some(row);
    }
    if !inputs.primary.is_empty() {
        let camera = PixelCamera::new(&Camera::standard(&inputs.bounds), args.size.0, args.size.1);
        let (frame, _) = gpu.trace_camera(ctx, &camera).map_err(err)?;
        let seconds = timed(&mut || Ok(gpu.trace_camera(ctx, &camera).map_err(err)?.1))?;
        let counters: Vec<GpuCounters> = (frame.samples.iter())
            .map(|s| GpuCounters { visited: s.nodes, tested: s.prims, ..Default::default() })
            .collect();
        let hits = frame.samples.iter().filter(|s| s.hit.is_some()).count();
        // The device makes the camera's rays itself: the CPU's twins of them stand for them here.
        out.primary_raygen = Some(RayRow::new(&camera.rays(), seconds, None, &totals(&counters, gpu.kind()), hits));
    }
    if !inputs.points.is_empty() && gpu.has_points() {
        let points = &inputs.points;
        let counted = gpu.closest_points(ctx, points).map_err(err)?;
        let seconds = timed(&mut || Ok(gpu.closest_points(ctx, points).map_err(err)?.timing))?;
        out.points = Some(PointsRow::new(points.len(), seconds, &totals(&counted.counters, gpu.kind())));
    }
    Ok((out, clock))
}

/// Work totals of GPU counters as the CPU names them: what the kernel visits is cells walked
/// for the grid, nodes visited for the others.
fn totals(counters: &[GpuCounters], kind: rayscope_gpu::shaders::Family) -> WorkTotals {
    let grid = kind == rayscope_gpu::shaders::Family::Grid;
    let per: Vec<QueryStats> = (counters.iter())
        .map(|c| QueryStats {
            nodes_visited: if grid { 0 } else { c.visited },
            cells_walked: if grid { c.visited } else { 0 },
            prims_tested: c.tested,
            ..Default::default()
        })
        .collect();
    WorkTotals::of(&per)
}

/// The BVH kernels' memory work per ray, as they count it (docs/workloads.md): node bytes,
/// triangle bytes (one 48-byte triangle per test) and dependent loads.
fn memory_work(counters: &[GpuCounters]) -> MemoryWork {
    let n = counters.len().max(1) as f64;
    let mean = |f: fn(&GpuCounters) -> u32| counters.iter().map(|c| f(c) as f64).sum::<f64>() / n;
    let triangle = size_of::<rayscope_gpu::layout::GpuTriangle>() as f64;
    MemoryWork {
        node_bytes_per_ray: mean(|c| c.node_bytes),
        triangle_bytes_per_ray: mean(|c| c.tested) * triangle,
        dependent_steps_per_ray: mean(|c| c.steps),
    }
}
