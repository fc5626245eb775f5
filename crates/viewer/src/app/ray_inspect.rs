//! The ray inspector: a clicked pixel's ray traced on the CPU with a [`Recorder`], then drawn
//! step by step over the image — BVH nodes visited (numbered in order) and culled, k-d tree
//! split planes crossed and leaves searched, octree cells, the grid's voxel walk, the
//! primitives tested and the hit — and listed as text.

use egui::{Color32, Stroke, Ui};
use glam::Vec3;
use rayscope_core::accel::{Hit, Recorder, Step};
use rayscope_core::geometry::{Aabb, Ray, Triangle};
use rayscope_core::render::Sample;
use rayscope_core::select::Structure;

use super::overlay::{Projector, draw_box};

/// What one ray did.
pub struct RayInspection {
    /// The pixel it goes through.
    pub pixel: [u32; 2],
    /// The ray.
    pub ray: Ray,
    /// Its closest hit.
    pub hit: Option<Hit>,
    /// Its steps and counts.
    pub rec: Recorder,
    /// What the image's tracer (the GPU, usually) found and counted for that pixel.
    pub frame_sample: Sample,
    /// k-d tree node regions (empty for other structures).
    kd_regions: Vec<Aabb>,
}

/// Colours: visited, culled, tested primitives, the ray, split planes.
const VISITED: Color32 = Color32::from_rgb(90, 230, 120);
const CULLED: Color32 = Color32::from_rgb(230, 70, 70);
const TESTED: Color32 = Color32::from_rgb(255, 220, 60);
const RAY: Color32 = Color32::from_rgb(255, 80, 255);
const PLANE: Color32 = Color32::from_rgb(180, 120, 255);
/// Steps drawn with their number (more would hide the image).
const NUMBERED: usize = 60;

impl RayInspection {
    /// Trace `ray` through `s`, recording.
    pub fn new(s: &Structure, ray: Ray, pixel: [u32; 2], frame_sample: Sample) -> Self {
        let mut rec = Recorder::default();
        let hit = s.accel().closest_hit_recorded(&ray, &mut rec);
        let kd_regions = if let Structure::KdTree(k) = s { k.node_bounds() } else { Vec::new() };
        Self { pixel, ray, hit, rec, frame_sample, kd_regions }
    }
}

/// The triangle in slot `slot` of the structure's primitive array, and its mesh id.
fn primitive(s: &Structure, slot: u32) -> (Triangle, u32) {
    let i = slot as usize;
    match s {
        Structure::Bvh(b) => (b.primitives()[i], b.ids()[i]),
        Structure::KdTree(k) => (k.primitives()[i], k.ids()[i]),
        Structure::Grid(g) => (g.primitives()[i], g.ids()[i]),
        Structure::Octree(o) => (o.primitives()[i], o.ids()[i]),
    }
}

/// A node's box (BVH, octree) or region (k-d tree).
fn node_box(s: &Structure, insp: &RayInspection, i: u32) -> Option<Aabb> {
    match s {
        Structure::Bvh(b) => Some(b.bvh().nodes[i as usize].bounds()),
        Structure::Octree(o) => Some(o.nodes()[i as usize].bounds()),
        Structure::KdTree(_) => insp.kd_regions.get(i as usize).copied(),
        Structure::Grid(_) => None,
    }
}

/// Draw the inspection over the image.
pub fn draw(painter: &egui::Painter, projector: &Projector, s: &Structure, insp: &RayInspection) {
    let font = egui::FontId::monospace(11.0);
    let mut order = 0;
    for step in &insp.rec.steps {
        let (region, color, width) = match *step {
            Step::Visit(i) => (node_box(s, insp, i), VISITED, 1.2),
            Step::Cull(i) => (node_box(s, insp, i), CULLED, 0.8),
            Step::Cell(c) => match s {
                Structure::Grid(g) => (Some(g.cell_box(c.into())), VISITED, 1.2),
                _ => (None, VISITED, 1.0),
            },
            Step::Prim(slot) => {
                let (t, _) = primitive(s, slot);
                for (a, b) in [(t.v0, t.v1), (t.v1, t.v2), (t.v2, t.v0)] {
                    if let Some(seg) = projector.segment(a, b) {
                        painter.line_segment(seg, Stroke::new(1.5, TESTED));
                    }
                }
                continue;
            }
        };
        let Some(b) = region else { continue };
        // k-d tree inner nodes: the split plane, drawn inside the node's region.
        if let (Structure::KdTree(k), Step::Visit(i)) = (s, step)
            && !k.nodes()[*i as usize].is_leaf()
        {
            draw_plane(painter, projector, &b, k.nodes()[*i as usize].axis(), k.nodes()[*i as usize].split());
        } else {
            draw_box(painter, projector, &b, Stroke::new(width, color));
        }
        if !matches!(step, Step::Cull(_)) {
            order += 1;
            if order <= NUMBERED
                && let Some([p, _]) = projector.segment(b.min, b.min)
            {
                painter.text(p, egui::Align2::LEFT_TOP, order.to_string(), font.clone(), color);
            }
        }
    }
    let end = insp.hit.map_or(64.0, |h| h.t);
    if let Some(seg) = projector.segment(insp.ray.at(0.0) + insp.ray.direction * 1e-3, insp.ray.at(end)) {
        painter.line_segment(seg, Stroke::new(2.0, RAY));
    }
    if let Some(h) = insp.hit
        && let Some([p, _]) = projector.segment(insp.ray.at(h.t), insp.ray.at(h.t))
    {
        painter.circle_stroke(p, 5.0, Stroke::new(2.0, RAY));
    }
}

/// The split plane `axis = split` clipped to the region `b`, as a rectangle.
fn draw_plane(painter: &egui::Painter, projector: &Projector, b: &Aabb, axis: usize, split: f32) {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let corner = |cu: f32, cv: f32| {
        let mut p = Vec3::ZERO;
        p[axis] = split;
        p[u] = cu;
        p[v] = cv;
        p
    };
    let q = [
        corner(b.min[u], b.min[v]),
        corner(b.max[u], b.min[v]),
        corner(b.max[u], b.max[v]),
        corner(b.min[u], b.max[v]),
    ];
    for k in 0..4 {
        if let Some(seg) = projector.segment(q[k], q[(k + 1) % 4]) {
            painter.line_segment(seg, Stroke::new(1.5, PLANE));
        }
    }
}

/// The inspector's text: a summary and every step in order.
pub fn panel(ui: &mut Ui, s: &Structure, insp: &RayInspection) {
    let st = &insp.rec.stats;
    let culled = insp.rec.steps.iter().filter(|s| matches!(s, Step::Cull(_))).count();
    ui.strong(format!(
        "ray through pixel {}, {}: {} nodes visited, {culled} culled, {} cells walked, {} primitives tested, {} repeats skipped",
        insp.pixel[0], insp.pixel[1], st.nodes_visited, st.cells_walked, st.prims_tested, st.duplicates_skipped
    ));
    match insp.hit {
        Some(h) => ui.label(format!("hit: triangle {} at t = {:.5} (u {:.3}, v {:.3})", h.prim, h.t, h.uv.x, h.uv.y)),
        None => ui.label("no hit"),
    };
    let f = &insp.frame_sample;
    ui.small(format!(
        "the image's tracer at this pixel: {} nodes or cells, {} primitives, {}",
        f.nodes,
        f.prims,
        f.hit.map_or("no hit".into(), |h| format!("triangle {}", h.prim))
    ));
    // The steps fill the dock (resizable), scrolling past its height.
    egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
        for (k, step) in insp.rec.steps.iter().enumerate() {
            let text = match *step {
                Step::Visit(i) => match s {
                    Structure::KdTree(kd) if !kd.nodes()[i as usize].is_leaf() => {
                        let n = kd.nodes()[i as usize];
                        format!("visit node {i}: split {} = {:.4}", ["x", "y", "z"][n.axis()], n.split())
                    }
                    _ => format!("visit node {i}"),
                },
                Step::Cull(i) => format!("cull node {i}"),
                Step::Cell(c) => format!("walk cell ({}, {}, {})", c[0], c[1], c[2]),
                Step::Prim(slot) => format!("test triangle {}", primitive(s, slot).1),
            };
            ui.monospace(format!("{:>4}  {text}", k + 1));
        }
    });
}
