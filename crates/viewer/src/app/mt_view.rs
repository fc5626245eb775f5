//! The Möller–Trumbore view of the triangle under the ray inspector's current step (or the hit
//! triangle): its terms with their numbers (edges, determinant, u, v, w, t, what decided) from
//! `core::geometry::MtTerms`, the watertight test's answer beside them, and the edges and
//! barycentric weights drawn on the triangle.

use egui::{Align2, FontId, Stroke, Ui};
use glam::Vec3;
use rayscope_core::geometry::{MtTerms, Ray, Triangle, WatertightRay};

use super::overlay::Projector;
use super::ray_inspect::colors;

/// The terms in the panel, beside a diagram of the triangle.
pub fn panel(ui: &mut Ui, ray: &Ray, tri: &Triangle, id: u32, t_max: f32) {
    let m = MtTerms::of(tri, ray, t_max);
    ui.horizontal(|ui| {
        diagram(ui, &m);
        ui.vertical(|ui| terms(ui, ray, tri, id, t_max, &m));
    });
}

/// The triangle drawn in barycentric space (v0, v1, v2 at fixed corners, whatever its shape in
/// 3D): the point u·v1 + v·v2 + w·v0 where the ray meets its plane, and the three weights as
/// the sub-triangles opposite each vertex.
fn diagram(ui: &mut Ui, m: &MtTerms) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(230.0, 130.0), egui::Sense::hover());
    let p = ui.painter_at(rect);
    let corner = |a: f32, b: f32| rect.left_bottom() + egui::vec2(20.0 + 130.0 * a, -15.0 - 100.0 * b);
    let [c0, c1, c2] = [corner(0.0, 0.0), corner(1.0, 0.0), corner(0.3, 1.0)];
    let at = |w: f32, u: f32, v: f32| (c0.to_vec2() * w + c1.to_vec2() * u + c2.to_vec2() * v).to_pos2();
    let font = FontId::monospace(11.0);
    let stroke = Stroke::new(1.5, colors::CURRENT);
    p.arrow(c0, c1 - c0, stroke);
    p.arrow(c0, c2 - c0, stroke);
    p.line_segment([c1, c2], Stroke::new(1.0, colors::MISSED));
    p.text(c0, Align2::RIGHT_TOP, "v0", font.clone(), colors::CURRENT);
    p.text(c1, Align2::LEFT_TOP, "v1", font.clone(), colors::CURRENT);
    p.text(c2, Align2::CENTER_BOTTOM, "v2", font.clone(), colors::CURRENT);
    p.text(at(0.5, 0.5, 0.0), Align2::CENTER_TOP, "e1", font.clone(), colors::CURRENT);
    p.text(at(0.5, 0.0, 0.5), Align2::RIGHT_CENTER, "e2 ", font.clone(), colors::CURRENT);
    if m.u.is_finite() && m.v.is_finite() {
        let q = at(m.w(), m.u, m.v);
        for c in [c0, c1, c2] {
            p.line_segment([q, c], Stroke::new(1.0, colors::TESTED));
        }
        p.circle_filled(q, 4.0, colors::RAY);
        p.text(q + egui::vec2(6.0, -6.0), Align2::LEFT_BOTTOM, format!("u {:.2} v {:.2}", m.u, m.v), font, colors::RAY);
    }
}

fn terms(ui: &mut Ui, ray: &Ray, tri: &Triangle, id: u32, t_max: f32, m: &MtTerms) {
    let v = |a: Vec3| format!("({:.3}, {:.3}, {:.3})", a.x, a.y, a.z);
    ui.strong(format!("Möller–Trumbore on triangle {id}"));
    ui.monospace(format!("e1 = v1 - v0 = {}   e2 = v2 - v0 = {}", v(m.e1), v(m.e2)));
    ui.monospace(format!("p = d × e2 = {}   det = e1 · p = {:.5}", v(m.p), m.det));
    ui.monospace(format!("u = {:.4}   v = {:.4}   w = 1 - u - v = {:.4}   t = {:.4}", m.u, m.v, m.w(), m.t));
    ui.label(m.explain());
    let wt = tri.intersect_watertight(&WatertightRay::new(ray), ray, t_max);
    ui.small(match wt {
        Some((t, uv)) => format!("watertight test (Woop et al. 2013): hit at t = {t:.4}, u {:.4}, v {:.4}", uv.x, uv.y),
        None => "watertight test (Woop et al. 2013): no hit".into(),
    });
}

/// On the triangle in 3D: the edges e1, e2 from v0, and for a hit lines from the point to the
/// vertices (the diagram in the panel carries the names and numbers; the triangle is often a
/// few pixels wide).
pub fn draw(painter: &egui::Painter, projector: &Projector, ray: &Ray, tri: &Triangle, t_max: f32) {
    let m = MtTerms::of(tri, ray, t_max);
    for to in [tri.v1, tri.v2] {
        if let Some([a, b]) = projector.segment(tri.v0, to) {
            painter.arrow(a, b - a, Stroke::new(2.0, colors::CURRENT));
        }
    }
    if m.t.is_finite() {
        let hit = ray.at(m.t);
        for p in [tri.v0, tri.v1, tri.v2] {
            if let Some(seg) = projector.segment(hit, p) {
                painter.line_segment(seg, Stroke::new(1.0, colors::TESTED));
            }
        }
    }
}
