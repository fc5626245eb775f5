//! The central area: one image (or two side by side in compare mode, same camera, one heat
//! scale), the camera's mouse and key handling, the overlays and the node picking.

use egui::{Color32, Rect, Sense, Ui};
use glam::Vec3;
use rayscope_core::geometry::Ray;
use rayscope_core::render::{LEGEND_HEIGHT, PixelCamera, Sample};

use super::ClickAction;
use super::point_inspect::{self, PointInspection};
use super::ray_inspect::{self, RayInspection};
use super::scene::Scene;
use super::{ViewerApp, cell_inspect, inspect, kd_inspect, overlay, point_slice};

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
        let legend = if self.applied.mode.has_legend() { LEGEND_HEIGHT as f32 } else { 0.0 };
        let size = [((rects[0].width() * ppp) as u32).max(1), ((rects[0].height() * ppp - legend).max(1.0)) as u32];
        self.request_frames(ui.ctx(), size);
        let painter = ui.painter_at(rect);
        let covered = !self.settings.compare && self.main.texture.is_some();
        if !covered {
            painter.rect_filled(rect, 0.0, Color32::from_rgb(28, 30, 36));
        }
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
        if let Some((partial, h)) = &self.main.partial {
            // A slow frame says how far it got (it is drawn as it goes).
            let font = egui::FontId::proportional(13.0);
            let pos = rect.left_bottom() + egui::vec2(8.0, -6.0);
            let text = format!("tracing: {} of {h} rows", partial.size()[1]);
            painter.text(pos, egui::Align2::LEFT_BOTTOM, text, font, Color32::LIGHT_GRAY);
        }
    }

    /// Orbit, pan, zoom and fly.
    fn camera_input(&mut self, ui: &Ui, response: &egui::Response, rect: Rect) {
        // `--bench-orbit` moves the camera as a drag would.
        self.moving = self.bench.as_ref().is_some_and(|b| b.orbiting());
        // A drag that holds still is not a move: the view refines to full resolution.
        let d = response.drag_delta();
        // Shift + drag moves the closest-point query point instead (`main_overlays`).
        if response.dragged_by(egui::PointerButton::Primary) && d != egui::Vec2::ZERO && !self.moving_point(ui) {
            self.camera.orbit(d.x, d.y);
            self.moving = true;
        }
        let panning =
            response.dragged_by(egui::PointerButton::Secondary) || response.dragged_by(egui::PointerButton::Middle);
        if panning && d != egui::Vec2::ZERO {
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
            // What was inspected belongs to the old view.
            self.inspection = None;
            ui.ctx().request_repaint();
        }
    }

    /// The closest-point cost over the query point's slice plane: (re)started when the build,
    /// the view or the plane's depth changed, drawn once computed.
    fn slice_overlay(&mut self, ui: &Ui, painter: &egui::Painter, cam: &PixelCamera, rect: Rect) {
        let wanted = self.settings.click == ClickAction::Point && self.settings.point_slice;
        let (Some(insp), Some(built), true) = (&self.point_inspection, &self.main.built, wanted) else {
            self.slice = None;
            return;
        };
        let key = point_slice::SliceKey::new(built.serial, cam, insp.point);
        if self.slice.as_ref().is_none_or(|s| s.key != key) {
            self.slice = Some(point_slice::Slice::start(built.clone(), *cam, insp.point, self.settings.heat));
        }
        if let Some(slice) = &mut self.slice {
            if !slice.poll() {
                ui.ctx().request_repaint_after(std::time::Duration::from_millis(30));
            }
            slice.draw(painter, rect);
        }
    }

    /// True while shift is held over a closest-point query: a drag moves the point.
    fn moving_point(&self, ui: &Ui) -> bool {
        self.settings.click == ClickAction::Point && self.point_inspection.is_some() && ui.input(|i| i.modifiers.shift)
    }

    /// Draw side `k`'s image into `rect`; returns the image's rectangle (without the legend).
    fn draw_side(&self, painter: &egui::Painter, rect: Rect, k: usize) -> Option<Rect> {
        let side = if k == 0 { &self.main } else { &self.other };
        let (tex, r) = (side.texture.as_ref()?, side.rendered.as_ref()?);
        let uv = Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
        painter.image(tex.id(), rect, uv, Color32::WHITE);
        let image_h = rect.height() * r.frame.camera.height as f32 / r.picture.height as f32;
        if let Some((partial, full_h)) = &side.partial {
            // The rows of the frame in progress, over the finished frame.
            let rows = partial.size()[1] as f32;
            let part = Rect::from_min_size(rect.min, egui::vec2(rect.width(), image_h * rows / *full_h as f32));
            painter.image(partial.id(), part, uv, Color32::WHITE);
        }
        if self.settings.compare
            && let Some(b) = &side.built
        {
            let font = egui::FontId::proportional(15.0);
            painter.text(rect.min + egui::vec2(8.0, 6.0), egui::Align2::LEFT_TOP, b.name.name(), font, Color32::WHITE);
        }
        Some(Rect::from_min_size(rect.min, egui::vec2(rect.width(), image_h)))
    }

    /// Cursor readout, node boxes, picking and the selected node, on the main image.
    fn main_overlays(&mut self, ui: &Ui, painter: &egui::Painter, response: &egui::Response, image_rect: Rect) {
        self.image_rect = Some(image_rect);
        let Some(frame) = self.main.rendered.as_ref().map(|r| r.frame.clone()) else { return };
        let cam = frame.camera;
        self.hover = response.hover_pos().filter(|p| image_rect.contains(*p)).map(|p| {
            let x = ((p.x - image_rect.left()) / image_rect.width() * cam.width as f32) as u32;
            let y = ((p.y - image_rect.top()) / image_rect.height() * cam.height as f32) as u32;
            [x.min(cam.width - 1), y.min(cam.height - 1)]
        });
        let projector = overlay::Projector::new(cam, image_rect);
        if self.settings.show_boxes
            && let Some(built) = self.main.built.as_deref()
        {
            let (depth, up_to) = (self.settings.box_depth, self.settings.boxes_up_to);
            overlay::draw_levels(painter, &projector, built, Some(&frame), depth, up_to, self.settings.box_color);
        }
        if response.clicked()
            && self.settings.click == ClickAction::Point
            && let (Some([x, y]), Some(built)) = (self.hover, &self.main.built)
        {
            let sample = frame.samples[(y * cam.width + x) as usize];
            let point = query_point(&cam.ray(x, y), &sample, &self.scene, self.settings.point_offset);
            self.point_inspection = Some(PointInspection::new(&built.structure, point, [x, y]));
            self.dock = Some(super::panels::Dock::Point);
        }
        // Shift + drag: the point follows the cursor in the plane facing the camera at its
        // depth, searched again at every move.
        if response.dragged_by(egui::PointerButton::Primary)
            && self.moving_point(ui)
            && let (Some([x, y]), Some(built), Some(old)) = (self.hover, &self.main.built, &self.point_inspection)
        {
            let ray = cam.ray(x, y);
            let t = (old.point - ray.origin).dot(cam.forward) / ray.direction.dot(cam.forward);
            if t.is_finite() && t > 0.0 && [x, y] != old.pixel {
                self.point_inspection = Some(PointInspection::new(&built.structure, ray.at(t), [x, y]));
            }
        }
        self.slice_overlay(ui, painter, &cam, image_rect);
        if let (Some(insp), Some(built)) = (&self.point_inspection, &self.main.built) {
            point_inspect::draw(painter, &projector, &built.structure, insp);
        }
        if response.clicked()
            && self.settings.click == ClickAction::Ray
            && let (Some([x, y]), Some(built)) = (self.hover, &self.main.built)
        {
            let sample = frame.samples[(y * cam.width + x) as usize];
            let shadow = frame.shadow_ray_of(x, y, self.scene.surfaces(), self.scene.scale);
            self.inspection = Some(RayInspection::new(&built.structure, cam.ray(x, y), shadow, [x, y], sample));
            self.dock = Some(super::panels::Dock::Ray);
        }
        if let (Some(insp), Some(built)) = (&self.inspection, &self.main.built) {
            ray_inspect::draw(painter, &projector, &built.structure, insp);
        }
        if let Some(kd) = kd_inspect::kd_of(self.main.built.as_deref()) {
            if response.clicked()
                && self.settings.click == ClickAction::Node
                && let (Some([x, y]), Some(built)) = (self.hover, &self.main.built)
            {
                self.kd_selected = kd_inspect::pick(built, &cam.ray(x, y), self.settings.box_depth);
                self.dock = self.kd_selected.map(|_| super::panels::Dock::Node);
            }
            if let Some(node) = self.kd_selected {
                kd_inspect::draw(painter, &projector, kd, node);
            }
        }
        if let Some(built) = self.main.built.as_deref().filter(|b| cell_inspect::handles(b)) {
            if response.clicked()
                && self.settings.click == ClickAction::Node
                && let Some([x, y]) = self.hover
            {
                self.cell_selected = cell_inspect::pick(built, &cam.ray(x, y), self.settings.box_depth);
                self.dock = self.cell_selected.map(|_| super::panels::Dock::Node);
            }
            if let Some(node) = self.cell_selected {
                cell_inspect::draw(painter, &projector, built, node);
            }
        }
        if let Some(b) = inspect::bvh_of(self.main.built.as_deref()) {
            if response.clicked()
                && self.settings.click == ClickAction::Node
                && let Some([x, y]) = self.hover
            {
                self.selected = inspect::pick(b.bvh, &cam.ray(x, y), self.settings.box_depth);
                self.dock = self.selected.map(|_| super::panels::Dock::Node);
            }
            if let Some(node) = self.selected {
                let node = inspect::step(b.bvh, b.topo, node, ui);
                self.selected = Some(node);
                let serial = self.main.built.as_ref().map_or(0, |b| b.serial);
                inspect::draw_selection(painter, &projector, serial, b, node);
            }
        }
    }
}

/// A closest-point query placed from a pixel: in front of the surface its ray hit, `offset`
/// of the scene's size back along the ray; for a miss, level with the scene's centre.
pub fn query_point(ray: &Ray, sample: &Sample, scene: &Scene, offset: f32) -> Vec3 {
    let len = ray.direction.length().max(f32::MIN_POSITIVE);
    let t = match sample.hit {
        Some(h) => (h.t - offset * scene.scale / len).max(0.0),
        None => (scene.bounds.centroid() - ray.origin).dot(ray.direction) / (len * len),
    };
    ray.at(t)
}
