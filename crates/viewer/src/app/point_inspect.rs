//! The closest-point inspector: a query point placed in front of the clicked surface (the
//! "query offset" setting) and the structure's closest-point search recorded and shown step by
//! step, as for rays: boxes measured, nodes entered nearest first, nodes pruned because their
//! box is no nearer than the best point so far, primitives measured, and the distance sphere
//! shrinking as better candidates arrive.

use egui::{Stroke, Ui};
use glam::Vec3;
use rayscope_core::Primitive;
use rayscope_core::accel::explain::{Explained, Query, explain};
use rayscope_core::accel::{Cull, PointHit, Recorder, Step};

use super::overlay::Projector;
use super::ray_inspect::{colors, draw_steps};
use super::ray_panel::{legend, step_list, stepper};
use super::scene::Held;

/// What one closest-point query did.
pub struct PointInspection {
    /// The pixel whose ray placed the point.
    pub pixel: [u32; 2],
    /// The query point.
    pub point: Vec3,
    /// The answer.
    pub hit: Option<PointHit>,
    /// The answer's primitive, by kind and id ("triangle 12").
    pub hit_name: String,
    /// Steps and counts.
    pub rec: Recorder,
    /// The steps in words.
    pub lines: Vec<Explained>,
    /// Steps drawn.
    pub shown: usize,
}

impl PointInspection {
    /// Record the closest-point query of `point` on `s`.
    pub fn new(s: &Held, point: Vec3, pixel: [u32; 2]) -> Self {
        let mut rec = Recorder::default();
        let hit = s.accel().closest_point_recorded(point, &mut rec);
        let lines = explain(&rec.steps, s.inspect(), Query::Point(point));
        let shown = rec.steps.len();
        let hit_name = hit.map_or(String::new(), |h| s.name_of(h.prim));
        Self { pixel, point, hit, hit_name, rec, lines, shown }
    }

    /// The best point after the steps shown: from the last triangle measured that improved it.
    fn best_point(&self, s: &Held) -> Option<Vec3> {
        let mut best = None;
        let mut d = f32::INFINITY;
        for step in &self.rec.steps[..self.shown] {
            if let Step::PrimDistance { slot, d2 } = *step
                && d2.sqrt() < d
                && let Some((shape, _)) = s.inspect().slot_shape(slot)
            {
                d = d2.sqrt();
                best = Some(shape.closest_point(self.point));
            }
        }
        best
    }
}

/// Draw the steps shown, the query point, the best point so far and its distance sphere.
pub fn draw(painter: &egui::Painter, projector: &Projector, s: &Held, insp: &PointInspection) {
    let p = insp.point;
    draw_steps(painter, projector, s, &insp.rec.steps[..insp.shown], &insp.lines, &|_, b| b.min.max(p).min(b.max));
    if let Some((c, _)) = projector.sphere(p, 0.0) {
        painter.circle_filled(c, 4.0, colors::RAY);
    }
    if let Some(q) = insp.best_point(s) {
        if let Some(seg) = projector.segment(p, q) {
            painter.line_segment(seg, Stroke::new(2.0, colors::RAY));
        }
        if let Some((c, r)) = projector.sphere(p, p.distance(q)) {
            painter.circle_stroke(c, r, Stroke::new(1.5, colors::RAY));
        }
    }
}

/// The panel: summary, stepper, legend, steps.
pub fn panel(ui: &mut Ui, insp: &mut PointInspection) {
    let st = &insp.rec.stats;
    let pruned = insp.rec.steps.iter().filter(|s| matches!(s, Step::Cull { why: Cull::Farther { .. }, .. })).count();
    let p = insp.point;
    ui.label(format!(
        "closest point to ({:.3}, {:.3}, {:.3}), placed at pixel {}, {}; shift + drag moves it",
        p.x, p.y, p.z, insp.pixel[0], insp.pixel[1]
    ));
    ui.strong(format!(
        "{} boxes measured, {} nodes entered, {pruned} pruned by distance, {} cells searched, {} primitives measured, {} repeats skipped",
        st.boxes_tested, st.nodes_visited, st.cells_walked, st.prims_tested, st.duplicates_skipped
    ));
    match insp.hit {
        Some(h) => ui.label(format!(
            "closest: {} at distance {:.5}, point ({:.3}, {:.3}, {:.3})",
            insp.hit_name, h.distance, h.point.x, h.point.y, h.point.z
        )),
        None => ui.label("the scene is empty"),
    };
    stepper(ui, &mut insp.shown, &insp.lines, &|d| format!("distance {d:.4}"));
    ui.small(
        "the sphere around the query point has the best distance so far: only boxes that reach into it are searched",
    );
    legend(ui, true);
    step_list(ui, &insp.lines, insp.shown);
}
