//! The egui viewer: the scene drawn by the GPU ray caster (CPU when there is no adapter), with
//! the structure, its build parameters and the render mode chosen live.
//!
//! - `camera.rs`: orbit / pan / zoom / fly camera.
//! - `scene.rs`: meshes, built-in scenes, builds on a worker thread.
//! - `render.rs`: the tracer choice, what a frame depends on, one band of rows traced.
//! - `worker.rs`: the render worker thread (generations, bands, partial frames).
//! - `frames.rs`: asking the worker for frames and showing what it sends back.
//! - `bench.rs`: `view --bench-orbit`, the camera orbited through the real app loop, timed.
//! - `overlay.rs`: wireframes (BVH node boxes) projected over the image.
//! - `cell_inspect.rs`: the octree and grid inspector (node or cell, children, what it lists).
//! - `inspect.rs`: the BVH node inspector (picking, SAH terms, bucket plot).
//! - `shape_view.rs`, `mt_view.rs`: the primitive test of a ray, term by term (triangles,
//!   spheres, rectangles).
//! - `point_inspect.rs`, `point_slice.rs`: the closest-point inspector and its cost over a slice.
//! - `ray_inspect.rs`, `ray_panel.rs`: the ray inspector (a clicked ray's recorded steps, drawn
//!   step by step over the image, and explained in the panel).
//! - `plots.rs`: histograms of per-pixel cost and leaf sizes, SAH cost per depth.
//! - `panels.rs`: the side panels (controls, statistics, cursor readout).
//! - `side.rs`: one structure on screen (build, frame, texture); the compare view has two.
//! - `viewport.rs`: the image(s), camera interaction, overlays, shared heat scale.

mod bench;
mod camera;
mod cell_inspect;
mod frames;
mod inspect;
mod kd_inspect;
pub mod lessons;
mod mt_view;
mod overlay;
mod panels;
mod plots;
mod point_inspect;
mod point_slice;
mod ray_inspect;
mod ray_panel;
mod render;
pub(crate) mod scene;
mod shape_view;
mod side;
mod sweep;
mod tree_browser;
mod viewport;
mod worker;

use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rayscope_core::accel::bvh::Layout;
use rayscope_core::render::{HeatOptions, Mode};
use rayscope_core::select::{BuildOptions, Kind};
use rayscope_gpu::{Backend, GpuContext};

pub use bench::OrbitBench;
pub use camera::OrbitCamera;
pub use render::TracerChoice;
use scene::Scene;
use side::Side;

/// What the user has chosen. Three kinds of fields: those that define the traced frame
/// (structure, parameters, tracer, compare choice, downscale, the mode's need for shadow
/// rays), those that only shade it (mode, heat options: the kept frame is shaded again) and
/// overlays (node boxes, click mode, plots: drawn over the image, nothing traced or shaded).
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Structure.
    pub accel: Kind,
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
    /// What colours the node boxes (BVHs: depth, SAH share or children's overlap).
    pub box_color: overlay::BoxColor,
    /// While the camera moves, render at 1/this of the resolution.
    pub moving_downscale: u32,
    /// Show a second structure beside the first, same camera, one heat scale.
    pub compare: bool,
    /// The second structure (with the same build parameters).
    pub compare_accel: Kind,
    /// What a click on the image does.
    pub click: ClickAction,
    /// Closest-point clicks: the query point lies this far in front of the clicked surface,
    /// as a fraction of the scene's size.
    pub point_offset: f32,
    /// Closest-point clicks: draw the query cost over the plane through the point.
    pub point_slice: bool,
    /// Show the plots panel.
    pub show_plots: bool,
    /// Show the tree browser.
    pub show_tree: bool,
    /// Who traces.
    pub tracer: TracerChoice,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            accel: Kind::BvhSah,
            // The binary tree, as taught: its nodes are what the boxes, the inspector and the
            // heatmaps show (the layout menu offers the faster wide layouts).
            options: BuildOptions::default().with_layout(Layout::Bvh2),
            mode: Mode::Shaded,
            heat: HeatOptions::default(),
            show_boxes: false,
            box_depth: 3,
            boxes_up_to: false,
            box_color: overlay::BoxColor::Depth,
            moving_downscale: 3,
            compare: false,
            compare_accel: Kind::BvhMedian,
            click: ClickAction::Ray,
            point_offset: 0.08,
            point_slice: false,
            show_plots: false,
            show_tree: false,
            tracer: TracerChoice::Auto,
        }
    }
}

/// What a click on the image does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClickAction {
    /// Record the pixel's ray and show its steps.
    Ray,
    /// Pick the BVH node the ray enters at the overlay's depth (BVHs only).
    Node,
    /// Place a query point in front of the surface and show its closest-point search.
    Point,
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
    /// Which adapter there is, or why none (shown in the stats panel).
    gpu_note: String,
    scene: Arc<Scene>,
    scene_name: String,
    path_input: String,
    load_error: Option<String>,
    /// A scene being opened.
    loading: Option<scene::Loading>,
    /// The structure chosen.
    main: Side,
    /// The structure it is compared with.
    other: Side,
    /// What the panels show and edit.
    pub settings: Settings,
    /// What builds and frames follow: `settings` once edits settle (see [`Self::apply_settings`]).
    applied: Settings,
    /// When `settings` last changed.
    edited: (Settings, Instant),
    pub camera: OrbitCamera,
    /// Traces frames off the UI thread.
    worker: worker::Worker,
    /// The last request: what it traces, how it shades, its generation.
    requested: Option<(render::TraceKey, render::ShadeKey, u64)>,
    /// The generation of the finished frames on screen.
    shown: u64,
    /// True when they are a downscaled preview.
    shown_preview: bool,
    /// Finished frames shown so far (`--bench-orbit` counts them).
    images_shown: u64,
    moving: bool,
    /// The pixel under the cursor, in the main image.
    hover: Option<[u32; 2]>,
    /// Where the main image was last drawn (clicks map to its pixels).
    image_rect: Option<egui::Rect>,
    frame_count: u32,
    screenshot: Option<ScreenshotRequest>,
    /// `view --bench-orbit`: the measurement in progress.
    bench: Option<OrbitBench>,
    /// Show wall-clock figures as "…" (snapshot tests: they vary from run to run).
    hide_timings: bool,
    /// The BVH node under inspection.
    pub selected: Option<usize>,
    /// The k-d node under inspection.
    pub kd_selected: Option<u32>,
    /// The octree node or grid cell in the node inspector.
    pub cell_selected: Option<rayscope_core::accel::NodeRef>,
    /// The closest-point cost over the query point's slice plane.
    slice: Option<point_slice::Slice>,
    /// The ray under inspection.
    inspection: Option<ray_inspect::RayInspection>,
    /// The closest-point query under inspection.
    point_inspection: Option<point_inspect::PointInspection>,
    /// The sweep plot, running or done.
    sweep: Option<sweep::Sweep>,
    /// The lesson chosen, and whether what it opens is still to be opened.
    lesson: Option<(&'static lessons::Lesson, bool)>,
    /// `frame_count` when the lesson opened its inspector (screenshots wait a few frames more).
    lesson_opened_at: u32,
    /// The bottom dock's open tab, if any.
    dock: Option<panels::Dock>,
}

/// The default adapter for tracing (Vulkan: a real GPU, else lavapipe), or why there is none.
pub fn open_gpu() -> Result<Arc<GpuContext>, String> {
    GpuContext::new(Backend::Auto).map(Arc::new).map_err(|e| e.to_string())
}

/// Edits that take keyboard focus (a number typed into a field) apply after this pause, or
/// when the field loses focus, not per keystroke.
const EDIT_PAUSE: Duration = Duration::from_millis(400);

impl ViewerApp {
    /// Open `scene` (a file, `bunny`, `teapot` or a built-in scene name), tracing with `gpu`
    /// (from [`open_gpu`]) or, when there is none, on the CPU. Load errors are shown in the
    /// window, with the bunny in its place.
    pub fn new(scene: &str, screenshot: Option<ScreenshotRequest>, gpu: Result<Arc<GpuContext>, String>) -> Self {
        let (gpu, gpu_note) = match gpu {
            Ok(ctx) => {
                let note = ctx.describe();
                (Some(ctx), note)
            }
            Err(e) => (None, format!("{e}; tracing on the CPU")),
        };
        let (scene_obj, load_error) = match scene::load(scene) {
            Ok(s) => (s, None),
            Err(e) => {
                (scene::load("bunny").unwrap_or_else(|_| Scene::new(rayscope_core::mesh::scenes::empty())), Some(e))
            }
        };
        let camera = OrbitCamera::standard(&scene_obj.bounds);
        let mut app = Self {
            gpu,
            gpu_note,
            scene: Arc::new(scene_obj),
            // What is shown: the bunny in place of a scene that failed to load.
            scene_name: if load_error.is_some() { "bunny".to_string() } else { scene.to_string() },
            path_input: String::new(),
            load_error,
            loading: None,
            main: Side::default(),
            other: Side::default(),
            settings: Settings::default(),
            applied: Settings::default(),
            edited: (Settings::default(), Instant::now()),
            camera,
            worker: worker::Worker::start(),
            requested: None,
            shown: 0,
            shown_preview: false,
            images_shown: 0,
            moving: false,
            hover: None,
            image_rect: None,
            frame_count: 0,
            screenshot,
            bench: None,
            hide_timings: false,
            selected: None,
            kd_selected: None,
            cell_selected: None,
            slice: None,
            inspection: None,
            point_inspection: None,
            lesson: None,
            lesson_opened_at: 0,
            sweep: None,
            dock: None,
        };
        app.rebuild_if_needed();
        app
    }

    /// Start with `tracer` (`view --tracer`).
    pub fn with_tracer(mut self, tracer: TracerChoice) -> Self {
        self.settings.tracer = tracer;
        self.applied.tracer = tracer;
        self.edited.0 = self.settings.clone();
        // The build started for the default tracer may not fit: the next frame builds anew.
        self.main.reset();
        self.rebuild_if_needed();
        self
    }

    /// Measure an orbit of `seconds` (`view --bench-orbit`); the result is printed and the
    /// window closes.
    pub fn with_bench(mut self, bench: OrbitBench) -> Self {
        self.bench = Some(bench);
        self
    }

    /// A wall-clock figure for display.
    fn timing(&self, text: String) -> String {
        if self.hide_timings { "…".into() } else { text }
    }

    /// Replace the scene: loaded off the UI thread, shown once loaded (a load error is shown
    /// in the window and the scene stays).
    pub fn open(&mut self, name: &str) {
        self.loading = Some(scene::Loading::start(name));
    }

    /// Take the scene loaded, if it is.
    fn poll_load(&mut self) {
        if let Some(result) = self.loading.as_ref().and_then(scene::Loading::poll) {
            let name = self.loading.take().expect("polled above").name;
            self.opened(&name, result);
        }
    }

    /// Wait for the scene being opened, if any (tests and screenshots).
    pub fn finish_load(&mut self) {
        if let Some(loading) = self.loading.take() {
            let result = loading.wait();
            self.opened(&loading.name, result);
        }
    }

    fn opened(&mut self, name: &str, result: Result<Scene, String>) {
        match result {
            Ok(scene) => {
                self.scene = Arc::new(scene);
                self.scene_name = name.to_string();
                self.camera = OrbitCamera::standard(&self.scene.bounds);
                self.load_error = None;
                self.main.reset();
                self.other.reset();
                self.requested = None;
                self.selected = None;
                self.kd_selected = None;
                self.cell_selected = None;
                self.inspection = None;
                self.point_inspection = None;
                self.sweep = None;
                self.rebuild_if_needed();
            }
            Err(e) => self.load_error = Some(e),
        }
    }

    /// The tracer the applied settings mean here.
    fn tracer(&self) -> render::Tracer {
        self.applied.tracer.resolve(self.gpu.as_deref())
    }

    /// Follow `settings` once they settle: at once, unless a text field has keyboard focus, in
    /// which case after [`EDIT_PAUSE`] without change (typing "64" builds once, not for "6").
    fn apply_settings(&mut self, ctx: &egui::Context) {
        if self.settings != self.edited.0 {
            self.edited = (self.settings.clone(), Instant::now());
        }
        let paused = self.edited.1.elapsed() >= EDIT_PAUSE;
        if self.applied != self.settings {
            if !ctx.egui_wants_keyboard_input() || paused {
                self.applied = self.settings.clone();
            } else {
                ctx.request_repaint_after(EDIT_PAUSE);
            }
        }
    }

    /// Start the builds whose structure, parameters or tracer changed.
    fn rebuild_if_needed(&mut self) {
        let s = &self.applied;
        let tracer = self.tracer();
        // The wide collapses are read by the CPU traversal only: not built for the GPU.
        let layout = if tracer == render::Tracer::Cpu { s.options.layout } else { Layout::Bvh2 };
        let options = BuildOptions { layout, ..s.options };
        let key = |kind: Kind| (kind, options, tracer);
        self.main.rebuild_if_needed(&self.scene, key(s.accel), self.gpu.clone());
        if s.compare {
            self.other.rebuild_if_needed(&self.scene, key(s.compare_accel), self.gpu.clone());
        }
    }

    /// The structures on screen: the main one, and the compared one in compare mode.
    fn sides(&self) -> Vec<&Side> {
        if self.applied.compare { vec![&self.main, &self.other] } else { vec![&self.main] }
    }

    /// True while a scene loads or a build runs.
    fn building(&self) -> bool {
        self.loading.is_some() || self.main.job.is_some() || self.other.job.is_some()
    }

    /// Collect finished builds.
    fn poll_build(&mut self) {
        let main = self.main.poll();
        self.other.poll();
        self.builds_done(main);
    }

    /// Wait for the builds in flight (tests, screenshots), including those their results
    /// start (a parameter changed while one ran).
    pub fn finish_build(&mut self) {
        self.finish_load();
        loop {
            let main = self.main.finish();
            self.other.finish();
            self.builds_done(main);
            self.rebuild_if_needed();
            if !self.building() {
                break;
            }
        }
    }

    /// A new main structure drops what was picked on the old one.
    fn builds_done(&mut self, main: bool) {
        if main {
            self.selected = None;
            self.kd_selected = None;
            self.cell_selected = None;
            self.inspection = None;
            self.point_inspection = None;
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.show(ui);
    }
}

impl ViewerApp {
    /// One frame of the whole window (the tests drive this without eframe).
    pub fn show(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let started = Instant::now();
        self.bench_step(&ctx);
        self.receive_frames(&ctx);
        self.poll_load();
        self.poll_build();
        if self.sweep.as_mut().is_some_and(|s| s.poll()) {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
        if self.building() {
            ctx.request_repaint_after(Duration::from_millis(50));
        }
        self.handle_dropped_files(&ctx);
        panels::dock(self, ui);
        panels::controls(self, ui);
        panels::stats(self, ui);
        // No panel fill under the image: the viewport paints its own background where no image
        // covers it (each layer drawn costs a full pass over its pixels on a software adapter).
        egui::CentralPanel::default().frame(egui::Frame::NONE).show(ui, |ui| self.viewport(ui));
        self.apply_settings(&ctx);
        self.rebuild_if_needed();
        self.lesson_step();
        self.frame_count += 1;
        self.take_screenshot(&ctx);
        self.bench_record(started);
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
        let sweeping = self.sweep.as_ref().is_some_and(|s| s.running());
        if self.building() || !self.frames_current() || self.lesson.is_some_and(|l| l.1) || sweeping {
            if let Some(s) = &mut self.sweep {
                s.finish();
            }
            // A screenshot shows the finished structure and frame, not a notice or a frame
            // in progress (only here does the UI thread wait for them).
            self.finish_build();
            self.finish_render(ctx, Duration::from_secs(600));
            ctx.request_repaint();
            return;
        }
        if self.frame_count < req.frames.max(self.lesson_opened_at + 3) {
            ctx.request_repaint();
            return;
        }
        let req = self.screenshot.take().expect("checked above");
        // A scene that failed to load was replaced by the bunny: no screenshot of the wrong
        // scene, and the error is the command's.
        if let Some(e) = &self.load_error {
            *req.done.lock().expect("screenshot result") = Some(Err(format!("{e} (no screenshot written)")));
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            return;
        }
        let c = ctx.clone();
        ctx.request_screenshot(move |image| {
            let [w, h] = image.size;
            let bytes: Vec<u8> = image.pixels.iter().flat_map(|p| p.to_array()).collect();
            let result = rayscope_gpu::render::save_rgba(&req.path, &bytes, w as u32, h as u32).map_err(String::from);
            *req.done.lock().expect("screenshot result") = Some(result);
            c.send_viewport_cmd(egui::ViewportCommand::Close);
        });
        ctx.request_repaint();
    }
}

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_teaching;
