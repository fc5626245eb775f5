//! The ray inspector's panel: which query, the step slider with Prev/Next (keys `[` and `]`),
//! the current step in words with its numbers, a legend of the overlay's colours, and every
//! step listed.

use egui::{Color32, RichText, Ui};
use rayscope_core::accel::explain::Explained;
use rayscope_core::accel::{Cull, Step};

use super::ray_inspect::{QueryKind, RayInspection, colors};
use super::scene::Held;
use super::shape_view;
use rayscope_core::shape::Shape;

/// The panel for `insp`; changes the query or the step shown.
pub fn panel(ui: &mut Ui, s: &Held, insp: &mut RayInspection) {
    let mut query = insp.query;
    ui.horizontal(|ui| {
        ui.label(format!("pixel {}, {}:", insp.pixel[0], insp.pixel[1]));
        ui.selectable_value(&mut query, QueryKind::Closest, "closest hit")
            .on_hover_text("front to back, pruned by the best hit so far");
        ui.selectable_value(&mut query, QueryKind::Any, "any hit")
            .on_hover_text("the same ray, stopping at the first hit found (what shadow rays need)");
        let shadow = ui
            .add_enabled(insp.shadow_ray.is_some(), egui::Button::selectable(query == QueryKind::Shadow, "shadow ray"))
            .on_hover_text("from the hit toward the light, any hit: is the light blocked?")
            .on_disabled_hover_text(
                "this pixel traced no shadow ray (no hit, or the surface faces away from the light)",
            );
        if shadow.clicked() {
            query = QueryKind::Shadow;
        }
    });
    if query != insp.query {
        insp.record(s, query);
    }
    summary(ui, s, insp);
    stepper(ui, &mut insp.shown, &insp.lines, &|t| format!("hit at t = {t:.4}"));
    if let Some((shape, id, t_max)) = shape_view::subject(s, insp) {
        let title = format!("the {} test, term by term", shape.kind());
        let open = !matches!(shape, Shape::Triangle(_));
        let header = egui::CollapsingHeader::new(title).id_salt(("primitive test", shape.kind())).default_open(open);
        let header = if insp.open_test { header.open(Some(true)) } else { header };
        insp.open_test = false;
        header.show(ui, |ui| {
            shape_view::panel(ui, &insp.ray, &shape, id, t_max);
        });
    }
    legend(ui, false);
    step_list(ui, &insp.lines, insp.shown);
}

/// Every step up to the one shown, the current one marked; the dock (resizable) scrolls.
pub fn step_list(ui: &mut Ui, lines: &[Explained], shown: usize) {
    let current = shown.checked_sub(1);
    let stepped = ui.input(|i| i.key_pressed(egui::Key::OpenBracket) || i.key_pressed(egui::Key::CloseBracket));
    egui::ScrollArea::vertical().auto_shrink([false, false]).show(ui, |ui| {
        for (k, line) in lines.iter().enumerate().take(shown) {
            let text = RichText::new(format!("{:>4}  {}", k + 1, line.text)).monospace();
            let text = if Some(k) == current { text.strong().color(colors::CURRENT) } else { text };
            let r = ui.label(text);
            if Some(k) == current && stepped {
                r.scroll_to_me(Some(egui::Align::Center));
            }
        }
    });
}

fn summary(ui: &mut Ui, s: &Held, insp: &RayInspection) {
    let st = &insp.rec.stats;
    let count = |f: fn(&Step) -> bool| insp.rec.steps.iter().filter(|s| f(s)).count();
    let missed = count(|s| matches!(s, Step::Cull { why: Cull::Missed, .. }));
    let pruned = count(|s| matches!(s, Step::Cull { why: Cull::Beyond { .. }, .. }));
    ui.strong(format!(
        "{} boxes tested, {} nodes entered, {missed} missed, {pruned} pruned, {} cells walked, {} primitives tested, {} repeats skipped",
        st.boxes_tested, st.nodes_visited, st.cells_walked, st.prims_tested, st.duplicates_skipped
    ));
    let answer = match insp.hit {
        Some(h) => format!("hit: {} at t = {:.5} (u {:.3}, v {:.3})", s.name_of(h.prim), h.t, h.uv.x, h.uv.y),
        None => "no hit".into(),
    };
    match insp.query {
        QueryKind::Closest => {
            ui.label(answer);
            let f = &insp.frame_sample;
            ui.small(format!(
                "the image's tracer at this pixel: {} nodes or cells, {} primitives, {}",
                f.nodes,
                f.prims,
                f.hit.map_or("no hit".into(), |h| s.name_of(h.prim))
            ));
        }
        QueryKind::Any | QueryKind::Shadow => {
            let what = if insp.query == QueryKind::Shadow {
                if insp.hit.is_some() { "the light is blocked" } else { "the light is visible" }
            } else {
                "any hit"
            };
            ui.label(format!("{what}; {answer}"));
            let (any, closest) = (insp.rec.steps.len(), insp.closest_steps);
            ui.small(format!(
                "{any} steps; a closest-hit query of the same ray takes {closest}: {} saved by stopping at the first hit",
                closest.saturating_sub(any)
            ));
        }
    }
}

/// The step slider over `lines` (keys `[` and `]`), and the current step in words.
/// `best` names the best answer so far from its value (a hit's t, a distance).
pub fn stepper(ui: &mut Ui, shown: &mut usize, lines: &[Explained], best: &dyn Fn(f32) -> String) {
    let total = lines.len();
    let step_by = |shown: &mut usize, d: i64| *shown = (*shown as i64 + d).clamp(0, total as i64) as usize;
    if ui.input(|i| i.key_pressed(egui::Key::OpenBracket)) {
        step_by(shown, -1);
    }
    if ui.input(|i| i.key_pressed(egui::Key::CloseBracket)) {
        step_by(shown, 1);
    }
    ui.horizontal(|ui| {
        if ui.button("|<").on_hover_text("before the first step").clicked() {
            *shown = 0;
        }
        if ui.button("< prev").on_hover_text("one step back (key [)").clicked() {
            step_by(shown, -1);
        }
        ui.add(egui::Slider::new(shown, 0..=total).text(format!("of {total} steps")));
        if ui.button("next >").on_hover_text("one step on (key ])").clicked() {
            step_by(shown, 1);
        }
        if ui.button(">|").on_hover_text("all steps").clicked() {
            *shown = total;
        }
    });
    match shown.checked_sub(1) {
        Some(k) => {
            let line = &lines[k];
            ui.label(RichText::new(format!("step {}: {}", k + 1, line.text)).strong());
            if let Some(d) = &line.detail {
                ui.monospace(d);
            }
            let b = if line.best.is_finite() { best(line.best) } else { "none yet".into() };
            ui.small(format!("best so far: {b}"));
        }
        None => {
            ui.label("before the first step");
        }
    }
}

/// The overlay's colours, worded for a ray or (`point`) a closest-point query.
pub fn legend(ui: &mut Ui, point: bool) {
    let item = |ui: &mut Ui, c: Color32, text: &str| {
        let (rect, _) = ui.allocate_exact_size(egui::vec2(10.0, 10.0), egui::Sense::hover());
        ui.painter().rect_filled(rect, 1.0, c);
        ui.small(text);
    };
    ui.horizontal_wrapped(|ui| {
        item(ui, colors::ENTERED, "entered (numbered in order)");
        if point {
            item(ui, colors::PRUNED, "pruned: no nearer than the best point");
            item(ui, colors::TESTED, "primitive measured");
            item(ui, colors::RAY, "query point, best point, its sphere");
        } else {
            item(ui, colors::MISSED, "missed by the ray");
            item(ui, colors::PRUNED, "pruned: starts beyond the best hit");
            item(ui, colors::TESTED, "primitive tested");
            item(ui, colors::DEFERRED, "hit beyond its leaf: deferred");
            item(ui, colors::PLANE, "k-d split plane");
            item(ui, colors::RAY, "ray, best hit");
        }
        item(ui, colors::CURRENT, "current step");
    });
}
