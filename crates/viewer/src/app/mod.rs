//! The egui viewer: the scene drawn by the GPU ray caster (CPU when there is no adapter), with
//! the structure, its build parameters and the render mode chosen live.
//!
//! - `camera.rs`: orbit / pan / zoom / fly camera.
//! - `scene.rs`: meshes, built-in scenes, builds on a worker thread.
//! - `render.rs`: one traced and shaded frame.
//! - `overlay.rs`: wireframes (BVH node boxes) projected over the image.
//! - `inspect.rs`: the BVH node inspector (picking, SAH terms, bucket plot).
//! - `panels.rs`: the side panels (controls, statistics, cursor readout).

mod camera;
mod inspect;
mod overlay;
mod panels;
mod render;
mod scene;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use egui::{ColorImage, TextureHandle, TextureOptions};
use rayscope_core::render::{HeatOptions, Mode, PixelCamera};
use rayscope_core::select::BuildOptions;
use rayscope_gpu::{Backend, GpuContext};

pub use camera::OrbitCamera;
use render::Rendered;
use scene::{Built, Job, Scene};

/// What the user has chosen.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Structure (`--accel` name).
    pub accel: String,
    /// Its build parameters.
    pub options: BuildOptions,
    /// Render mode.
    pub mode: Mode,
    /// Heatmap colour map, scale and weights.
    pub heat: HeatOptions,
    /// Draw BVH node boxes.
    pub show_boxes: bool,
    /// The depth whose boxes are drawn.
    pub box_depth: u32,
    /// Draw every level up to `box_depth`, not only that level.
    pub boxes_up_to: bool,
    /// While the camera moves, render at 1/this of the resolution.
    pub moving_downscale: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            accel: "bvh-sah".into(),
            options: BuildOptions::default(),
            mode: Mode::Shaded,
            heat: HeatOptions::default(),
            show_boxes: false,
            box_depth: 3,
            boxes_up_to: false,
            moving_downscale: 3,
        }
    }
}

/// Save a screenshot of the real UI after some frames, then close (`rayscope view --screenshot`).
pub struct ScreenshotRequest {
    /// Where to write the PNG.
    pub path: PathBuf,
    /// Frames to draw first.
    pub frames: u32,
    /// The outcome, once written.
    pub done: Arc<Mutex<Option<Result<(), String>>>>,
}

/// The viewer application.
pub struct ViewerApp {
    gpu: Option<Arc<GpuContext>>,
    /// Why there is no GPU (shown in the stats panel).
    gpu_note: String,
    scene: Scene,
    mesh: Arc<rayscope_core::mesh::Mesh>,
    scene_name: String,
    path_input: String,
    load_error: Option<String>,
    built: Option<Built>,
    job: Option<Job>,
    build_error: Option<String>,
    /// The settings of the last build started.
    built_for: Option<(String, BuildOptions)>,
    pub settings: Settings,
    pub camera: OrbitCamera,
    rendered: Option<Rendered>,
    rendered_for: Option<(OrbitCamera, Settings, [u32; 2])>,
    texture: Option<TextureHandle>,
    moving: bool,
    hover: Option<[u32; 2]>,
    frame_count: u32,
    screenshot: Option<ScreenshotRequest>,
    /// Show wall-clock figures as "…" (snapshot tests: they vary from run to run).
    hide_timings: bool,
    /// The BVH node under inspection.
    pub selected: Option<usize>,
}

impl ViewerApp {
    /// Open `scene` (a file, `bunny`, `teapot` or a built-in scene name). Load errors are shown
    /// in the window, with the bunny in its place.
    pub fn new(scene: &str, screenshot: Option<ScreenshotRequest>) -> Self {
        let (gpu, gpu_note) = match GpuContext::new(Backend::Auto) {
            Ok(ctx) => {
                let note = ctx.describe();
                (Some(Arc::new(ctx)), note)
            }
            Err(e) => (None, format!("{e}; tracing on the CPU")),
        };
        let (mesh, load_error) = match scene::load(scene) {
            Ok(m) => (m, None),
            Err(e) => (scene::load("bunny").unwrap_or_else(|_| rayscope_core::mesh::scenes::empty()), Some(e)),
        };
        let scene_obj = Scene::new(mesh.clone());
        let camera = OrbitCamera::standard(&scene_obj.bounds);
        let mut app = Self {
            gpu,
            gpu_note,
            mesh: Arc::new(mesh),
            scene: scene_obj,
            scene_name: scene.to_string(),
            path_input: String::new(),
            load_error,
            built: None,
            job: None,
            build_error: None,
            built_for: None,
            settings: Settings::default(),
            camera,
            rendered: None,
            rendered_for: None,
            texture: None,
            moving: false,
            hover: None,
            frame_count: 0,
            screenshot,
            hide_timings: false,
            selected: None,
        };
        app.rebuild_if_needed();
        app
    }

    /// A wall-clock figure for display.
    fn timing(&self, text: String) -> String {
        if self.hide_timings { "…".into() } else { text }
    }

    /// Replace the scene.
    pub fn open(&mut self, name: &str) {
        match scene::load(name) {
            Ok(mesh) => {
                self.scene = Scene::new(mesh.clone());
                self.mesh = Arc::new(mesh);
                self.scene_name = name.to_string();
                self.camera = OrbitCamera::standard(&self.scene.bounds);
                self.load_error = None;
                self.built = None;
                self.built_for = None;
                self.rendered_for = None;
                self.rebuild_if_needed();
            }
            Err(e) => self.load_error = Some(e),
        }
    }

    /// Start a build when the structure or its parameters changed since the last one.
    fn rebuild_if_needed(&mut self) {
        let wanted = (self.settings.accel.clone(), self.settings.options);
        if self.built_for.as_ref() == Some(&wanted) {
            return;
        }
        self.job = Some(Job::start(self.mesh.clone(), &wanted.0, wanted.1, self.gpu.clone()));
        self.built_for = Some(wanted);
    }

    /// Collect a finished build.
    fn poll_build(&mut self) {
        if let Some(result) = self.job.as_ref().and_then(Job::poll) {
            self.job = None;
            match result {
                Ok(built) => {
                    self.build_error = None;
                    self.built = Some(built);
                    self.rendered_for = None;
                    self.selected = None;
                }
                Err(e) => self.build_error = Some(e),
            }
        }
    }

    /// Wait for the build in flight (tests, screenshots).
    pub fn finish_build(&mut self) {
        if let Some(job) = self.job.take() {
            match job.wait() {
                Ok(built) => {
                    self.built = Some(built);
                    self.rendered_for = None;
                    self.selected = None;
                }
                Err(e) => self.build_error = Some(e),
            }
        }
    }

    /// Trace a new frame when the camera, settings or size changed.
    fn refresh(&mut self, ctx: &egui::Context, size: [u32; 2]) {
        let Some(built) = &self.built else { return };
        let scale = if self.moving { self.settings.moving_downscale.max(1) } else { 1 };
        let px = [(size[0] / scale).max(1), (size[1] / scale).max(1)];
        let key = (self.camera, self.settings.clone(), px);
        if self.rendered_for.as_ref() == Some(&key) {
            return;
        }
        let camera = PixelCamera::new(&self.camera.camera(), px[0], px[1]);
        let r =
            render::render(self.gpu.as_deref(), &self.scene, built, &camera, self.settings.mode, &self.settings.heat);
        let pic = &r.picture;
        let image = ColorImage::from_rgba_unmultiplied([pic.width as usize, pic.height as usize], pic.bytes());
        let options = if scale > 1 { TextureOptions::NEAREST } else { TextureOptions::LINEAR };
        match &mut self.texture {
            Some(t) => t.set(image, options),
            None => self.texture = Some(ctx.load_texture("ray-cast", image, options)),
        }
        self.rendered = Some(r);
        self.rendered_for = Some(key);
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_build();
        if self.job.is_some() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.handle_dropped_files(&ctx);
        if let (Some(node), Some((bvh, topo))) = (self.selected, inspect::bvh_of(self.built.as_ref())) {
            egui::Panel::bottom("inspector").show(ui, |ui| inspect::panel(ui, bvh, topo, node));
        }
        panels::controls(self, ui);
        panels::stats(self, ui);
        egui::CentralPanel::default().show(ui, |ui| self.viewport(ui));
        self.rebuild_if_needed();
        self.frame_count += 1;
        self.take_screenshot(&ctx);
    }
}

impl ViewerApp {
    fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped: Vec<PathBuf> = ctx.input(|i| i.raw.dropped_files.iter().map(|f| f.path().to_path_buf()).collect());
        if let Some(path) = dropped.first() {
            self.open(&path.to_string_lossy());
        }
    }

    fn take_screenshot(&mut self, ctx: &egui::Context) {
        let Some(req) = &self.screenshot else { return };
        if self.job.is_some() {
            // A screenshot shows the finished structure, not the "building" notice.
            self.finish_build();
            ctx.request_repaint();
            return;
        }
        if self.frame_count < req.frames {
            ctx.request_repaint();
            return;
        }
        let req = self.screenshot.take().expect("checked above");
        let c = ctx.clone();
        ctx.request_screenshot(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
            let result = image::save_buffer(&req.path, &bytes, w as u32, h as u32, image::ExtendedColorType::Rgba8)
                .map_err(|e| format!("{}: {e}", req.path.display()));
            *req.done.lock().expect("screenshot result") = Some(result);
            c.send_viewport_cmd(egui::ViewportCommand::Close);
        });
        ctx.request_repaint();
    }

    /// The image, its interaction and its overlays.
    fn viewport(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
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
        self.fly_keys(ui);
        if self.moving {
            ui.ctx().request_repaint();
        }
        let ppp = ui.ctx().pixels_per_point();
        let legend = if self.settings.mode.is_heatmap() { rayscope_core::render::LEGEND_HEIGHT as f32 } else { 0.0 };
        let size = [((rect.width() * ppp) as u32).max(1), ((rect.height() * ppp - legend).max(1.0)) as u32];
        self.refresh(ui.ctx(), size);
        let painter = ui.painter_at(rect);
        painter.rect_filled(rect, 0.0, egui::Color32::from_rgb(28, 30, 36));
        if let (Some(tex), Some(r)) = (&self.texture, &self.rendered) {
            painter.image(
                tex.id(),
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
            let image_h = rect.height() * r.frame.camera.height as f32 / r.picture.height as f32;
            let image_rect = egui::Rect::from_min_size(rect.min, egui::vec2(rect.width(), image_h));
            self.hover = response.hover_pos().filter(|p| image_rect.contains(*p)).map(|p| {
                let cam = &r.frame.camera;
                let x = ((p.x - image_rect.left()) / image_rect.width() * cam.width as f32) as u32;
                let y = ((p.y - image_rect.top()) / image_rect.height() * cam.height as f32) as u32;
                [x.min(cam.width - 1), y.min(cam.height - 1)]
            });
            if self.settings.show_boxes {
                self.draw_bvh_boxes(&painter, image_rect, r.frame.camera);
            }
            if let Some((bvh, topo)) = inspect::bvh_of(self.built.as_ref()) {
                if response.clicked()
                    && let Some([x, y]) = self.hover
                {
                    self.selected = inspect::pick(bvh, &r.frame.camera.ray(x, y), self.settings.box_depth);
                }
                if let Some(node) = self.selected {
                    let node = inspect::step(bvh, topo, node, ui);
                    self.selected = Some(node);
                    let projector = overlay::Projector::new(r.frame.camera, image_rect);
                    inspect::draw_selection(&painter, &projector, bvh, node);
                }
            }
        }
        if self.job.is_some() {
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "building…",
                egui::FontId::proportional(18.0),
                egui::Color32::WHITE,
            );
        }
    }

    fn fly_keys(&mut self, ui: &egui::Ui) {
        let dt = ui.input(|i| i.stable_dt).min(0.1);
        let key = |k: egui::Key| ui.input(|i| i.key_down(k)) as i32 as f32;
        let (f, r, u) = (
            key(egui::Key::W) - key(egui::Key::S),
            key(egui::Key::D) - key(egui::Key::A),
            key(egui::Key::E) - key(egui::Key::Q),
        );
        if ui.ctx().memory(|m| m.focused().is_none()) && (f != 0.0 || r != 0.0 || u != 0.0) {
            self.camera.fly(f * dt, r * dt, u * dt);
            self.moving = true;
        }
    }

    fn draw_bvh_boxes(&self, painter: &egui::Painter, rect: egui::Rect, camera: PixelCamera) {
        let Some(Built { structure: rayscope_core::select::Structure::Bvh(bvh), .. }) = &self.built else { return };
        let nodes = &bvh.bvh().nodes;
        let depths = overlay::bvh_depths(nodes);
        let max = depths.iter().copied().max().unwrap_or(0);
        let projector = overlay::Projector::new(camera, rect);
        let d = self.settings.box_depth;
        for (node, &nd) in nodes.iter().zip(&depths) {
            if nd == d || (self.settings.boxes_up_to && nd < d) {
                let stroke = egui::Stroke::new(1.0, overlay::depth_color(nd, max));
                overlay::draw_box(painter, &projector, &node.bounds(), stroke);
            }
        }
    }
}

#[cfg(test)]
mod tests;
