//! What `rayscope bench` reports, typed: one [`Report`] per structure, the same rows for the
//! CPU and the GPU, serialized under the field names of `docs/workloads.md` for `--json` and
//! printed as the table otherwise.

use std::fmt::Write;

use rayscope_core::accel::WorkTotals;
use rayscope_core::geometry::Ray;
use rayscope_core::workload;
use serde::Serialize;

/// One structure's build and workloads.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// Mesh name.
    pub mesh: String,
    /// Faces as loaded.
    pub triangles: usize,
    /// Structure (`bvh-sah`, `grid`, ...).
    pub accel: &'static str,
    /// Memory layout traversed (the device layout with `--gpu` on a BVH).
    pub layout: String,
    /// `watertight` or `mt`.
    pub triangle_test: &'static str,
    /// CPU threads.
    pub threads: usize,
    /// `cpu` or the adapter's description.
    pub device: String,
    /// How the workloads were timed (`wall-clock`, `gpu-timestamps`).
    pub timing: &'static str,
    /// Median build time.
    pub build_ms: f64,
    /// Bytes of the CPU structure.
    pub memory_bytes: usize,
    /// Bytes uploaded to the device (structure and triangles, in its device layout; GPU only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub device_bytes: Option<u64>,
    /// SAH cost (structures that have one).
    pub sah_cost: Option<f64>,
    /// Timed runs per figure.
    pub runs: usize,
    /// The workloads measured.
    pub workloads: Workloads,
}

/// The standard workloads; those not run are left out.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Workloads {
    /// The standard camera's rays.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub primary: Option<RayRow>,
    /// The same image with its rays made on the device (GPU only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub primary_raygen: Option<RayRow>,
    /// One bounce from the primary hits.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diffuse: Option<RayRow>,
    /// Random rays through the mesh's box.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub random: Option<RayRow>,
    /// Closest-point queries.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<PointsRow>,
}

/// A ray workload.
#[derive(Clone, Debug, Serialize)]
pub struct RayRow {
    /// Rays traced.
    pub rays: usize,
    /// Rays no query answers (NaN or infinite components, zero direction): counted, as
    /// `trace` counts them in files; the standard generators should never make one.
    pub unusable_rays: usize,
    /// Closest hits per second, millions.
    pub mrays_per_s: f64,
    /// Any hits per second, millions (none for device-made rays).
    pub any_hit_mrays_per_s: Option<f64>,
    /// Nodes visited per ray.
    pub nodes_per_ray: f64,
    /// Boxes tested per ray.
    pub boxes_per_ray: f64,
    /// Primitives tested per ray.
    pub prims_per_ray: f64,
    /// Grid cells walked per ray.
    pub cells_per_ray: f64,
    /// Repeated tests saved by mailboxing per ray.
    pub duplicates_skipped_per_ray: f64,
    /// Rays that hit.
    pub hits: usize,
    /// The BVH kernels' own count of their memory work (GPU only).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub memory: Option<MemoryWork>,
}

/// Memory work per ray, as a BVH kernel counts it (docs/workloads.md).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MemoryWork {
    /// Bytes of nodes loaded.
    pub node_bytes_per_ray: f64,
    /// Bytes of triangles loaded.
    pub triangle_bytes_per_ray: f64,
    /// Loads whose address comes from the load before.
    pub dependent_steps_per_ray: f64,
}

/// The closest-point workload.
#[derive(Clone, Debug, Serialize)]
pub struct PointsRow {
    /// Queries answered.
    pub queries: usize,
    /// Queries per second, millions.
    pub mqueries_per_s: f64,
    /// Nodes visited per query.
    pub nodes_per_query: f64,
    /// Primitives tested per query.
    pub prims_per_query: f64,
    /// Grid cells walked per query.
    pub cells_per_query: f64,
}

impl RayRow {
    /// A row from timings (seconds for all rays; `any_seconds` `None` where not timed) and work.
    pub fn new(rays: &[Ray], seconds: f64, any_seconds: Option<f64>, work: &WorkTotals, hits: usize) -> Self {
        let n = rays.len() as f64;
        Self {
            rays: rays.len(),
            unusable_rays: workload::unusable_rays(rays).map_or(0, |(count, _)| count),
            mrays_per_s: n / seconds / 1e6,
            any_hit_mrays_per_s: any_seconds.map(|s| n / s / 1e6),
            nodes_per_ray: work.mean(work.nodes_visited),
            boxes_per_ray: work.mean(work.boxes_tested),
            prims_per_ray: work.mean(work.prims_tested),
            cells_per_ray: work.mean(work.cells_walked),
            duplicates_skipped_per_ray: work.mean(work.duplicates_skipped),
            hits,
            memory: None,
        }
    }
}

impl PointsRow {
    /// A row from the time for all queries and their work.
    pub fn new(queries: usize, seconds: f64, work: &WorkTotals) -> Self {
        Self {
            queries,
            mqueries_per_s: queries as f64 / seconds / 1e6,
            nodes_per_query: work.mean(work.nodes_visited),
            prims_per_query: work.mean(work.prims_tested),
            cells_per_query: work.mean(work.cells_walked),
        }
    }
}

impl Workloads {
    /// The ray rows by name, in the table's order.
    pub fn rays(&self) -> impl Iterator<Item = (&'static str, &RayRow)> {
        let rows = [("primary", &self.primary), ("primary_raygen", &self.primary_raygen)];
        let rows = rows.into_iter().chain([("diffuse", &self.diffuse), ("random", &self.random)]);
        rows.filter_map(|(name, row)| row.as_ref().map(|r| (name, r)))
    }
}

/// The reports as the table `bench` prints without `--json`.
pub fn table(reports: &[Report]) -> String {
    let mut s = String::new();
    for r in reports {
        let sah = r.sah_cost.map_or("-".to_string(), |c| format!("{c:.2}"));
        let device = r.device_bytes.map_or(String::new(), |b| format!(" ({:.1} KiB on the device)", b as f64 / 1024.0));
        let _ = writeln!(
            s,
            "{} ({} triangles), {}, {} test, on {} ({} CPU threads): build {:.2} ms, {:.1} KiB{device}, SAH cost {sah}",
            r.mesh,
            r.triangles,
            r.accel,
            r.triangle_test,
            r.device,
            r.threads,
            r.build_ms,
            r.memory_bytes as f64 / 1024.0,
        );
        let _ = writeln!(
            s,
            "  {:<14} {:>9} {:>12} {:>12} {:>10} {:>10} {:>10} {:>9}",
            "workload", "rays", "Mrays/s", "any Mrays/s", "nodes/ray", "cells/ray", "prims/ray", "hits"
        );
        for (name, v) in r.workloads.rays() {
            let any = v.any_hit_mrays_per_s.map_or("-".into(), |a| format!("{a:.2}"));
            let _ = writeln!(
                s,
                "  {name:<14} {:>9} {:>12.2} {any:>12} {:>10.2} {:>10.2} {:>10.2} {:>9}",
                v.rays, v.mrays_per_s, v.nodes_per_ray, v.cells_per_ray, v.prims_per_ray, v.hits
            );
        }
        if let Some(p) = &r.workloads.points {
            let _ = writeln!(
                s,
                "  {:<14} {:>9} {:>12.2} {:>12} {:>10.2} {:>10.2} {:>10.2} {:>9}",
                "points",
                p.queries,
                p.mqueries_per_s,
                "-",
                p.nodes_per_query,
                p.cells_per_query,
                p.prims_per_query,
                "-"
            );
        }
        let memory: Vec<String> = (r.workloads.rays())
            .filter_map(|(name, v)| v.memory.map(|m| (name, m)))
            .map(|(name, m)| {
                format!(
                    "{name} {:.0} B nodes + {:.0} B triangles in {:.1} dependent loads",
                    m.node_bytes_per_ray, m.triangle_bytes_per_ray, m.dependent_steps_per_ray
                )
            })
            .collect();
        if !memory.is_empty() {
            let _ = writeln!(s, "  memory per ray ({} kernel's count): {}", r.layout, memory.join("; "));
        }
        let points =
            if r.workloads.points.is_some() { "Mq/s for points: closest-point queries per second; " } else { "" };
        let runs = if r.runs == 1 { "one run".to_string() } else { format!("median of {} runs", r.runs) };
        let _ = writeln!(s, "  ({points}{runs} after a warm-up; {})", r.timing);
    }
    s
}
