//! The closest-point cost over a slice: the plane through the query point facing the camera,
//! sampled on a grid of cells across the image, each cell's centre queried with the structure's
//! counters (`C_trav · nodes + C_isect · primitives`, as the heatmaps weigh rays) on a worker
//! thread, and drawn over the image: where in space closest-point queries are expensive
//! (far from the mesh, on the medial axis between two surfaces, near big overlapping boxes).

use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};

use egui::{Color32, Rect};
use glam::Vec3;
use rayscope_core::render::shade::percentile;
use rayscope_core::render::{Colormap, HeatOptions, PixelCamera};

use super::scene::Built;

/// Cells across the image.
const COLS: u32 = 80;

/// What a slice was computed for: the build, the view and the plane's depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SliceKey {
    serial: u64,
    eye: Vec3,
    forward: Vec3,
    depth: f32,
    size: [u32; 2],
}

impl SliceKey {
    /// The slice through `point` seen by `camera` on build `serial`.
    pub fn new(serial: u64, camera: &PixelCamera, point: Vec3) -> Self {
        let depth = (point - camera.eye).dot(camera.forward);
        Self { serial, eye: camera.eye, forward: camera.forward, depth, size: [camera.width, camera.height] }
    }
}

/// A slice's costs, or the worker computing them.
pub struct Slice {
    /// What it is of.
    pub key: SliceKey,
    /// Cells across and down.
    pub cols: u32,
    /// Cells down.
    pub rows: u32,
    /// Cost per cell, row by row (empty until computed).
    pub cost: Vec<f32>,
    done: Option<Receiver<Vec<f32>>>,
}

impl Slice {
    /// Start computing the slice through `point` seen by `camera`, on a worker thread.
    pub fn start(built: Arc<Built>, camera: PixelCamera, point: Vec3, heat: HeatOptions) -> Self {
        let key = SliceKey::new(built.serial, &camera, point);
        let cols = COLS.min(camera.width.max(1));
        let rows = ((cols as f32 * camera.height as f32 / camera.width.max(1) as f32).round() as u32).max(1);
        let (tx, done) = channel();
        let slice = Self { key, cols, rows, cost: Vec::new(), done: Some(done) };
        let queries = slice.points(&camera);
        std::thread::spawn(move || {
            let costs = built.structure.accel().closest_points_counted(&queries);
            let weigh = |s: &rayscope_core::accel::QueryStats| {
                heat.c_trav * (s.nodes_visited + s.cells_walked) as f32 + heat.c_isect * s.prims_tested as f32
            };
            let _ = tx.send(costs.iter().map(|(_, s)| weigh(s)).collect());
        });
        slice
    }

    /// The world point at each cell's centre, row by row: where `camera`'s ray through the
    /// cell's centre meets the slice's plane.
    pub fn points(&self, camera: &PixelCamera) -> Vec<Vec3> {
        let (cols, rows) = (self.cols, self.rows);
        (0..rows * cols)
            .map(|i| {
                let x = ((i % cols) as f32 + 0.5) / cols as f32 * camera.width as f32;
                let y = ((i / cols) as f32 + 0.5) / rows as f32 * camera.height as f32;
                let ray = camera.ray((x as u32).min(camera.width - 1), (y as u32).min(camera.height - 1));
                ray.at(self.key.depth / ray.direction.dot(camera.forward))
            })
            .collect()
    }

    /// Take the costs once the worker is done; true when they are in.
    pub fn poll(&mut self) -> bool {
        if let Some(rx) = &self.done
            && let Ok(cost) = rx.try_recv()
        {
            self.cost = cost;
            self.done = None;
        }
        self.done.is_none()
    }

    /// Wait for the costs (tests).
    #[cfg(test)]
    pub fn finish(&mut self) {
        if let Some(rx) = self.done.take() {
            self.cost = rx.recv().unwrap_or_default();
        }
    }

    /// The colour scale's top: the 99th percentile, as the heatmaps use.
    pub fn top(&self) -> f32 {
        percentile(&self.cost, 99.0).max(f32::MIN_POSITIVE)
    }

    /// Draw the cells over the image rectangle, half transparent, and a one-line key.
    pub fn draw(&self, painter: &egui::Painter, rect: Rect) {
        if self.cost.is_empty() {
            return;
        }
        let top = self.top();
        let (w, h) = (rect.width() / self.cols as f32, rect.height() / self.rows as f32);
        for (i, &c) in self.cost.iter().enumerate() {
            let [r, g, b, _] = Colormap::Turbo.color((c / top).min(1.0));
            let min = rect.min + egui::vec2((i as u32 % self.cols) as f32 * w, (i as u32 / self.cols) as f32 * h);
            let cell = Rect::from_min_size(min, egui::vec2(w, h));
            painter.rect_filled(cell, 0.0, Color32::from_rgba_unmultiplied(r, g, b, 140));
        }
        let mean = self.cost.iter().sum::<f32>() / self.cost.len() as f32;
        let text = format!("closest-point cost on the slice: mean {mean:.1}, red >= {top:.1}");
        let pos = rect.left_bottom() + egui::vec2(6.0, -6.0);
        let font = egui::FontId::proportional(13.0);
        painter.text(pos, egui::Align2::LEFT_BOTTOM, text, font, Color32::WHITE);
    }
}
