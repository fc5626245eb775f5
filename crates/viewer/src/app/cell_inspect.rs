//! The octree and grid inspector: pick the octree node a pixel's ray enters at the overlay's
//! depth, or the grid cell where the ray's hit counted, and read it: its box, its children
//! (octree) with the references below each, or the primitives it lists and how many of them
//! other cells list too (space partitions reference a primitive in every cell it crosses).
//! Everything is read through `core::accel::Inspect`, whatever the primitives.

use std::sync::Arc;

use egui::{Stroke, Ui};
use rayscope_core::accel::{NodeKind, NodeRef, Recorder, Step};
use rayscope_core::geometry::Ray;

use super::inspect::{CHILD_A, SELECTED};
use super::overlay::{Projector, draw_box, draw_shape};
use super::ray_inspect::colors;
use super::scene::Built;

/// True for the structures this inspector reads (octree, grid).
pub fn handles(built: &Built) -> bool {
    matches!(built.levels.first().and_then(|l| l.first()), Some(NodeRef::Octree(_) | NodeRef::Cell(_)))
}

/// The octree node at `depth` that holds the ray's hit (the deepest entered on the way where
/// the tree is shallower there; the first entered at that depth for a miss), or the grid cell
/// where its hit was found (the first cell walked for a miss).
pub fn pick(built: &Built, ray: &Ray, depth: u32) -> Option<NodeRef> {
    let mut rec = Recorder::default();
    let hit = built.structure.accel().closest_hit_recorded(ray, &mut rec).map(|h| ray.at(h.t));
    let cells: Vec<NodeRef> = rec
        .steps
        .iter()
        .filter_map(|s| match s {
            Step::Cell(v) => Some(NodeRef::Cell(v.cell.to_array())),
            _ => None,
        })
        .collect();
    if !cells.is_empty() {
        return if hit.is_some() { cells.last().copied() } else { cells.first().copied() };
    }
    let inspect = built.structure.inspect();
    let holds = |node: NodeRef| match (hit, inspect.node_box(node)) {
        (Some(p), Some(b)) => b.min.cmple(p).all() && p.cmple(b.max).all(),
        (None, _) => true,
        _ => false,
    };
    built.entered_at_depth(&rec.steps, depth, |n| matches!(n, NodeRef::Octree(_)) && holds(n))
}

/// Most primitives outlined for a selected leaf or cell.
const MAX_OUTLINED: usize = 2000;

/// Draw the node's box, its children's and the primitives it lists.
pub fn draw(painter: &egui::Painter, projector: &Projector, built: &Built, node: NodeRef) {
    let inspect = built.structure.inspect();
    for child in inspect.children(node) {
        if let Some(b) = inspect.node_box(child) {
            draw_box(painter, projector, &b, Stroke::new(1.0, CHILD_A));
        }
    }
    for slot in inspect.leaf_slots(node).into_iter().take(MAX_OUTLINED) {
        if let Some((shape, _)) = inspect.slot_shape(slot) {
            draw_shape(painter, projector, &shape, Stroke::new(1.0, colors::TESTED));
        }
    }
    if let Some(b) = inspect.node_box(node) {
        draw_box(painter, projector, &b, Stroke::new(2.5, SELECTED));
    }
}

/// How many leaves (or cells) list each primitive slot: computed once per build and kept in
/// the context's memory.
fn listings(ctx: &egui::Context, built: &Built) -> Arc<Vec<u32>> {
    let id = egui::Id::NULL.with(("listings", built.serial));
    if let Some(l) = ctx.data(|d| d.get_temp::<Arc<Vec<u32>>>(id)) {
        return l;
    }
    let inspect = built.structure.inspect();
    let mut counts = Vec::new();
    for &node in built.levels.iter().flatten() {
        for slot in inspect.leaf_slots(node) {
            let k = slot as usize;
            if counts.len() <= k {
                counts.resize(k + 1, 0);
            }
            counts[k] += 1;
        }
    }
    let counts = Arc::new(counts);
    ctx.data_mut(|d| d.insert_temp(id, counts.clone()));
    counts
}

/// References in each child's subtree (a primitive counted once per leaf that lists it):
/// a walk of the node's whole subtree, made once per build and node and kept in the context's
/// memory (the panel reads it every frame).
fn refs_below_children(ctx: &egui::Context, built: &Built, node: NodeRef) -> Arc<Vec<usize>> {
    let id = egui::Id::NULL.with(("refs-below", built.serial, node));
    if let Some(c) = ctx.data(|d| d.get_temp::<Arc<Vec<usize>>>(id)) {
        return c;
    }
    let inspect = built.structure.inspect();
    let below = |child: NodeRef| {
        let (mut stack, mut total) = (vec![child], 0);
        while let Some(n) = stack.pop() {
            total += inspect.leaf_slots(n).len();
            stack.extend(inspect.children(n));
        }
        total
    };
    let counts = Arc::new(inspect.children(node).into_iter().map(below).collect::<Vec<_>>());
    ctx.data_mut(|d| d.insert_temp(id, counts.clone()));
    counts
}

/// The inspector panel for `node`.
pub fn panel(ui: &mut Ui, built: &Built, node: NodeRef) {
    let inspect = built.structure.inspect();
    let depth = built.levels.iter().position(|l| l.contains(&node));
    let v = |p: glam::Vec3| format!("({:.3}, {:.3}, {:.3})", p.x, p.y, p.z);
    match (node, depth) {
        (NodeRef::Cell(c), _) => ui.strong(format!("grid cell ({}, {}, {})", c[0], c[1], c[2])),
        (_, Some(d)) => ui.strong(format!("{node} · depth {d}")),
        _ => ui.strong(node.to_string()),
    };
    ui.small(
        "click the image to pick the octree node (at the overlay's depth) or the grid cell that holds the ray's hit",
    );
    if let Some(b) = inspect.node_box(node) {
        ui.monospace(format!("box {} to {}, size {}", v(b.min), v(b.max), v(b.max - b.min)));
    }
    match inspect.node_kind(node) {
        Some(NodeKind::Inner(_)) => {
            let below = refs_below_children(ui.ctx(), built, node);
            let counts: Vec<String> = below.iter().map(usize::to_string).collect();
            ui.label(format!(
                "{} children (octants, outlined); references below each: {}",
                below.len(),
                counts.join(" ")
            ));
            ui.small(
                "an octant is cut in eight again while it holds more than the leaf size and the depth allows \
                 (not along an axis where the cut would separate nothing, as a flat mesh's normal)",
            );
        }
        Some(NodeKind::Leaf(n)) => {
            let slots = inspect.leaf_slots(node);
            let listed = listings(ui.ctx(), built);
            let shared = slots.iter().filter(|&&s| listed.get(s as usize).is_some_and(|&c| c > 1)).count();
            let ids: Vec<String> =
                slots.iter().take(12).filter_map(|&s| inspect.slot_shape(s)).map(|p| p.1.to_string()).collect();
            let more = if slots.len() > 12 { " …" } else { "" };
            ui.label(format!("lists {n} primitives (outlined): {}{more}", ids.join(" ")));
            ui.label(format!(
                "{shared} of them are listed in other {} too: they cross its walls, and a ray may test them again (the mailbox skips the repeat)",
                if matches!(node, NodeRef::Cell(_)) { "cells" } else { "leaves" }
            ));
            if n == 0 {
                ui.small(if matches!(node, NodeRef::Cell(_)) {
                    "empty: a ray crosses it for the cost of a step, testing nothing"
                } else {
                    "empty: rays skip it (its parent does not test its box)"
                });
            }
        }
        _ => {}
    }
}
