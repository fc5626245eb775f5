//! `rayscope stats`: build structures and print what they look like.

use rayscope_core::accel::{Accel, QueryStats};
use rayscope_core::mesh::Mesh;
use rayscope_core::workload;
use serde_json::{Value, json};

use std::fmt::Write;

use super::{accel_names, build, emit};
use crate::args::{AccelArgs, StatsArgs};
use crate::mesh_source;

/// Side of the short primary workload whose per-ray counters the table reports.
const PROBE_SIZE: u32 = 256;

/// Run `rayscope stats`.
pub fn run(args: &StatsArgs) -> Result<(), String> {
    let mesh = mesh_source::load(&args.mesh)?;
    let rows = collect(&mesh, &args.accel)?;
    if args.json {
        let out = if rows.len() == 1 && args.accel.accel != "all" { rows[0].clone() } else { Value::Array(rows) };
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| e.to_string())?);
    } else {
        print_table(&mesh, &rows)?;
    }
    Ok(())
}

/// `rayscope` with no arguments: the help, then the BVH family on the bundled bunny.
pub fn default_view(cmd: &mut clap::Command) -> Result<(), String> {
    emit(&format!(
        "{}\nStatistics of the bundled Stanford bunny (`rayscope stats bunny --accel all`):\n\n",
        cmd.render_help()
    ))?;
    let args = StatsArgs {
        mesh: "bunny".into(),
        accel: AccelArgs {
            accel: "all".into(),
            bins: 16,
            longest_axis_only: false,
            c_trav: 1.0,
            c_isect: 1.0,
            max_leaf: 8,
            watertight: false,
            grid_density: 2.0,
            grid_res: None,
            octree_leaf: 8,
            kd_c_trav: 1.0,
            kd_c_isect: 1.5,
            kd_depth: None,
            octree_depth: None,
            layout: crate::args::Layout::Bvh2,
            threads: None,
        },
        json: false,
    };
    run(&args)
}

/// One JSON object per structure.
fn collect(mesh: &Mesh, args: &AccelArgs) -> Result<Vec<Value>, String> {
    let pool = args.pool()?;
    let probe = workload::primary_rays(&mesh.vertex_bounds(), PROBE_SIZE, PROBE_SIZE);
    accel_names(&args.accel)
        .iter()
        .map(|name| {
            let (accel, _) = build(mesh, name, args, &pool)?;
            let s = accel.stats();
            let work = pool.install(|| probe_counters(accel.as_ref(), &probe));
            let n = probe.len().max(1) as f64;
            Ok(json!({
                "mesh": mesh.name,
                "triangles": mesh.faces.len(),
                "triangles_dropped": mesh.dropped(),
                "accel": s.accel,
                "layout": s.layout,
                "nodes": s.nodes,
                "leaves": s.leaves,
                "empty_leaves": s.empty_leaves,
                "depth": s.depth,
                "primitive_references": s.primitive_references,
                "sah_cost": s.sah_cost,
                "memory_bytes": s.memory_bytes,
                "build_ms": s.build_ms,
                "leaf_size_histogram": s.leaf_size_histogram,
                "probe": {
                    "workload": format!("primary {PROBE_SIZE}x{PROBE_SIZE}"),
                    "nodes_per_ray": work.nodes_visited as f64 / n,
                    "boxes_per_ray": work.boxes_tested as f64 / n,
                    "prims_per_ray": work.prims_tested as f64 / n,
                    "cells_per_ray": work.cells_walked as f64 / n,
                    "duplicates_skipped_per_ray": work.duplicates_skipped as f64 / n,
                },
            }))
        })
        .collect()
}

fn probe_counters(accel: &dyn Accel, rays: &[rayscope_core::geometry::Ray]) -> QueryStats {
    let mut total = QueryStats::default();
    for (_, s) in accel.closest_hits_counted(rays) {
        total += s;
    }
    total
}

fn print_table(mesh: &Mesh, rows: &[Value]) -> Result<(), String> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} triangles ({} dropped as degenerate or non-finite)\n",
        mesh.name,
        mesh.faces.len(),
        mesh.dropped()
    );
    let _ = writeln!(
        s,
        "{:<14} {:>8} {:>8} {:>6} {:>10} {:>11} {:>10} {:>11} {:>11} {:>11}",
        "accel",
        "nodes",
        "leaves",
        "depth",
        "SAH cost",
        "memory KiB",
        "build ms",
        "nodes/ray",
        "cells/ray",
        "prims/ray"
    );
    for r in rows {
        let _ = writeln!(
            s,
            "{:<14} {:>8} {:>8} {:>6} {:>10} {:>11.1} {:>10.2} {:>11.2} {:>11.2} {:>11.2}",
            r["accel"].as_str().unwrap_or("?"),
            r["nodes"].as_u64().unwrap_or(0),
            r["leaves"].as_u64().unwrap_or(0),
            r["depth"].as_u64().unwrap_or(0),
            r["sah_cost"].as_f64().map_or("-".to_string(), |c| format!("{c:.2}")),
            r["memory_bytes"].as_f64().unwrap_or(0.0) / 1024.0,
            r["build_ms"].as_f64().unwrap_or(0.0),
            r["probe"]["nodes_per_ray"].as_f64().unwrap_or(0.0),
            r["probe"]["cells_per_ray"].as_f64().unwrap_or(0.0),
            r["probe"]["prims_per_ray"].as_f64().unwrap_or(0.0),
        );
    }
    let _ = writeln!(
        s,
        "\n(nodes, cells and primitive tests per ray: closest hit on the standard view at {PROBE_SIZE}x{PROBE_SIZE}; nodes and leaves of a grid are cells and non-empty cells)"
    );
    emit(&s)
}
