//! The primitive test under the ray inspector's current step (or the hit's), term by term:
//! triangles through Möller–Trumbore (`mt_view.rs`); spheres through the stable quadratic and
//! rectangles through the ray–plane test (`core::shape_terms`), each with a diagram in the
//! panel and its construction drawn over the image.

use egui::{Align2, FontId, Pos2, Stroke, Ui};
use glam::Vec3;
use rayscope_core::accel::Step;
use rayscope_core::geometry::{Ray, Sphere};
use rayscope_core::shape::{Rect, Shape};
use rayscope_core::shape_terms::{RectTerms, SphereTerms};

use super::mt_view;
use super::overlay::Projector;
use super::ray_inspect::{RayInspection, colors};
use super::scene::Held;

/// The primitive to explain: that of the current step when it tests one, else the hit's; with
/// its id and the t_max its test ran with.
pub fn subject(s: &Held, insp: &RayInspection) -> Option<(Shape, u32, f32)> {
    let k = insp.current();
    let slot = match k.map(|k| insp.rec.steps[k]) {
        Some(Step::Prim { slot, .. }) => Some(slot),
        _ => None,
    };
    let best_before = |k: usize| k.checked_sub(1).map_or(insp.ray.t_max, |j| insp.lines[j].best.min(insp.ray.t_max));
    match (slot, k) {
        (Some(slot), Some(k)) => s.inspect().slot_shape(slot).map(|(p, id)| (p, id, best_before(k))),
        _ => {
            let hit = insp.hit?;
            let slot = insp.rec.steps.iter().rev().find_map(|st| match st {
                Step::Prim { slot, t: Some(_) } => Some(*slot),
                _ => None,
            })?;
            s.inspect().slot_shape(slot).filter(|p| p.1 == hit.prim).map(|(p, id)| (p, id, insp.ray.t_max))
        }
    }
}

/// The test's terms in the panel, beside a diagram.
pub fn panel(ui: &mut Ui, ray: &Ray, shape: &Shape, id: u32, t_max: f32) {
    match shape {
        Shape::Triangle(t) => mt_view::panel(ui, ray, t, id, t_max),
        Shape::Sphere(s) => {
            let m = SphereTerms::of(s, ray, t_max);
            ui.horizontal(|ui| {
                sphere_diagram(ui, ray, s, &m);
                ui.vertical(|ui| sphere_terms(ui, s, id, &m));
            });
        }
        Shape::Rect(r) => rect_terms(ui, r, id, &RectTerms::of(r, ray, t_max)),
    }
}

fn v3(a: Vec3) -> String {
    format!("({:.3}, {:.3}, {:.3})", a.x, a.y, a.z)
}

fn sphere_terms(ui: &mut Ui, s: &Sphere, id: u32, m: &SphereTerms) {
    ui.strong(format!("ray–sphere on primitive {id}: centre {}, radius {:.3}", v3(s.center), s.radius));
    ui.monospace("|o + t·d - c|² = r², i.e. a·t² + 2b'·t + c' = 0");
    ui.monospace(format!("oc = o - c = {}   a = d·d = {:.4}", v3(m.oc), m.a));
    ui.monospace(format!("b' = oc·d = {:.4}   c' = oc·oc - r² = {:.4}", m.half_b, m.c));
    ui.monospace(format!("Δ/4 = a·(r² - dist²) = {:.4}   (dist of centre to line {:.4})", m.disc, m.miss_distance));
    ui.monospace(format!("q = -(b' + sign(b')·sqrt(Δ/4))   t0 = c'/q = {:.4}   t1 = q/a = {:.4}", m.t0, m.t1));
    ui.label(m.sentence());
    ui.small("the stable quadratic: no -b ± sqrt(Δ), which loses the small root to cancellation");
}

/// The cross-section through the ray's line and the sphere's centre: the circle, the line at
/// its distance from the centre, the roots, and the origin (at the left edge, with its
/// distance, when it lies far from the sphere).
fn sphere_diagram(ui: &mut Ui, ray: &Ray, s: &Sphere, m: &SphereTerms) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(230.0, 130.0), egui::Sense::hover());
    let p = ui.painter_at(rect);
    let (len, r) = (ray.direction.length(), s.radius.max(f32::MIN_POSITIVE));
    // Coordinates: along the line (distance from the origin) and across it.
    let foot = -m.half_b / len;
    let origin_far = foot - r > 3.0 * r;
    let lo = if origin_far { foot - 2.0 * r } else { foot.min(0.0) - 1.2 * r };
    let hi = (foot + 1.4 * r).max(0.4 * r);
    let (bottom, top) = ((m.miss_distance - r).min(0.0) - 0.2 * r, m.miss_distance + r);
    let scale = (200.0 / (hi - lo)).min(105.0 / (top - bottom));
    let at = |along: f32, across: f32| {
        rect.left_top() + egui::vec2(15.0 + (along - lo) * scale, 12.0 + (top - across) * scale)
    };
    let font = FontId::monospace(11.0);
    let centre = at(foot, m.miss_distance);
    p.circle_stroke(centre, r * scale, Stroke::new(1.5, colors::TESTED));
    p.circle_filled(centre, 2.5, colors::TESTED);
    p.text(centre + egui::vec2(4.0, 0.0), Align2::LEFT_CENTER, "c", font.clone(), colors::TESTED);
    let (start, end) = (at(lo, 0.0), at(hi, 0.0));
    p.line_segment([start, end], Stroke::new(1.5, colors::RAY));
    p.arrow(end - egui::vec2(10.0, 0.0), egui::vec2(10.0, 0.0), Stroke::new(1.5, colors::RAY));
    p.line_segment([at(foot, 0.0), centre], Stroke::new(1.0, colors::MISSED));
    if origin_far {
        let text = format!("origin o: {foot:.3} to the left");
        p.text(rect.left_bottom() + egui::vec2(4.0, -2.0), Align2::LEFT_BOTTOM, text, font.clone(), colors::RAY);
    } else {
        let origin = at(0.0, 0.0);
        p.circle_filled(origin, 3.0, colors::RAY);
        p.text(origin + egui::vec2(0.0, 4.0), Align2::CENTER_TOP, "o", font.clone(), colors::RAY);
    }
    for (t, name, align) in [(m.t0, "t0", Align2::RIGHT_TOP), (m.t1, "t1", Align2::LEFT_TOP)] {
        if t.is_finite() {
            let q: Pos2 = at(t * len, 0.0);
            p.circle_filled(q, 4.0, colors::CURRENT);
            p.text(q + egui::vec2(0.0, 5.0), align, name, font.clone(), colors::CURRENT);
        }
    }
}

fn rect_terms(ui: &mut Ui, r: &Rect, id: u32, m: &RectTerms) {
    const AXES: [&str; 3] = ["x", "y", "z"];
    let axis = AXES[r.axis];
    ui.strong(format!("ray–rectangle on primitive {id}: the plane {axis} = {:.3}, then its bounds", m.offset));
    ui.monospace(format!("n·d = {:.4}   n·o = {:.4}", m.denom, m.n_dot_o));
    ui.monospace(format!("t = (offset - n·o) / (n·d) = {:.4}   point {}", m.t, v3(m.point)));
    for (k, inside) in m.inside {
        let (lo, hi) = (r.bounds.min[k], r.bounds.max[k]);
        let mark = if inside { "inside" } else { "OUTSIDE" };
        ui.monospace(format!("{} = {:.4} in [{lo:.3}, {hi:.3}]: {mark}", AXES[k], m.point[k]));
    }
    ui.label(m.sentence());
}

/// The test's construction over the image: a triangle's edges and weights, a sphere's centre
/// and the perpendicular from it to the ray with the roots, a rectangle's plane point.
pub fn draw(painter: &egui::Painter, projector: &Projector, ray: &Ray, shape: &Shape, t_max: f32) {
    let dot = |p: Vec3, r: f32, c| {
        if let Some([q, _]) = projector.segment(p, p) {
            painter.circle_filled(q, r, c);
        }
    };
    match shape {
        Shape::Triangle(t) => mt_view::draw(painter, projector, ray, t, t_max),
        Shape::Sphere(s) => {
            let m = SphereTerms::of(s, ray, t_max);
            let foot = ray.at(-m.half_b / m.a);
            if let Some(seg) = projector.segment(s.center, foot) {
                painter.line_segment(seg, Stroke::new(1.5, colors::CURRENT));
            }
            dot(s.center, 3.0, colors::CURRENT);
            for t in [m.t0, m.t1] {
                if t.is_finite() {
                    dot(ray.at(t), 4.0, colors::CURRENT);
                }
            }
        }
        Shape::Rect(r) => {
            let m = RectTerms::of(r, ray, t_max);
            if m.t.is_finite() {
                let inside = m.inside.iter().all(|k| k.1);
                dot(m.point, 4.0, if inside { colors::CURRENT } else { colors::PRUNED });
            }
        }
    }
}
