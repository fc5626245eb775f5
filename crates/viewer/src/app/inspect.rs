//! The BVH node inspector: pick a node by clicking the image (at the depth the overlay shows),
//! step to its parent and children with the arrow keys (as Scotty3D's BVH mode does), and read
//! its split: the boxes, counts and areas, the SAH terms with the numbers filled in, and the
//! binned SAH bucket plot of its primitives (every candidate plane per axis, the cheapest
//! marked).

use std::sync::Arc;

use egui::{Color32, Stroke, Ui};
use egui_plot::{HLine, Line, Plot, Points};
use rayscope_core::Primitive;
use rayscope_core::accel::Inspect;
use rayscope_core::accel::bvh::inspect::{BucketSweep, SahTerms, Topology};
use rayscope_core::accel::bvh::{Builder, Bvh};
use rayscope_core::geometry::{Aabb, Ray};

use super::overlay::{Projector, draw_box, draw_plane, draw_shape};
use super::scene::Built;

/// What the inspector reads of a BVH over any primitive: its nodes, its primitives by slot
/// (node ranges index them), and its topology.
#[derive(Clone, Copy)]
pub struct BvhOf<'a> {
    /// The binary tree.
    pub bvh: &'a Bvh,
    /// Its primitives, by slot.
    pub prims: &'a dyn Inspect,
    /// Parents, depths, subtree ranges.
    pub topo: &'a Topology,
}

impl BvhOf<'_> {
    /// The boxes of the primitives in `node`'s subtree.
    fn boxes(&self, node: usize) -> Vec<Aabb> {
        let (first, count) = (self.topo.first[node], self.topo.count[node]);
        (first..first + count).filter_map(|s| self.prims.slot_shape(s)).map(|p| p.0.bounds()).collect()
    }
}

/// The BVH and its topology, when the built structure is one.
pub fn bvh_of(built: Option<&Built>) -> Option<BvhOf<'_>> {
    let built = built?;
    let bvh = built.structure.bvh()?;
    Some(BvhOf { bvh, prims: built.structure.inspect(), topo: built.topology.as_ref()? })
}

/// The node a ray picks at `depth`: from the root, into the child whose box the ray enters
/// first, until that depth or a leaf. `None` when the ray misses the root.
pub fn pick(bvh: &Bvh, ray: &Ray, depth: u32) -> Option<usize> {
    let nodes = &bvh.nodes;
    nodes.first()?.bounds().slab(ray, ray.t_max)?;
    let mut i = 0;
    for _ in 0..depth {
        let Some(kids) = Topology::children(nodes, i) else { break };
        let hit = kids.iter().filter_map(|&k| nodes[k].bounds().slab(ray, ray.t_max).map(|(t, _)| (k, t)));
        match hit.min_by(|a, b| a.1.total_cmp(&b.1)) {
            Some((k, _)) => i = k,
            None => break,
        }
    }
    Some(i)
}

/// Arrow keys: up to the parent, left / right to the children.
pub fn step(bvh: &Bvh, topo: &Topology, node: usize, ui: &Ui) -> usize {
    let nodes = &bvh.nodes;
    let pressed = |k: egui::Key| ui.input(|i| i.key_pressed(k));
    if pressed(egui::Key::ArrowUp) && topo.parent[node] != u32::MAX {
        return topo.parent[node] as usize;
    }
    if let Some([a, b]) = Topology::children(nodes, node) {
        if pressed(egui::Key::ArrowLeft) {
            return a;
        }
        if pressed(egui::Key::ArrowRight) {
            return b;
        }
    }
    node
}

/// Colours of the x, y and z planes (bucket plot and the planes drawn on the node).
const AXIS_COLORS: [Color32; 3] =
    [Color32::from_rgb(230, 80, 80), Color32::from_rgb(80, 200, 80), Color32::from_rgb(90, 140, 255)];

/// Colours of the selected node and its two children.
pub const SELECTED: Color32 = Color32::WHITE;
/// First child.
pub const CHILD_A: Color32 = Color32::from_rgb(255, 150, 40);
/// Second child.
pub const CHILD_B: Color32 = Color32::from_rgb(60, 200, 255);

/// Most triangles of the selected node outlined.
const MAX_TRIANGLES: usize = 3000;

/// Draw the selected node's box and its children's, and outline its primitives (coloured by
/// the child that holds them).
pub fn draw_selection(painter: &egui::Painter, projector: &Projector, serial: u64, b: BvhOf, node: usize) {
    let (nodes, topo) = (&b.bvh.nodes, b.topo);
    let kids = Topology::children(nodes, node);
    let (first, count) = (topo.first[node], topo.count[node]);
    for slot in (first..first + count).take(MAX_TRIANGLES) {
        let Some((shape, _)) = b.prims.slot_shape(slot) else { continue };
        let in_a = kids.is_some_and(|[a, _]| slot < topo.first[a] + topo.count[a]);
        let color = match kids {
            None => SELECTED,
            Some(_) if in_a => CHILD_A,
            Some(_) => CHILD_B,
        }
        .gamma_multiply(0.6);
        draw_shape(painter, projector, &shape, Stroke::new(0.8, color));
    }
    if let Some([a, b]) = Topology::children(nodes, node) {
        draw_box(painter, projector, &nodes[a].bounds(), Stroke::new(1.5, CHILD_A));
        draw_box(painter, projector, &nodes[b].bounds(), Stroke::new(1.5, CHILD_B));
    }
    draw_box(painter, projector, &nodes[node].bounds(), Stroke::new(2.5, SELECTED));
    // The candidate planes of the bucket sweep on the node's box (the cheapest bright), where
    // the builder chose from them.
    if kids.is_some() && count <= 20_000 {
        let sweep = sweep_of(painter.ctx(), serial, b, node);
        let b = nodes[node].bounds();
        for &axis in &sweep.axes {
            for k in 0..sweep.bins - 1 {
                if sweep.costs[axis][k].is_some() {
                    let faint = Stroke::new(0.6, AXIS_COLORS[axis].gamma_multiply(0.35));
                    draw_plane(painter, projector, &b, axis, sweep.position(axis, k), faint);
                }
            }
        }
        if let Some((axis, k, _)) = sweep.best {
            draw_plane(painter, projector, &b, axis, sweep.position(axis, k), Stroke::new(2.0, AXIS_COLORS[axis]));
        }
    }
}

/// The bucket sweep of `node`'s primitives, computed once per build (`serial`) and node and
/// kept in the context's memory: the panel and the planes drawn on the image read it every
/// frame.
fn sweep_of(ctx: &egui::Context, serial: u64, b: BvhOf, node: usize) -> Arc<BucketSweep> {
    let id = egui::Id::NULL.with(("bucket-sweep", serial, node));
    if let Some(s) = ctx.data(|d| d.get_temp::<Arc<BucketSweep>>(id)) {
        return s;
    }
    let sweep = Arc::new(BucketSweep::of(&b.boxes(node), &b.bvh.params));
    ctx.data_mut(|d| d.insert_temp(id, sweep.clone()));
    sweep
}

/// The inspector panel's contents for `node`.
pub fn panel(ui: &mut Ui, serial: u64, b: BvhOf, node: usize) {
    let (nodes, params, topo) = (&b.bvh.nodes, &b.bvh.params, b.topo);
    let n = &nodes[node];
    ui.horizontal(|ui| {
        ui.vertical(|ui| {
            ui.set_width(420.0);
            ui.strong(format!("node {node} · depth {} · {} primitives", topo.depth[node], topo.count[node]));
            ui.label(format!("S_N = {:.4} (surface area of its box)", n.bounds().surface_area()));
            ui.small("keys: Up = parent, Left = first child, Right = second child; click the image to pick");
            match SahTerms::of_node(nodes, topo, node, params) {
                Some(t) => {
                    ui.colored_label(CHILD_A, format!("A: {} primitives, S_A = {:.4}", t.n_a, t.s_a));
                    ui.colored_label(CHILD_B, format!("B: {} primitives, S_B = {:.4}", t.n_b, t.s_b));
                    ui.label("C_trav + S_A/S_N·N_A·C_isect + S_B/S_N·N_B·C_isect");
                    ui.monospace(format!(
                        "= {:.2} + {:.3}·{}·{:.2} + {:.3}·{}·{:.2}",
                        t.c_trav,
                        t.s_a / t.s_n,
                        t.n_a,
                        t.c_isect,
                        t.s_b / t.s_n,
                        t.n_b,
                        t.c_isect
                    ));
                    ui.monospace(format!("= {:.3}   (as a leaf: N·C_isect = {:.2})", t.cost(), t.leaf_cost()));
                }
                None => {
                    ui.label(format!("a leaf: first primitive {}, count {}", n.index, n.count));
                }
            }
        });
        let sweep = sweep_of(ui.ctx(), serial, b, node);
        let actual = SahTerms::of_node(nodes, topo, node, params).map(|t| t.cost());
        ui.vertical(|ui| {
            bucket_plot(ui, &sweep, actual);
            ui.label(sweep.explain(params));
            ui.small("on the image: every candidate plane faint, the cheapest bright, in its axis's colour");
            if params.builder != Builder::BinnedSah {
                ui.small(format!(
                    "this tree was built by {}: the plot shows what binned SAH would choose here",
                    params.builder.label()
                ));
            }
            let axis = sweep.best.map_or(sweep.axes[0], |b| b.0);
            let counts: Vec<String> = sweep.counts[axis].iter().map(u32::to_string).collect();
            ui.small(format!("primitives per {} bucket: {}", ["x", "y", "z"][axis], counts.join(" ")));
        });
    });
}

/// The bucket plot: cost of every candidate plane per axis against its position along the
/// centre bounds (0 to 1), the cheapest marked, with the leaf cost and this node's own split.
fn bucket_plot(ui: &mut Ui, sweep: &BucketSweep, actual: Option<f64>) {
    let colors = AXIS_COLORS;
    // The key is a row under the plot: a legend inside it would cover the curves.
    ui.horizontal(|ui| {
        for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
            let tried = if sweep.axes.contains(&axis) { "" } else { " (not tried)" };
            ui.colored_label(colors[axis], format!("— {name} planes{tried}"));
        }
        ui.colored_label(Color32::GRAY, "— leaf N·C_isect");
        ui.colored_label(Color32::YELLOW, "— this split");
        ui.label("circled: the cheapest plane");
    });
    let top = sweep.costs.iter().flatten().flatten().fold(sweep.leaf_cost, |m, &c| m.max(c));
    Plot::new("buckets")
        .height(170.0)
        .width(460.0)
        .allow_scroll(false)
        .x_axis_label("plane position across the centre bounds")
        .y_axis_label("SAH cost")
        .include_y(0.0)
        .include_y(top * 1.1)
        .include_x(0.0)
        .include_x(1.0)
        .show(ui, |plot| {
            for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
                let points: Vec<[f64; 2]> = (sweep.costs[axis].iter().enumerate())
                    .filter_map(|(k, c)| c.map(|c| [(k + 1) as f64 / sweep.bins as f64, c]))
                    .collect();
                let label = format!("{name} planes");
                plot.line(Line::new(label.clone(), points.clone()).color(colors[axis]));
                plot.points(Points::new(label, points).color(colors[axis]).radius(2.0));
            }
            if let Some((axis, k, c)) = sweep.best {
                let at = [(k + 1) as f64 / sweep.bins as f64, c];
                plot.points(Points::new("cheapest", vec![at]).color(colors[axis]).radius(7.0).filled(false));
            }
            plot.hline(HLine::new("leaf N·C_isect", sweep.leaf_cost).color(Color32::GRAY));
            if let Some(a) = actual {
                plot.hline(HLine::new("this split", a).color(Color32::YELLOW));
            }
        });
}
