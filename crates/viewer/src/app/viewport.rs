//! The central area: one image (or two side by side in compare mode, same camera, one heat
//! scale), the camera's mouse and key handling, the overlays and the node picking.

use egui::{Color32, Rect, Sense, Ui};
use rayscope_core::render::shade::{heat_max, heat_values};
use rayscope_core::render::{HeatScale, LEGEND_HEIGHT, PixelCamera, shade};

use super::ray_inspect::{self, RayInspection};
use super::render::{Rendered, trace};
use super::{ViewerApp, inspect, overlay};

impl ViewerApp {
    /// The image(s), their interaction and overlays.
    pub(super) fn viewport(&mut self, ui: &mut Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, Sense::click_and_drag());
        self.camera_input(ui, &response, rect);
        let rects = if self.settings.compare {
            // Two halves, each at most square (a tall, narrow view would crop the model).
            let w = (rect.width() - 4.0) / 2.0;
            let h = rect.height().min(w * 1.1);
            let top = rect.top() + (rect.height() - h) / 2.0;
            vec![
                Rect::from_min_size(egui::pos2(rect.left(), top), egui::vec2(w, h)),
                Rect::from_min_size(egui::pos2(rect.left() + w + 4.0, top), egui::vec2(w, h)),
            ]
        } else {
            vec![rect]
        };
        let ppp = ui.ctx().pixels_per_point();
        let legend = if self.settings.mode.is_heatmap() { LEGEND_HEIGHT as f32 } else { 0.0 };
        let size = [((rects[0].width() * ppp) as u32).max(1), ((rects[0].height() * ppp - legend).max(1.0)) as u32];
        self.refresh(ui.ctx(), size);
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, Color32::from_rgb(28, 30, 36));
        self.hover = None;
        for (k, r) in rects.iter().enumerate() {
            let Some(image_rect) = self.draw_side(&painter, *r, k) else { continue };
            if k == 0 {
                self.main_overlays(ui, &painter, &response, image_rect);
            }
        }
        if self.building() {
            let font = egui::FontId::proportional(18.0);
            painter.text(rect.center(), egui::Align2::CENTER_CENTER, "building…", font, Color32::WHITE);
        }
    }

    /// Orbit, pan, zoom and fly.
    fn camera_input(&mut self, ui: &Ui, response: &egui::Response, rect: Rect) {
        self.moving = false;
        if response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            self.camera.orbit(d.x, d.y);
            self.moving = true;
        }
        if response.dragged_by(egui::PointerButton::Secondary) || response.dragged_by(egui::PointerButton::Middle) {
            let d = response.drag_delta();
            self.camera.pan(d.x, d.y, rect.height());
            self.moving = true;
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.camera.zoom(scroll / 50.0);
                self.moving = true;
            }
        }
        let dt = ui.input(|i| i.stable_dt).min(0.1);
        let key = |k: egui::Key| ui.input(|i| i.key_down(k)) as i32 as f32;
        let f = key(egui::Key::W) - key(egui::Key::S);
        let r = key(egui::Key::D) - key(egui::Key::A);
        let u = key(egui::Key::E) - key(egui::Key::Q);
        if ui.ctx().memory(|m| m.focused().is_none()) && (f != 0.0 || r != 0.0 || u != 0.0) {
            self.camera.fly(f * dt, r * dt, u * dt);
            self.moving = true;
        }
        if self.moving {
            ui.ctx().request_repaint();
        }
    }

    /// Trace new frames when the camera, settings or size changed. In compare mode a heatmap's
    /// scale is computed over both frames, so equal colours mean equal cost.
    fn refresh(&mut self, ctx: &egui::Context, size: [u32; 2]) {
        let scale = if self.moving { self.settings.moving_downscale.max(1) } else { 1 };
        let px = [(size[0] / scale).max(1), (size[1] / scale).max(1)];
        let key = (self.camera, self.settings.clone(), px);
        let compare = self.settings.compare;
        if self.rendered_for.as_ref() == Some(&key) || self.main.built.is_none() {
            return;
        }
        if compare && self.other.built.is_none() {
            return;
        }
        let camera = PixelCamera::new(&self.camera.camera(), px[0], px[1]);
        let mode = self.settings.mode;
        let mut traced = Vec::new();
        for side in [Some(&self.main), compare.then_some(&self.other)].into_iter().flatten() {
            let built = side.built.as_ref().expect("checked above");
            traced.push(trace(self.gpu.as_deref(), &self.scene, built, &camera, mode.needs_shadows()));
        }
        let mut heat = self.settings.heat;
        if traced.len() > 1
            && let Some(values) = traced.iter().map(|t| heat_values(&t.0, mode, &heat)).collect::<Option<Vec<_>>>()
        {
            heat.scale = HeatScale::Shared(heat_max(&values.concat(), heat.scale));
        }
        let sides = [&mut self.main, &mut self.other];
        for ((frame, device, ms), side) in traced.into_iter().zip(sides) {
            let picture = shade(&frame, &self.scene.triangles, mode, &heat);
            side.show(ctx, Rendered { frame, picture, device, ms }, scale > 1);
        }
        self.rendered_for = Some(key);
    }

    /// Draw side `k`'s image into `rect`; returns the image's rectangle (without the legend).
    fn draw_side(&self, painter: &egui::Painter, rect: Rect, k: usize) -> Option<Rect> {
        let side = if k == 0 { &self.main } else { &self.other };
        let (tex, r) = (side.texture.as_ref()?, side.rendered.as_ref()?);
        let uv = Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(tex.id(), rect, uv, Color32::WHITE);
        if self.settings.compare
            && let Some(b) = &side.built
        {
            let font = egui::FontId::proportional(15.0);
            painter.text(rect.min + egui::vec2(8.0, 6.0), egui::Align2::LEFT_TOP, &b.name, font, Color32::WHITE);
        }
        let image_h = rect.height() * r.frame.camera.height as f32 / r.picture.height as f32;
        Some(Rect::from_min_size(rect.min, egui::vec2(rect.width(), image_h)))
    }

    /// Cursor readout, node boxes, picking and the selected node, on the main image.
    fn main_overlays(&mut self, ui: &Ui, painter: &egui::Painter, response: &egui::Response, image_rect: Rect) {
        let Some(r) = &self.main.rendered else { return };
        let cam = r.frame.camera;
        self.hover = response.hover_pos().filter(|p| image_rect.contains(*p)).map(|p| {
            let x = ((p.x - image_rect.left()) / image_rect.width() * cam.width as f32) as u32;
            let y = ((p.y - image_rect.top()) / image_rect.height() * cam.height as f32) as u32;
            [x.min(cam.width - 1), y.min(cam.height - 1)]
        });
        let projector = overlay::Projector::new(cam, image_rect);
        if self.settings.show_boxes
            && let Some((bvh, topo)) = inspect::bvh_of(self.main.built.as_ref())
        {
            let max = topo.depth.iter().copied().max().unwrap_or(0);
            let d = self.settings.box_depth;
            for (node, &nd) in bvh.bvh().nodes.iter().zip(&topo.depth) {
                if nd == d || (self.settings.boxes_up_to && nd < d) {
                    let stroke = egui::Stroke::new(1.0, overlay::depth_color(nd, max));
                    overlay::draw_box(painter, &projector, &node.bounds(), stroke);
                }
            }
        }
        if response.clicked()
            && self.settings.click_inspects_ray
            && let (Some([x, y]), Some(built)) = (self.hover, &self.main.built)
        {
            let sample = r.frame.samples[(y * cam.width + x) as usize];
            self.inspection = Some(RayInspection::new(&built.structure, cam.ray(x, y), [x, y], sample));
        }
        if let (Some(insp), Some(built)) = (&self.inspection, &self.main.built) {
            ray_inspect::draw(painter, &projector, &built.structure, insp);
        }
        if let Some((bvh, topo)) = inspect::bvh_of(self.main.built.as_ref()) {
            if response.clicked()
                && !self.settings.click_inspects_ray
                && let Some([x, y]) = self.hover
            {
                self.selected = inspect::pick(bvh, &cam.ray(x, y), self.settings.box_depth);
            }
            if let Some(node) = self.selected {
                let node = inspect::step(bvh, topo, node, ui);
                self.selected = Some(node);
                inspect::draw_selection(painter, &projector, bvh, node);
            }
        }
    }
}
