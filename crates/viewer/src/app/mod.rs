//! The egui viewer: the scene drawn by the GPU ray caster (CPU when there is no adapter), with
//! the structure, its build parameters and the render mode chosen live.
//!
//! - `camera.rs`: orbit / pan / zoom / fly camera.
//! - `scene.rs`: meshes, built-in scenes, builds on a worker thread.
//! - `render.rs`: one traced and shaded frame.
//! - `overlay.rs`: wireframes (BVH node boxes) projected over the image.
//! - `inspect.rs`: the BVH node inspector (picking, SAH terms, bucket plot).
//! - `ray_inspect.rs`: the ray inspector (a clicked ray's recorded steps, drawn and listed).
//! - `plots.rs`: histograms of per-pixel cost and leaf sizes, SAH cost per depth.
//! - `panels.rs`: the side panels (controls, statistics, cursor readout).
//! - `side.rs`: one structure on screen (build, frame, texture); the compare view has two.
//! - `viewport.rs`: the image(s), camera interaction, overlays, shared heat scale.

mod camera;
mod inspect;
mod overlay;
mod panels;
mod plots;
mod ray_inspect;
mod render;
mod scene;
mod side;
mod viewport;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use rayscope_core::render::{HeatOptions, Mode};
use rayscope_core::select::BuildOptions;
use rayscope_gpu::{Backend, GpuContext};

pub use camera::OrbitCamera;
use scene::Scene;
use side::Side;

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
    /// Show a second structure beside the first, same camera, one heat scale.
    pub compare: bool,
    /// The second structure (with the same build parameters).
    pub compare_accel: String,
    /// A click on the image inspects its ray (else it picks a BVH node).
    pub click_inspects_ray: bool,
    /// Show the plots panel.
    pub show_plots: bool,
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
            compare: false,
            compare_accel: "bvh-median".into(),
            click_inspects_ray: true,
            show_plots: false,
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
    /// Which adapter traces, or why none does (shown in the stats panel).
    gpu_note: String,
    scene: Scene,
    mesh: Arc<rayscope_core::mesh::Mesh>,
    scene_name: String,
    path_input: String,
    load_error: Option<String>,
    /// The structure chosen.
    main: Side,
    /// The structure it is compared with.
    other: Side,
    pub settings: Settings,
    pub camera: OrbitCamera,
    /// What the frames on screen were traced for.
    rendered_for: Option<(OrbitCamera, Settings, [u32; 2])>,
    moving: bool,
    /// The pixel under the cursor, in the main image.
    hover: Option<[u32; 2]>,
    frame_count: u32,
    screenshot: Option<ScreenshotRequest>,
    /// Show wall-clock figures as "…" (snapshot tests: they vary from run to run).
    hide_timings: bool,
    /// The BVH node under inspection.
    pub selected: Option<usize>,
    /// The ray under inspection.
    inspection: Option<ray_inspect::RayInspection>,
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
            main: Side::default(),
            other: Side::default(),
            settings: Settings::default(),
            camera,
            rendered_for: None,
            moving: false,
            hover: None,
            frame_count: 0,
            screenshot,
            hide_timings: false,
            selected: None,
            inspection: None,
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
                self.main.reset();
                self.other.reset();
                self.rendered_for = None;
                self.selected = None;
                self.rebuild_if_needed();
            }
            Err(e) => self.load_error = Some(e),
        }
    }

    /// Start the builds whose structure or parameters changed.
    fn rebuild_if_needed(&mut self) {
        let s = &self.settings;
        self.main.rebuild_if_needed(&self.mesh, &s.accel, s.options, self.gpu.clone());
        if s.compare {
            self.other.rebuild_if_needed(&self.mesh, &s.compare_accel, s.options, self.gpu.clone());
        }
    }

    /// True while a build runs.
    fn building(&self) -> bool {
        self.main.job.is_some() || self.other.job.is_some()
    }

    /// Collect finished builds.
    fn poll_build(&mut self) {
        let done = (self.main.poll(), self.other.poll());
        self.builds_done(done);
    }

    /// Wait for the builds in flight (tests, screenshots).
    pub fn finish_build(&mut self) {
        let done = (self.main.finish(), self.other.finish());
        self.builds_done(done);
    }

    /// A new main structure drops what was picked on the old one; either side re-renders.
    fn builds_done(&mut self, (main, other): (bool, bool)) {
        if main {
            self.selected = None;
            self.inspection = None;
        }
        if main || other {
            self.rendered_for = None;
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_build();
        if self.building() {
            ctx.request_repaint_after(std::time::Duration::from_millis(50));
        }
        self.handle_dropped_files(&ctx);
        if self.settings.show_plots {
            egui::Panel::bottom("plots").show(ui, |ui| plots::panel(self, ui));
        }
        if let (Some(insp), Some(built)) = (&self.inspection, &self.main.built) {
            egui::Panel::bottom("ray").show(ui, |ui| ray_inspect::panel(ui, &built.structure, insp));
        }
        if let (Some(node), Some((bvh, topo))) = (self.selected, inspect::bvh_of(self.main.built.as_ref())) {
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
        if self.building() {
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
}

#[cfg(test)]
mod tests;
