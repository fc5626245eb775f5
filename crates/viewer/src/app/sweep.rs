//! Sweep plots: one click builds the structure at a range of one parameter's values (grid
//! density, buckets, largest leaf) or builds every structure, traces a small frame of the
//! current view with each on a worker thread, and plots the measured cost per pixel (nodes +
//! primitive tests, weighted as the heatmap weighs them) and the SAH cost against the
//! parameter: the curve a student would otherwise write down by hand.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, TryRecvError, channel};

use egui::{Color32, Ui};
use egui_plot::{Line, Plot, Points};
use rayscope_core::render::{Frame, HeatOptions, PixelCamera};
use rayscope_core::select::{BuildOptions, Kind};
use rayscope_core::workload::Camera;

use super::scene::Held;
use super::scene::Scene;

/// What is swept.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepKind {
    /// The grid's cells per triangle λ.
    GridDensity,
    /// The binned SAH's buckets B.
    Bins,
    /// The BVH's largest leaf.
    MaxLeaf,
    /// Every structure, default parameters.
    Structures,
}

impl SweepKind {
    /// Every sweep, in menu order.
    pub const ALL: [SweepKind; 4] =
        [SweepKind::GridDensity, SweepKind::Bins, SweepKind::MaxLeaf, SweepKind::Structures];

    /// Its name on the button and the x axis.
    pub fn label(self) -> &'static str {
        match self {
            SweepKind::GridDensity => "grid λ (cells per triangle)",
            SweepKind::Bins => "bvh-sah buckets B",
            SweepKind::MaxLeaf => "bvh-sah max leaf size",
            SweepKind::Structures => "every structure",
        }
    }

    /// The values swept, each with the structure and options it builds.
    fn points(self, base: &BuildOptions) -> Vec<(f64, String, Kind, BuildOptions)> {
        let with = |f: &dyn Fn(&mut BuildOptions)| {
            let mut o = *base;
            f(&mut o);
            o
        };
        match self {
            SweepKind::GridDensity => [0.125f32, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0]
                .map(|d| {
                    (
                        d as f64,
                        format!("λ {d}"),
                        Kind::Grid,
                        with(&|o| o.grid = rayscope_core::accel::grid::GridParams { density: d, resolution: None }),
                    )
                })
                .to_vec(),
            SweepKind::Bins => [2usize, 3, 4, 6, 8, 12, 16, 24, 32, 48, 64]
                .map(|b| (b as f64, format!("B {b}"), Kind::BvhSah, with(&|o| o.bvh.bins = b)))
                .to_vec(),
            SweepKind::MaxLeaf => [1usize, 2, 3, 4, 6, 8, 12, 16, 24, 32]
                .map(|m| (m as f64, format!("leaf {m}"), Kind::BvhSah, with(&|o| o.bvh.max_leaf_size = m)))
                .to_vec(),
            SweepKind::Structures => {
                Kind::STRUCTURES.iter().enumerate().map(|(i, &k)| (i as f64, k.name().to_string(), k, *base)).collect()
            }
        }
    }
}

/// One measured point.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    /// The parameter's value (the structure's index for a sweep over structures).
    pub x: f64,
    /// What was built.
    pub label: String,
    /// Mean weighted cost per pixel of the frame traced with it.
    pub cost: f64,
    /// Its SAH cost, where its family has one.
    pub sah: Option<f64>,
}

/// A sweep, running or done.
pub struct Sweep {
    /// What is swept.
    pub kind: SweepKind,
    /// The points measured so far, in order.
    pub points: Vec<SweepPoint>,
    /// How many there will be.
    pub total: usize,
    rx: Option<Receiver<SweepPoint>>,
}

/// Width of the frames traced for a sweep (height follows the view's aspect).
const WIDTH: u32 = 192;

impl Sweep {
    /// Start measuring `kind` on `scene` through `camera`'s view at the aspect `aspect`
    /// (width / height), weighting as `heat`.
    pub fn start(
        kind: SweepKind,
        scene: Arc<Scene>,
        base: BuildOptions,
        camera: &Camera,
        aspect: f32,
        heat: HeatOptions,
    ) -> Self {
        let points = kind.points(&BuildOptions { layout: rayscope_core::accel::bvh::Layout::Bvh2, ..base });
        let total = points.len();
        let (tx, rx) = channel();
        let h = (WIDTH as f32 / aspect.max(0.01)).round().clamp(1.0, 4.0 * WIDTH as f32) as u32;
        let small = PixelCamera::new(camera, WIDTH, h);
        std::thread::spawn(move || {
            for (x, label, name, options) in points {
                let Ok(s) = Held::build(&scene, name, &options) else { continue };
                let mut frame = Frame::untraced(small);
                frame.trace_rows_cpu(s.accel(), 0..small.height, scene.surfaces(), scene.scale, false);
                let n = frame.samples.len().max(1) as f64;
                let cost = frame
                    .samples
                    .iter()
                    .map(|p| (heat.c_trav * p.nodes as f32 + heat.c_isect * p.prims as f32) as f64)
                    .sum::<f64>()
                    / n;
                let sah = s.accel().stats().sah_cost;
                if tx.send(SweepPoint { x, label, cost, sah }).is_err() {
                    return;
                }
            }
        });
        Self { kind, points: Vec::new(), total, rx: Some(rx) }
    }

    /// Take the points measured since the last call; true while more are to come. (A value
    /// whose build fails is skipped: the sweep ends with fewer points.)
    pub fn poll(&mut self) -> bool {
        let Some(rx) = &self.rx else { return false };
        loop {
            match rx.try_recv() {
                Ok(p) => self.points.push(p),
                Err(TryRecvError::Empty) => return true,
                Err(TryRecvError::Disconnected) => break,
            }
        }
        self.done();
        false
    }

    /// True while points are still being measured.
    pub fn running(&self) -> bool {
        self.rx.is_some()
    }

    /// Wait for every point (tests, screenshots).
    pub fn finish(&mut self) {
        if let Some(rx) = &self.rx {
            self.points.extend(rx.iter());
        }
        self.done();
    }

    fn done(&mut self) {
        self.rx = None;
        self.total = self.points.len();
    }
}

impl super::ViewerApp {
    /// Start sweep `kind` on the scene, the applied options and the current view (at the
    /// aspect of the image on screen).
    pub fn start_sweep(&mut self, kind: SweepKind) {
        let frame = self.main.rendered.as_ref().map(|r| r.frame.camera);
        let aspect = frame.map_or(1.5, |c| c.width as f32 / c.height.max(1) as f32);
        let (scene, options, heat) = (self.scene.clone(), self.applied.options, self.applied.heat);
        self.sweep = Some(Sweep::start(kind, scene, options, &self.camera.camera(), aspect, heat));
    }
}

/// The sweep's plots: measured cost per pixel and SAH cost against the parameter.
pub fn plot(ui: &mut Ui, sweep: &Sweep) {
    let running = sweep.running();
    ui.label(format!(
        "{}: {} of {} measured{}",
        sweep.kind.label(),
        sweep.points.len(),
        sweep.total,
        if running { " …" } else { "" }
    ));
    let cost: Vec<[f64; 2]> = sweep.points.iter().map(|p| [p.x, p.cost]).collect();
    let sah: Vec<[f64; 2]> = sweep.points.iter().filter_map(|p| p.sah.map(|s| [p.x, s])).collect();
    let labels: Vec<(f64, String)> = sweep.points.iter().map(|p| (p.x, p.label.clone())).collect();
    let log_x = sweep.kind == SweepKind::GridDensity;
    let fx = move |x: f64| if log_x { x.log2() } else { x };
    let map = |v: &[[f64; 2]]| v.iter().map(|p| [fx(p[0]), p[1]]).collect::<Vec<_>>();
    let (cost, sah) = (map(&cost), map(&sah));
    let x_label = if log_x { "λ (log2 scale)".to_string() } else { sweep.kind.label().to_string() };
    let structures = sweep.kind == SweepKind::Structures;
    let formatter = move |mark: egui_plot::GridMark, _: &std::ops::RangeInclusive<f64>| {
        if structures {
            labels.iter().find(|(x, _)| (*x - mark.value).abs() < 1e-9).map_or(String::new(), |l| l.1.clone())
        } else if log_x {
            format!("{}", 2f64.powf(mark.value))
        } else {
            format!("{}", mark.value)
        }
    };
    ui.horizontal(|ui| {
        let w = (ui.available_width() / 2.0 - 8.0).max(160.0);
        for (title, points, color) in [
            ("measured cost per pixel", cost, Color32::LIGHT_BLUE),
            ("SAH cost of the tree", sah, Color32::from_rgb(255, 170, 60)),
        ] {
            if points.is_empty() && !running {
                ui.label(format!("{title}: none (this structure has no SAH cost)"));
                continue;
            }
            Plot::new(title)
                .width(w)
                .height(150.0)
                .allow_scroll(false)
                .x_axis_label(x_label.clone())
                .x_axis_formatter(formatter.clone())
                .y_axis_label(title)
                .include_y(0.0)
                .show(ui, |p| {
                    p.line(Line::new(title, points.clone()).color(color));
                    p.points(Points::new(title, points).color(color).radius(3.0));
                });
        }
    });
    if structures {
        ui.small("SAH costs of different families are not comparable (each its own model); the measured cost is");
    }
}
