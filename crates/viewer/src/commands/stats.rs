//! `rayscope stats`: build structures and print what they look like.

use rayscope_core::accel::bvh::Layout;
use rayscope_core::accel::{Accel, WorkTotals};
use rayscope_core::mesh::Mesh;
use rayscope_core::select::BuildOptions;
use rayscope_core::workload;
use serde_json::{Value, json};

use std::fmt::Write;

use super::{build, emit};
use clap::Parser;

use crate::args::{AccelArgs, AccelChoice, StatsArgs};
use crate::mesh_source;

/// Side of the short primary workload whose per-ray counters the table reports.
const PROBE_SIZE: u32 = 256;
/// The probe is traced in this many spread subsets (every 16th ray from a first one), ...
const PROBE_SUBSETS: usize = 16;
/// ... and stops after the subset whose counted steps (nodes, boxes, primitives, cells,
/// skipped repeats) pass this: the bundled meshes' probes count at most 3.3 million, a degenerate
/// grid of 10,140 x 1 x 1 cells over the bunny some 80,000 skipped repeats per ray (40 s for
/// the whole probe). The means are then over the rays traced, and the output says how many.
const PROBE_BUDGET: u64 = 100_000_000;

/// Run `rayscope stats`.
pub fn run(args: &StatsArgs) -> Result<(), String> {
    crate::progress::set_json(args.json);
    let mesh = mesh_source::load(&args.mesh)?;
    let rows = collect(&mesh, &args.accel)?;
    if args.json {
        let out =
            if rows.len() == 1 && args.accel.accel != AccelChoice::All { rows[0].clone() } else { Value::Array(rows) };
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
    } else {
        print_table(&mesh, &rows, &args.accel.options()?)?;
    }
    Ok(())
}

/// `rayscope` with no arguments: the help, then the BVH family on the bundled bunny.
pub fn default_view(cmd: &mut clap::Command) -> Result<(), String> {
    emit(&format!(
        "{}\nNo display to open the viewer on (DISPLAY is unset), so instead: the statistics of the bundled\nStanford bunny (`rayscope stats bunny --accel all`):\n\n",
        cmd.render_help()
    ))?;
    // Parsed, so that every option keeps the default `--help` shows.
    let cli = crate::args::Cli::try_parse_from(["rayscope", "stats", "bunny", "--accel", "all"]);
    let Ok(crate::args::Cli { command: Some(crate::args::Command::Stats(args)) }) = cli else {
        return Err("internal: the default stats command does not parse".into());
    };
    run(&args)
}

/// One JSON object per structure.
fn collect(mesh: &Mesh, args: &AccelArgs) -> Result<Vec<Value>, String> {
    let pool = args.pool()?;
    let probe = workload::primary_rays(&mesh.vertex_bounds(), PROBE_SIZE, PROBE_SIZE);
    args.kinds()
        .into_iter()
        .map(|kind| {
            let (accel, _) = build(mesh, kind, args, &pool)?;
            let s = accel.stats();
            let work = pool.install(|| probe_counters(accel.as_ref(), &probe));
            Ok(json!({
                "mesh": mesh.name,
                "triangles": mesh.faces.len(),
                "triangles_dropped": mesh.dropped(),
                "elements_skipped": mesh.skipped_elements,
                "unusable_probe_rays": workload::unusable_rays(&probe).map_or(0, |(count, _)| count),
                "accel": s.accel,
                "layout": s.layout,
                "triangle_test": args.options()?.triangle_test.name(),
                "nodes": s.nodes,
                "leaves": s.leaves,
                "empty_leaves": s.empty_leaves,
                "depth": s.depth,
                "primitive_references": s.primitive_references,
                "notes": s.notes,
                "sah_cost": s.sah_cost,
                "memory_bytes": s.memory_bytes,
                "build_ms": s.build_ms,
                "leaf_size_histogram": s.leaf_size_histogram,
                "probe": {
                    "workload": format!("primary {PROBE_SIZE}x{PROBE_SIZE}"),
                    "rays": work.queries,
                    "nodes_per_ray": work.mean(work.nodes_visited),
                    "boxes_per_ray": work.mean(work.boxes_tested),
                    "prims_per_ray": work.mean(work.prims_tested),
                    "cells_per_ray": work.mean(work.cells_walked),
                    "duplicates_skipped_per_ray": work.mean(work.duplicates_skipped),
                },
            }))
        })
        .collect()
}

/// The probe's work, subset by subset until [`PROBE_BUDGET`] is passed (integer totals: the
/// same figures as one pass over all rays when it is not).
fn probe_counters(accel: &dyn Accel, rays: &[rayscope_core::geometry::Ray]) -> WorkTotals {
    let mut total = WorkTotals::default();
    for first in 0..PROBE_SUBSETS {
        let subset: Vec<_> = rays.iter().skip(first).step_by(PROBE_SUBSETS).copied().collect();
        total.extend(accel.closest_hits_counted(&subset).iter().map(|(_, s)| s));
        if total.steps() > PROBE_BUDGET {
            break;
        }
    }
    total
}

fn print_table(mesh: &Mesh, rows: &[Value], options: &BuildOptions) -> Result<(), String> {
    let mut s = String::new();
    let skipped = match mesh.skipped_elements {
        0 => String::new(),
        n => format!("; {n} records that are not faces skipped"),
    };
    let _ = writeln!(
        s,
        "{}: {} triangles ({} dropped as degenerate or non-finite{skipped})\n",
        mesh.name,
        mesh.faces.len(),
        mesh.dropped()
    );
    let _ = writeln!(
        s,
        "{:<13} {:>7} {:>7} {:>6} {:>5} {:>9} {:>8} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "accel",
        "nodes",
        "leaves",
        "empty",
        "depth",
        "refs/prim",
        "SAH cost",
        "memory KiB",
        "build ms",
        "nodes/ray",
        "cells/ray",
        "prims/ray",
        "dups/ray"
    );
    for r in rows {
        let f = |v: &Value| v.as_f64().unwrap_or(0.0);
        let u = |v: &Value| v.as_u64().unwrap_or(0);
        let refs_per_prim = f(&r["primitive_references"]) / f(&r["triangles"]).max(1.0);
        let sah = r["sah_cost"].as_f64().map_or("-".to_string(), |c| format!("{c:.2}"));
        let p = &r["probe"];
        let _ = writeln!(
            s,
            "{:<13} {:>7} {:>7} {:>6} {:>5} {:>9.2} {:>8} {:>10.1} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2}",
            r["accel"].as_str().unwrap_or("?"),
            u(&r["nodes"]),
            u(&r["leaves"]),
            u(&r["empty_leaves"]),
            u(&r["depth"]),
            refs_per_prim,
            sah,
            f(&r["memory_bytes"]) / 1024.0,
            f(&r["build_ms"]),
            f(&p["nodes_per_ray"]),
            f(&p["cells_per_ray"]),
            f(&p["prims_per_ray"]),
            f(&p["duplicates_skipped_per_ray"]),
        );
    }
    let all = u64::from(PROBE_SIZE * PROBE_SIZE);
    for r in rows.iter().filter(|r| r["probe"]["rays"].as_u64().is_some_and(|n| n < all)) {
        let (name, n) = (r["accel"].as_str().unwrap_or("?"), r["probe"]["rays"].as_u64().unwrap_or(0));
        let _ = writeln!(
            s,
            "({name}: per-ray figures over {n} of the {all} probe rays, spread over the image: its work budget ran out)"
        );
    }
    let (b, kd) = (&options.bvh, &options.kd);
    let packed = options.layout != Layout::Bvh2;
    let per = if packed { " per four-triangle leaf test" } else { "" };
    let _ = writeln!(
        s,
        "\nPer ray: closest hit on the standard view at {PROBE_SIZE}x{PROBE_SIZE}; dups = repeated primitive tests saved by mailboxing.
A grid's nodes and leaves are its cells and non-empty cells. SAH costs use each structure's own constants
(BVH, {} layout: C_trav {}, C_isect {}{per}; k-d tree: K_T {}, K_I {}), so compare them within a family.",
        options.layout.name(),
        b.c_trav,
        b.c_isect,
        kd.c_trav,
        kd.c_isect
    );
    emit(&s)
}
