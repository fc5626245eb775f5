//! The tree browser: the built tree (BVH, k-d or octree) as collapsible rows, each with its counts and
//! its share of the tree's SAH cost; "select" opens the node inspector on it, "frame" points
//! the camera at its box. Rows are drawn only when their parent is open, so large trees cost
//! nothing until expanded.

use super::panels::Dock;
use super::{ViewerApp, inspect, kd_inspect};
use egui::Ui;
use rayscope_core::accel::{NodeKind, NodeRef};

/// What a row asked for.
enum Action {
    Select(NodeRef),
    Frame(NodeRef),
}

/// The browser's contents.
pub fn panel(app: &mut ViewerApp, ui: &mut Ui) {
    let Some(built) = app.main.built.clone() else { return };
    let mut action = None;
    let (bvh, kd) = (inspect::bvh_of(Some(&built)), kd_inspect::kd_of(Some(&built)));
    egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| match (bvh, kd) {
        (Some(b), _) => {
            let terms = b.bvh.sah_terms();
            let total: f64 = terms.iter().sum();
            ui.small(format!("{} nodes; SAH cost {total:.2}, each row's share in %", b.bvh.nodes.len()));
            let row = |i: usize| {
                let n = &b.bvh.nodes[i];
                let prims = b.topo.count[i];
                let share = if total > 0.0 { 100.0 * terms.get(i).copied().unwrap_or(0.0) / total } else { 0.0 };
                let kind = if n.is_leaf() { "leaf" } else { "inner" };
                let children = if n.is_leaf() { Vec::new() } else { vec![i + 1, n.index as usize] };
                (format!("node {i} · {kind} · {prims} prims · {share:.2}% of SAH"), children)
            };
            tree(ui, 0, &row, &|i| NodeRef::Bvh(i as u32), &mut action);
        }
        (None, Some(k)) => {
            ui.small(format!("{} nodes", k.nodes().len()));
            let row = |i: usize| {
                let n = k.nodes()[i];
                if n.is_leaf() {
                    (format!("k-d node {i} · leaf · {} refs", n.count()), Vec::new())
                } else {
                    let axis = ["x", "y", "z"][n.axis()];
                    (format!("k-d node {i} · split {axis} = {:.4}", n.split()), vec![i + 1, n.above()])
                }
            };
            tree(ui, 0, &row, &|i| NodeRef::Kd(i as u32), &mut action);
        }
        (None, None) if matches!(built.levels.first().and_then(|l| l.first()), Some(NodeRef::Octree(_))) => {
            let inspect = built.structure.inspect();
            ui.small(format!("{} nodes", built.levels.iter().map(Vec::len).sum::<usize>()));
            let row = |i: usize| {
                let node = NodeRef::Octree(i as u32);
                let kids: Vec<usize> = inspect
                    .children(node)
                    .iter()
                    .filter_map(|k| match k {
                        NodeRef::Octree(j) => Some(*j as usize),
                        _ => None,
                    })
                    .collect();
                match inspect.node_kind(node) {
                    Some(NodeKind::Leaf(n)) => (format!("octree node {i} · leaf · {n} refs"), kids),
                    _ => (format!("octree node {i} · {} octants", kids.len()), kids),
                }
            };
            tree(ui, 0, &row, &|i| NodeRef::Octree(i as u32), &mut action);
        }
        _ => {
            ui.label("the tree browser shows BVHs, k-d trees and octrees (a grid has no tree)");
        }
    });
    match action {
        Some(Action::Select(node)) => {
            match node {
                NodeRef::Bvh(i) => app.selected = Some(i as usize),
                NodeRef::Kd(i) => app.kd_selected = Some(i),
                NodeRef::Octree(_) => app.cell_selected = Some(node),
                _ => {}
            }
            app.settings.click = super::ClickAction::Node;
            app.dock = Some(Dock::Node);
        }
        Some(Action::Frame(node)) => {
            if let Some(b) = built.structure.inspect().node_box(node) {
                app.camera.frame(&b);
            }
        }
        None => {}
    }
}

/// Node `i`'s row and, when open, its children's.
fn tree(
    ui: &mut Ui,
    i: usize,
    row: &dyn Fn(usize) -> (String, Vec<usize>),
    node: &dyn Fn(usize) -> NodeRef,
    action: &mut Option<Action>,
) {
    let (text, children) = row(i);
    let buttons = |ui: &mut Ui, action: &mut Option<Action>| {
        if ui.small_button("select").clicked() {
            *action = Some(Action::Select(node(i)));
        }
        if ui.small_button("frame").clicked() {
            *action = Some(Action::Frame(node(i)));
        }
    };
    if children.is_empty() {
        ui.horizontal(|ui| {
            ui.label(text);
            buttons(ui, action);
        });
        return;
    }
    let id = ui.make_persistent_id(("tree", i));
    egui::collapsing_header::CollapsingState::load_with_default_open(ui.ctx(), id, i == 0)
        .show_header(ui, |ui| {
            ui.label(text);
            buttons(ui, action);
        })
        .body(|ui| {
            for c in children {
                tree(ui, c, row, node, action);
            }
        });
}
