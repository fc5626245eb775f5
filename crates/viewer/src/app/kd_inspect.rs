//! The k-d node inspector: pick a node by clicking the image (the node at the overlay's depth
//! that the pixel's ray enters first, from the recorded traversal), and read its split: the
//! plane, the regions' areas, the primitives on each side (straddlers on both), and the SAH
//! terms with the empty-space bonus (`core::accel::kdtree::KdTerms`).

use egui::{Stroke, Ui};
use rayscope_core::Primitive;
use rayscope_core::accel::kdtree::{KdNode, KdTerms, KdTree};
use rayscope_core::accel::{NodeRef, Recorder};
use rayscope_core::geometry::{Aabb, Ray};
use rayscope_core::select::{Structure, StructureOf};

use super::inspect::{CHILD_A, CHILD_B, SELECTED};
use super::overlay::{Projector, draw_box, draw_plane};
use super::ray_inspect::colors;
use super::scene::{Built, Held};

/// What the inspector reads of a k-d tree over any primitive.
pub trait KdView {
    /// Its nodes.
    fn nodes(&self) -> &[KdNode];
    /// The region of node `i`.
    fn node_region(&self, i: usize) -> Option<Aabb>;
    /// The SAH terms of inner node `i`.
    fn node_terms(&self, i: usize) -> Option<KdTerms>;
}

impl<P: Primitive> KdView for KdTree<P> {
    fn nodes(&self) -> &[KdNode] {
        KdTree::nodes(self)
    }
    fn node_region(&self, i: usize) -> Option<Aabb> {
        KdTree::node_region(self, i)
    }
    fn node_terms(&self, i: usize) -> Option<KdTerms> {
        KdTree::node_terms(self, i)
    }
}

/// The k-d tree, when the built structure is one.
pub fn kd_of(built: Option<&Built>) -> Option<&dyn KdView> {
    match &built?.structure {
        Held::Mesh(Structure::MollerTrumbore(StructureOf::KdTree(k))) => Some(k),
        Held::Mesh(Structure::Watertight(StructureOf::KdTree(k))) => Some(k),
        Held::Shapes(StructureOf::KdTree(k)) => Some(k),
        _ => None,
    }
}

/// The first node at `depth` the ray's traversal enters (or the deepest it entered before
/// leaving that path), `None` when it enters none.
pub fn pick(built: &Built, ray: &Ray, depth: u32) -> Option<u32> {
    let mut rec = Recorder::default();
    built.structure.accel().closest_hit_recorded(ray, &mut rec);
    match built.entered_at_depth(&rec.steps, depth, |n| matches!(n, NodeRef::Kd(_)))? {
        NodeRef::Kd(i) => Some(i),
        _ => None,
    }
}

/// Draw the node's region, its plane and its children's regions.
pub fn draw(painter: &egui::Painter, projector: &Projector, kd: &dyn KdView, node: u32) {
    let i = node as usize;
    let Some(region) = kd.node_region(i) else { return };
    if let Some(n) = kd.nodes().get(i).filter(|n| !n.is_leaf()) {
        for (child, color) in [(i + 1, CHILD_A), (n.above(), CHILD_B)] {
            if let Some(b) = kd.node_region(child) {
                draw_box(painter, projector, &b, Stroke::new(1.2, color));
            }
        }
        draw_plane(painter, projector, &region, n.axis(), n.split(), Stroke::new(2.0, colors::PLANE));
    }
    draw_box(painter, projector, &region, Stroke::new(2.5, SELECTED));
}

/// The inspector panel for `node`.
pub fn panel(ui: &mut Ui, kd: &dyn KdView, node: u32) {
    let i = node as usize;
    let n = kd.nodes()[i];
    ui.strong(format!("k-d node {node}"));
    ui.small("click the image to pick the node its ray enters at the overlay's depth");
    let Some(t) = kd.node_terms(i) else {
        ui.label(format!("a leaf of {} primitive references", n.count()));
        return;
    };
    let axis = ["x", "y", "z"][t.axis];
    ui.label(format!("split {axis} = {:.4}; S_N = {:.4} (surface area of its region)", t.pos, t.s_n));
    ui.colored_label(CHILD_A, format!("below: {} primitives, S_B = {:.4}", t.n_below, t.s_below));
    ui.colored_label(CHILD_B, format!("above: {} primitives, S_A = {:.4}", t.n_above, t.s_above));
    ui.label(format!(
        "{} of the node's {} primitives straddle the plane and are listed on both sides",
        t.straddling(),
        t.n
    ));
    ui.label("λ · (K_T + K_I · (S_B/S_N · N_B + S_A/S_N · N_A))");
    ui.monospace(format!(
        "= {:.2} · ({:.2} + {:.2} · ({:.3}·{} + {:.3}·{}))",
        t.bonus,
        t.c_trav,
        t.c_isect,
        t.s_below / t.s_n,
        t.n_below,
        t.s_above / t.s_n,
        t.n_above
    ));
    ui.monospace(format!("= {:.3}   (as a leaf: K_I·N = {:.2})", t.cost(), t.leaf_cost()));
    if t.bonus < 1.0 {
        ui.label(format!("one side is empty: the empty-space bonus λ = {:.2} makes cutting it off cheaper", t.bonus));
    }
    ui.small("counts are of the primitives listed in each side's leaves; k-d costs use K_T, K_I and λ, not a BVH's constants");
}
