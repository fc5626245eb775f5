//! The ray inspector: a clicked pixel's ray traced on the CPU with a [`Recorder`] and shown
//! step by step (slider, Prev/Next, `[` and `]` keys): every box tested with its slab interval,
//! nodes entered, nodes skipped because the ray missed them or pruned because they start beyond
//! the best hit, k-d split planes, the grid's DDA state, primitives tested and deferred hits.
//! The query is the closest hit, the any hit of the same ray, or the pixel's shadow ray (any
//! hit toward the light, compared with a closest-hit query of the same ray). Steps and their
//! words come from core ([`explain`]); this module only draws them. Text: `ray_panel.rs`.

use egui::{Color32, Stroke};
use glam::Vec3;
use rayscope_core::accel::explain::{Explained, Query, explain};
use rayscope_core::accel::{Cull, Hit, NodeKind, NodeRef, Recorder, Step};
use rayscope_core::geometry::{Aabb, Ray};
use rayscope_core::render::Sample;

use super::overlay::{Projector, draw_box, draw_plane, draw_shape};
use super::scene::Held;

/// Which query of the clicked pixel is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QueryKind {
    /// The camera ray's nearest hit.
    Closest,
    /// The camera ray, stopping at the first hit found.
    Any,
    /// The pixel's shadow ray toward the light, as any hit.
    Shadow,
}

/// What one query did.
pub struct RayInspection {
    /// The pixel it goes through.
    pub pixel: [u32; 2],
    /// The camera ray.
    pub camera_ray: Ray,
    /// The pixel's shadow ray, when the shaded image traced one.
    pub shadow_ray: Option<Ray>,
    /// The query shown.
    pub query: QueryKind,
    /// The ray of that query.
    pub ray: Ray,
    /// Its answer.
    pub hit: Option<Hit>,
    /// Its steps and counts.
    pub rec: Recorder,
    /// The steps in words.
    pub lines: Vec<Explained>,
    /// Steps of the closest-hit query on the same ray, for the any-hit comparison.
    pub closest_steps: usize,
    /// Steps drawn: the first `shown` (all of them after a click).
    pub shown: usize,
    /// What the image's tracer (the GPU, usually) found and counted for that pixel.
    pub frame_sample: Sample,
    /// Open the primitive test's panel on the next frame (a lesson asks for it).
    pub open_test: bool,
}

/// Colours of the overlay (the legend in the panel uses the same).
pub mod colors {
    use egui::Color32;
    /// A node the ray entered.
    pub const ENTERED: Color32 = Color32::from_rgb(90, 230, 120);
    /// A box the ray misses.
    pub const MISSED: Color32 = Color32::from_rgb(150, 150, 160);
    /// A node pruned: it starts beyond the best hit.
    pub const PRUNED: Color32 = Color32::from_rgb(255, 140, 40);
    /// A primitive tested.
    pub const TESTED: Color32 = Color32::from_rgb(255, 220, 60);
    /// A hit beyond its leaf, deferred.
    pub const DEFERRED: Color32 = Color32::from_rgb(80, 200, 255);
    /// The ray and its hit.
    pub const RAY: Color32 = Color32::from_rgb(255, 80, 255);
    /// A k-d split plane.
    pub const PLANE: Color32 = Color32::from_rgb(180, 120, 255);
    /// The step under the slider.
    pub const CURRENT: Color32 = Color32::WHITE;
}
use colors::*;

/// Entered nodes drawn with their order number (more would hide the image).
const NUMBERED: usize = 60;

impl RayInspection {
    /// Record the closest hit of `ray` through `s`.
    pub fn new(s: &Held, ray: Ray, shadow_ray: Option<Ray>, pixel: [u32; 2], frame_sample: Sample) -> Self {
        let mut insp = Self {
            pixel,
            camera_ray: ray,
            shadow_ray,
            query: QueryKind::Closest,
            ray,
            hit: None,
            rec: Recorder::default(),
            lines: Vec::new(),
            closest_steps: 0,
            shown: 0,
            frame_sample,
            open_test: false,
        };
        insp.record(s, QueryKind::Closest);
        insp
    }

    /// Record `query` (the shadow query falls back to the camera ray's any hit when the pixel
    /// has no shadow ray), showing all its steps.
    pub fn record(&mut self, s: &Held, query: QueryKind) {
        let (ray, any) = match (query, self.shadow_ray) {
            (QueryKind::Closest, _) => (self.camera_ray, false),
            (QueryKind::Shadow, Some(r)) => (r, true),
            _ => (self.camera_ray, true),
        };
        let mut rec = Recorder::default();
        self.hit = if any {
            s.accel().any_hit_recorded(&ray, &mut rec)
        } else {
            s.accel().closest_hit_recorded(&ray, &mut rec)
        };
        self.closest_steps = if any {
            let mut closest = Recorder::default();
            s.accel().closest_hit_recorded(&ray, &mut closest);
            closest.steps.len()
        } else {
            rec.steps.len()
        };
        self.lines = explain(&rec.steps, s.inspect(), Query::Ray(ray));
        self.shown = rec.steps.len();
        (self.query, self.ray, self.rec) = (query, ray, rec);
    }

    /// Stop on the test that found the answer, its panel open (a miss: on the last step).
    pub fn focus_hit_test(&mut self) {
        let last_hit = self.rec.steps.iter().rposition(|s| matches!(s, Step::Prim { t: Some(_), .. }));
        self.shown = last_hit.map_or(self.rec.steps.len(), |k| k + 1);
        self.open_test = true;
    }

    /// Stop on the first slab test (the root's box).
    pub fn focus_first_box(&mut self) {
        let first = self.rec.steps.iter().position(|s| matches!(s, Step::Box { .. }));
        self.shown = first.map_or(self.rec.steps.len(), |k| k + 1);
    }

    /// The step under the slider (the last one shown).
    pub fn current(&self) -> Option<usize> {
        self.shown.checked_sub(1)
    }
}

/// Draw the steps shown over the image: earlier steps thin, the current one bright.
pub fn draw(painter: &egui::Painter, projector: &Projector, s: &Held, insp: &RayInspection) {
    let ray = insp.ray;
    draw_steps(painter, projector, s, &insp.rec.steps[..insp.shown], &insp.lines, &|enter, _| ray.at(enter));
    let best = insp.current().map_or(f32::INFINITY, |k| insp.lines[k].best);
    let end = if best.is_finite() { best } else { insp.hit.map_or(64.0, |h| h.t.max(1.0) * 1.5) };
    if let Some(seg) = projector.segment(ray.at(0.0) + ray.direction * 1e-3, ray.at(end)) {
        painter.line_segment(seg, Stroke::new(2.0, RAY));
    }
    if best.is_finite()
        && let Some([p, _]) = projector.segment(ray.at(best), ray.at(best))
    {
        painter.circle_stroke(p, 5.0, Stroke::new(2.0, RAY));
    }
    // The primitive test of the current step, its construction drawn on it.
    if let Some(k) = insp.current()
        && matches!(insp.rec.steps[k], Step::Prim { .. })
        && let Some((shape, _, t_max)) = super::shape_view::subject(s, insp)
    {
        super::shape_view::draw(painter, projector, &ray, &shape, t_max);
    }
}

/// Draw recorded steps (the last one as the current step): nodes entered, numbered at
/// `anchor(entry, box)`; missed and pruned boxes; k-d planes; cells; primitives tested.
pub fn draw_steps(
    painter: &egui::Painter,
    projector: &Projector,
    s: &Held,
    steps: &[Step],
    lines: &[Explained],
    anchor: &dyn Fn(f32, &Aabb) -> Vec3,
) {
    let font = egui::FontId::monospace(11.0);
    let inspect = s.inspect();
    let mut order = 0;
    let current = steps.len().checked_sub(1);
    for (k, step) in steps.iter().enumerate() {
        let now = Some(k) == current;
        let widen = if now { 1.6 } else { 1.0 };
        match *step {
            Step::Visit { node, enter, .. } => {
                let Some(b) = inspect.node_box(node) else { continue };
                match inspect.node_kind(node) {
                    Some(NodeKind::Split(axis, at)) => {
                        draw_plane(painter, projector, &b, axis, at, Stroke::new(1.5 * widen, PLANE))
                    }
                    _ => draw_box(painter, projector, &b, Stroke::new(1.2 * widen, pick(now, ENTERED))),
                }
                order += 1;
                // The number sits by the query (where the ray enters), not at a far corner.
                let at = anchor(enter, &b);
                if order <= NUMBERED
                    && let Some([p, _]) = projector.segment(at, at)
                {
                    painter.text(p, egui::Align2::LEFT_BOTTOM, order.to_string(), font.clone(), pick(now, ENTERED));
                }
            }
            Step::Cull { node, why } => {
                let color = if matches!(why, Cull::Missed) { MISSED } else { PRUNED };
                if let Some(b) = inspect.node_box(node) {
                    draw_box(painter, projector, &b, Stroke::new(0.8 * widen, pick(now, color)));
                }
            }
            Step::Box { node, .. } | Step::BoxDistance { node, .. } if now => {
                if let Some(b) = inspect.node_box(node) {
                    draw_box(painter, projector, &b, Stroke::new(2.0, CURRENT));
                }
            }
            Step::Cell(v) => {
                if let Some(b) = inspect.node_box(NodeRef::Cell(v.cell.to_array())) {
                    draw_box(painter, projector, &b, Stroke::new(1.2 * widen, pick(now, ENTERED)));
                }
            }
            Step::Prim { slot, .. } | Step::PrimDistance { slot, .. } => {
                let Some((shape, _)) = inspect.slot_shape(slot) else { continue };
                let color = if lines[k].deferred { DEFERRED } else { TESTED };
                draw_shape(painter, projector, &shape, Stroke::new(1.5 * widen, pick(now, color)));
            }
            _ => {}
        }
    }
}

fn pick(now: bool, color: Color32) -> Color32 {
    if now { CURRENT } else { color }
}
