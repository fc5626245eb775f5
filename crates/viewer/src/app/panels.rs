//! The panels: scene, structure and build parameters, render mode and heat scale, tracer,
//! overlays and camera on the left; statistics and the cursor readout on the right; the
//! bottom dock (ray steps, node inspector, plots), one tab at a time, closable.

use egui::{ComboBox, DragValue, Slider, Ui};
use rayscope_core::accel::bvh::Layout;
use rayscope_core::render::{Colormap, HeatScale, Mode};
use rayscope_core::select::{BuildOptions, Family, Kind, TriangleTest};

use super::overlay::BoxColor;
use super::render::{Rendered, Tracer, TracerChoice};
use super::scene::BUILTIN;
use super::side::Side;
use super::{
    ClickAction, ViewerApp, cell_inspect, inspect, kd_inspect, lessons, overlay, plots, point_inspect, ray_panel,
    tree_browser,
};

/// The bottom dock's tabs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dock {
    /// The inspected ray's steps.
    Ray,
    /// The selected BVH node.
    Node,
    /// Histograms and cost by depth.
    Plots,
    /// The closest-point query's steps.
    Point,
    /// Sweep plots (with the plots).
    Sweep,
    /// The tree browser.
    Tree,
}

/// The bottom dock: the tabs that have something to show, the open one below them, a close
/// button. Opening a ray, a node or the plots opens their tab; closing hides the dock.
pub fn dock(app: &mut ViewerApp, ui: &mut Ui) {
    if app.settings.show_plots && app.dock.is_none() {
        app.dock = Some(Dock::Plots);
    }
    let bvh_node = app.selected.zip(inspect::bvh_of(app.main.built.as_deref()).map(|_| ()));
    let kd_node = app.kd_selected.zip(kd_inspect::kd_of(app.main.built.as_deref()).map(|_| ()));
    let cell_node = app.cell_selected.filter(|_| app.main.built.as_deref().is_some_and(cell_inspect::handles));
    let node = bvh_node.or(kd_node.map(|(n, _)| (n as usize, ()))).or(cell_node.map(|_| (0, ())));
    let tabs: Vec<(Dock, &str)> = [
        app.inspection.as_ref().map(|_| (Dock::Ray, "ray steps")),
        app.point_inspection.as_ref().map(|_| (Dock::Point, "closest point")),
        node.map(|_| (Dock::Node, "node inspector")),
        app.settings.show_plots.then_some((Dock::Plots, "plots")),
        app.settings.show_plots.then_some((Dock::Sweep, "sweeps")),
        app.settings.show_tree.then_some((Dock::Tree, "tree")),
    ]
    .into_iter()
    .flatten()
    .collect();
    let Some(open) = app.dock.filter(|d| tabs.iter().any(|(t, _)| t == d)) else {
        app.dock = None;
        return;
    };
    egui::Panel::bottom("dock").resizable(true).default_size(240.0).show(ui, |ui| {
        ui.horizontal(|ui| {
            for (tab, label) in &tabs {
                if ui.selectable_label(open == *tab, *label).clicked() {
                    app.dock = Some(*tab);
                }
            }
            ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                if ui.button("close").clicked() {
                    match open {
                        Dock::Ray => app.inspection = None,
                        Dock::Node => (app.selected, app.kd_selected, app.cell_selected) = (None, None, None),
                        Dock::Plots | Dock::Sweep => app.settings.show_plots = false,
                        Dock::Tree => app.settings.show_tree = false,
                        Dock::Point => app.point_inspection = None,
                    }
                    app.dock = tabs.iter().map(|t| t.0).find(|t| *t != open);
                }
            });
        });
        ui.separator();
        match open {
            Dock::Ray => {
                if let (Some(insp), Some(built)) = (&mut app.inspection, &app.main.built) {
                    ray_panel::panel(ui, &built.structure, insp);
                }
            }
            Dock::Node => {
                let built = app.main.built.as_deref();
                if let (Some(node), Some(bvh), Some(b)) = (app.selected, inspect::bvh_of(built), built) {
                    inspect::panel(ui, b.serial, bvh, node);
                } else if let (Some(node), Some(kd)) = (app.kd_selected, kd_inspect::kd_of(app.main.built.as_deref())) {
                    kd_inspect::panel(ui, kd, node);
                } else if let (Some(node), Some(b)) = (app.cell_selected, built.filter(|b| cell_inspect::handles(b))) {
                    cell_inspect::panel(ui, b, node);
                }
            }
            Dock::Plots => plots::panel(app, ui),
            Dock::Sweep => plots::sweeps(app, ui),
            Dock::Tree => tree_browser::panel(app, ui),
            Dock::Point => {
                if let Some(insp) = &mut app.point_inspection {
                    point_inspect::panel(ui, insp);
                }
            }
        }
    });
}

const MODES: [(Mode, &str); 6] = [
    (Mode::Shaded, "shaded"),
    (Mode::Normals, "normals"),
    (Mode::Depth, "depth"),
    (Mode::HeatNodes, "heat: nodes"),
    (Mode::HeatPrims, "heat: primitives"),
    (Mode::HeatCost, "heat: weighted cost"),
];

/// The left panel.
pub fn controls(app: &mut ViewerApp, ui: &mut Ui) {
    egui::Panel::left("controls").default_size(270.0).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            lesson_section(app, ui);
            ui.separator();
            scene_section(app, ui);
            ui.separator();
            structure_section(app, ui);
            ui.separator();
            mode_section(app, ui);
            ui.separator();
            overlay_section(app, ui);
        });
    });
}

/// The lessons menu, and the chosen lesson's caption.
fn lesson_section(app: &mut ViewerApp, ui: &mut Ui) {
    let mut chosen = None;
    let current = app.lesson.map(|l| l.0);
    let title = current.map_or("choose a lesson…", |l| l.title);
    ComboBox::from_label("lesson").selected_text(title).width(175.0).truncate().show_ui(ui, |ui| {
        for lesson in lessons::LESSONS {
            let on = current.is_some_and(|c| c.name == lesson.name);
            if ui.selectable_label(on, lesson.title).on_hover_text(lesson.caption).clicked() {
                chosen = Some(lesson);
            }
        }
    });
    if let Some(lesson) = chosen {
        app.start_lesson(lesson);
    }
    if let Some(lesson) = current {
        ui.label(egui::RichText::new(lesson.caption).small());
        if ui.small_button("leave the lesson").clicked() {
            app.lesson = None;
        }
    }
}

fn scene_section(app: &mut ViewerApp, ui: &mut Ui) {
    ui.heading("Scene");
    let mut chosen = None;
    ComboBox::from_label("scene").selected_text(short_name(&app.scene_name)).truncate().show_ui(ui, |ui| {
        for name in BUILTIN {
            if ui.selectable_label(app.scene_name == name, name).clicked() {
                chosen = Some(name.to_string());
            }
        }
    });
    ui.horizontal(|ui| {
        let label = ui.label("file");
        let edit = egui::TextEdit::singleline(&mut app.path_input).hint_text("path to .glb/.gltf/.ply/.obj");
        ui.add(edit.desired_width(150.0)).labelled_by(label.id);
        if ui.button("Open").clicked() && !app.path_input.trim().is_empty() {
            chosen = Some(app.path_input.trim().to_string());
        }
    });
    if ui.button("Browse…").clicked() {
        // The desktop's file dialog (XDG portal); where there is none, say so in the window.
        let picked = rfd::FileDialog::new().add_filter("meshes", &["glb", "gltf", "ply", "obj"]).pick_file();
        match picked {
            Some(path) => chosen = Some(path.to_string_lossy().into_owned()),
            None => {
                app.load_error =
                    Some("no file chosen (or no file dialog on this desktop: type a path or drop a file)".into())
            }
        }
    }
    ui.small("or drop a file on the window");
    if let Some(name) = chosen {
        app.open(&name);
    }
    if let Some(loading) = &app.loading {
        ui.horizontal(|ui| {
            ui.spinner();
            ui.add(egui::Label::new(format!("loading {}…", short_name(&loading.name))).truncate());
        });
    }
    if let Some(e) = &app.load_error {
        ui.colored_label(egui::Color32::LIGHT_RED, e);
    }
    ui.add(egui::Label::new(app.scene.summary()).truncate()).on_hover_text(&app.scene.mesh.name);
    ui.horizontal(|ui| {
        if ui.button("Frame model").clicked() {
            app.camera.frame(&app.scene.bounds);
        }
        if ui.button("Standard view").clicked() {
            app.camera = super::OrbitCamera::standard(&app.scene.bounds);
        }
    });
    ui.small("drag: orbit · right/middle drag: pan · wheel: zoom · WASD/QE: fly");
}

fn layout_label(layout: Layout) -> &'static str {
    match layout {
        Layout::Bvh2 => "binary",
        Layout::Bvh4 => "four-wide",
        Layout::Bvh8 => "eight-wide",
    }
}

fn structure_section(app: &mut ViewerApp, ui: &mut Ui) {
    ui.heading("Structure");
    let s = &mut app.settings;
    ComboBox::from_label("structure")
        .selected_text(s.accel.name())
        .show_ui(ui, |ui| {
            for kind in Kind::STRUCTURES {
                ui.selectable_value(&mut s.accel, kind, kind.name()).on_hover_text(describe(kind));
            }
        })
        .response
        .on_hover_text(describe(s.accel));
    let o = &mut s.options;
    if s.accel.is_bvh() {
        if s.accel == Kind::BvhSah {
            ui.add(Slider::new(&mut o.bvh.bins, 2..=rayscope_core::accel::bvh::MAX_BINS).text("buckets B"))
                .on_hover_text(
                    "candidate planes per axis: B - 1 bucket boundaries; more buckets, closer to the full sweep",
                );
            ui.checkbox(&mut o.bvh.all_axes, "bin all three axes").on_hover_text(
                "off: only the axis of largest centre extent is tried (faster build, slightly worse tree)",
            );
        }
        ui.add(Slider::new(&mut o.bvh.max_leaf_size, 1..=32).text("max leaf size"))
            .on_hover_text("larger nodes are split even where the SAH says a leaf is cheaper");
        ui.horizontal(|ui| {
            let l = ui.label("C_trav");
            ui.add(DragValue::new(&mut o.bvh.c_trav).range(0.0..=10.0).speed(0.05))
                .labelled_by(l.id)
                .on_hover_text("SAH cost of visiting a node: higher makes shallower trees with bigger leaves");
            let l = ui.label("C_isect");
            ui.add(DragValue::new(&mut o.bvh.c_isect).range(0.05..=10.0).speed(0.05))
                .labelled_by(l.id)
                .on_hover_text("SAH cost of one triangle test: higher splits further");
        });
        let before = o.layout;
        ComboBox::from_label("layout (CPU traversal)")
            .selected_text(layout_label(o.layout))
            .show_ui(ui, |ui| {
                for layout in Layout::ALL {
                    ui.selectable_value(&mut o.layout, layout, layout_label(layout));
                }
            })
            .response
            .on_hover_text(
                "the same tree collapsed to four or eight children per node, all tested with one SIMD slab test; \
                 watertight leaves four triangles per test",
            );
        // A C_trav left at the old layout's default follows the new layout's default.
        if o.layout != before && o.bvh.c_trav == BuildOptions::default_c_trav(before) {
            o.bvh.c_trav = BuildOptions::default_c_trav(o.layout);
        }
    } else if s.accel.family() == Family::KdTree {
        ui.horizontal(|ui| {
            let l = ui.label("K_T");
            ui.add(DragValue::new(&mut o.kd.c_trav).range(0.0..=10.0).speed(0.05))
                .labelled_by(l.id)
                .on_hover_text("SAH cost of a traversal step: higher stops splitting sooner");
            let l = ui.label("K_I");
            ui.add(DragValue::new(&mut o.kd.c_isect).range(0.05..=10.0).speed(0.05))
                .labelled_by(l.id)
                .on_hover_text("SAH cost of a triangle test: higher splits deeper");
        });
        max_depth(ui, &mut o.kd.max_depth, 20, rayscope_core::accel::kdtree::MAX_DEPTH);
    } else if s.accel == Kind::Grid {
        let mut explicit = o.grid.resolution.is_some();
        ui.checkbox(&mut explicit, "explicit resolution").on_hover_text("cells per axis instead of λ");
        if explicit {
            let mut r = o.grid.resolution.unwrap_or([16, 16, 16]);
            ui.horizontal(|ui| {
                for (v, axis) in r.iter_mut().zip(["x", "y", "z"]) {
                    let l = ui.label(axis);
                    ui.add(DragValue::new(v).range(1..=512)).labelled_by(l.id);
                }
            });
            o.grid.resolution = Some(r);
        } else {
            o.grid.resolution = None;
            ui.add(Slider::new(&mut o.grid.density, 0.1..=16.0).logarithmic(true).text("λ (cells per triangle)"))
                .on_hover_text(
                    "about λ·N cells shaped to the box: more cells, fewer triangles per cell but longer walks",
                );
        }
    } else if s.accel == Kind::Octree {
        ui.add(Slider::new(&mut o.octree.leaf_size, 1..=64).text("leaf size"))
            .on_hover_text("a cell with more triangles than this is cut in eight (until the depth limit)");
        max_depth(ui, &mut o.octree.max_depth, 8, rayscope_core::accel::octree::MAX_DEPTH);
    }
    ComboBox::from_label("triangle test")
        .selected_text(o.triangle_test.label())
        .show_ui(ui, |ui| {
            for test in TriangleTest::ALL {
                ui.selectable_value(&mut o.triangle_test, test, test.label());
            }
        })
        .response
        .on_hover_text(
            "watertight: no ray slips between two triangles that share an edge; Möller–Trumbore rounds \
             each triangle on its own, so a ray exactly through a shared edge can miss both (CPU and GPU)",
        );
    ui.separator();
    ui.checkbox(&mut s.compare, "compare side by side with");
    if s.compare {
        ComboBox::from_label("compared").selected_text(s.compare_accel.name()).show_ui(ui, |ui| {
            for kind in Kind::STRUCTURES {
                ui.selectable_value(&mut s.compare_accel, kind, kind.name());
            }
        });
        ui.small("same camera, same parameters; heatmaps share one scale");
        if s.accel.family() != s.compare_accel.family() {
            ui.small(
                "their SAH costs are not comparable: each family has its own cost model and constants \
                 (BVH C_trav/C_isect, k-d K_T/K_I with the empty bonus; none for grid and octree); \
                 compare the measured cost per pixel instead",
            );
        }
    }
    for side in [&app.main, &app.other] {
        if let Some(job) = side.building() {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label(format!("building {} … {:.1} s", job.name, job.started.elapsed().as_secs_f32()));
            });
        }
        if let Some((e, _)) = &side.build_error {
            ui.colored_label(egui::Color32::LIGHT_RED, e);
        }
    }
}

/// The depth colours of the overlay, root to deepest level.
/// A turbo colour bar between two words, with a hover text saying what it measures.
fn metric_legend(ui: &mut Ui, low: &str, high: &str, what: &str) {
    ui.horizontal(|ui| {
        ui.small(low);
        let (rect, response) = ui.allocate_exact_size(egui::vec2(90.0, 10.0), egui::Sense::hover());
        let steps = 24;
        for k in 0..steps {
            let x0 = rect.left() + rect.width() * k as f32 / steps as f32;
            let x1 = rect.left() + rect.width() * (k + 1) as f32 / steps as f32;
            let r = egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1, rect.bottom()));
            ui.painter().rect_filled(r, 0.0, overlay::depth_color(k, steps - 1));
        }
        response.on_hover_text(what);
        ui.small(high);
    });
    ui.small(what);
}

fn depth_legend(ui: &mut Ui, max: u32) {
    ui.horizontal(|ui| {
        ui.small("depth 0");
        let (rect, _) = ui.allocate_exact_size(egui::vec2(120.0, 10.0), egui::Sense::hover());
        let steps = 24;
        for k in 0..steps {
            let x0 = rect.left() + rect.width() * k as f32 / steps as f32;
            let x1 = rect.left() + rect.width() * (k + 1) as f32 / steps as f32;
            let d = (k as f32 / (steps - 1) as f32 * max as f32).round() as u32;
            let r = egui::Rect::from_min_max(egui::pos2(x0, rect.top()), egui::pos2(x1, rect.bottom()));
            ui.painter().rect_filled(r, 0.0, overlay::depth_color(d, max));
        }
        ui.small(format!("{max}"));
    });
}

/// One line on what the structure is and does.
fn describe(kind: Kind) -> &'static str {
    match kind {
        Kind::BvhSah => "BVH, binned SAH: split at the cheapest of B - 1 planes per axis by the surface area heuristic",
        Kind::BvhSweep => "BVH, full-sweep SAH: every split between sorted centres priced (slowest build, best tree)",
        Kind::BvhMedian => "BVH, object median: equal halves along the longest axis (ignores where rays go)",
        Kind::BvhMidpoint => "BVH, spatial median: split at the middle of the centres' extent",
        Kind::KdSah => "k-d tree, SAH: space cut by planes at primitive boundaries, empty space cut off cheaply",
        Kind::KdMedian => "k-d tree, median: space cut in the middle of the longest axis",
        Kind::Grid => "uniform grid: equal cells walked by the 3D DDA; a triangle is listed in every cell it crosses",
        Kind::Octree => "octree: a cell with too many triangles is cut in eight equal children",
        Kind::Brute => "brute force: every triangle tested, no structure",
    }
}

/// A depth limit that is either the builder's automatic one (`None`) or a slider up to
/// `limit`, starting at `default` when first chosen.
fn max_depth(ui: &mut Ui, depth: &mut Option<usize>, default: usize, limit: usize) {
    let mut auto = depth.is_none();
    ui.checkbox(&mut auto, "depth 8 + 1.3·log2 N");
    if auto {
        *depth = None;
    } else {
        let mut d = depth.unwrap_or(default);
        ui.add(Slider::new(&mut d, 0..=limit).text("max depth"));
        *depth = Some(d);
    }
}

fn mode_section(app: &mut ViewerApp, ui: &mut Ui) {
    ui.heading("Image");
    let s = &mut app.settings;
    let label = MODES.iter().find(|(m, _)| *m == s.mode).map_or("?", |(_, l)| l);
    ComboBox::from_label("mode").selected_text(label).show_ui(ui, |ui| {
        for (m, l) in MODES {
            ui.selectable_value(&mut s.mode, m, l);
        }
    });
    if s.mode.is_heatmap() {
        ui.horizontal(|ui| {
            ui.selectable_value(&mut s.heat.colormap, Colormap::Turbo, "turbo");
            ui.selectable_value(&mut s.heat.colormap, Colormap::Viridis, "viridis");
        });
        let mut fixed = matches!(s.heat.scale, HeatScale::Fixed(_));
        ui.checkbox(&mut fixed, "fixed scale");
        s.heat.scale = match (fixed, s.heat.scale) {
            (true, HeatScale::Fixed(mut m)) => {
                ui.add(Slider::new(&mut m, 1.0..=500.0).logarithmic(true).text("top colour"));
                HeatScale::Fixed(m)
            }
            (true, _) => HeatScale::Fixed(50.0),
            (false, HeatScale::Percentile(mut p)) => {
                ui.add(Slider::new(&mut p, 50.0..=100.0).text("percentile"));
                HeatScale::Percentile(p)
            }
            (false, _) => HeatScale::Percentile(99.0),
        };
        if s.mode == Mode::HeatCost {
            ui.horizontal(|ui| {
                let l = ui.label("cost = ");
                ui.add(DragValue::new(&mut s.heat.c_trav).range(0.0..=10.0).speed(0.05)).labelled_by(l.id);
                let l = ui.label("· nodes +");
                ui.add(DragValue::new(&mut s.heat.c_isect).range(0.0..=10.0).speed(0.05)).labelled_by(l.id);
                ui.label("· prims");
            });
        }
    }
    ui.add(Slider::new(&mut s.moving_downscale, 1..=6).text("downscale while moving"));
    ui.horizontal(|ui| {
        ui.label("tracer");
        for (choice, label) in [(TracerChoice::Auto, "auto"), (TracerChoice::Gpu, "GPU"), (TracerChoice::Cpu, "CPU")] {
            ui.selectable_value(&mut s.tracer, choice, label);
        }
    });
    ui.small("auto: the GPU kernels on a real GPU, the CPU structures on a software adapter");
    if ui.checkbox(&mut s.show_plots, "plots: cost and leaf histograms, cost by depth").changed() && s.show_plots {
        app.dock = Some(Dock::Plots);
    }
}

fn overlay_section(app: &mut ViewerApp, ui: &mut Ui) {
    ui.heading("Overlays");
    let s = &mut app.settings;
    ui.label("a click on the image:");
    ui.radio_value(&mut s.click, ClickAction::Ray, "inspects its ray")
        .on_hover_text("record the pixel's ray and step through its traversal");
    ui.radio_value(&mut s.click, ClickAction::Node, "picks a node").on_hover_text(
        "the node the ray enters at the overlay's depth (grid: the cell of its hit): SAH terms and a BVH's \
         bucket plot, an octree node's children, what a leaf or cell lists",
    );
    ui.radio_value(&mut s.click, ClickAction::Point, "finds the closest point")
        .on_hover_text("a query point in front of the surface: step through its closest-point search");
    if s.click == ClickAction::Point {
        ui.add(egui::Slider::new(&mut s.point_offset, 0.0..=0.5).text("query offset"))
            .on_hover_text("how far in front of the clicked surface the point lies, as a fraction of the scene's size");
        ui.checkbox(&mut s.point_slice, "cost over the point's slice").on_hover_text(
            "the closest-point query's cost at every point of the plane through it facing you: \
             expensive far from the mesh and between surfaces",
        );
    }
    if s.click != ClickAction::Node {
        (app.selected, app.kd_selected, app.cell_selected) = (None, None, None);
    }
    if s.click != ClickAction::Ray {
        app.inspection = None;
    }
    if s.accel != Kind::Grid && ui.checkbox(&mut s.show_tree, "tree browser").changed() && s.show_tree {
        app.dock = Some(Dock::Tree);
    }
    let s = &mut app.settings;
    let what = match s.accel.family() {
        Family::Bvh => "BVH node boxes by depth",
        Family::KdTree => "k-d split planes by depth",
        Family::Octree => "octree cells by depth",
        Family::Grid | Family::Brute => "grid cells holding triangles",
    };
    ui.checkbox(&mut s.show_boxes, what)
        .on_hover_text("outlines of the structure's nodes, coloured by depth (turbo: root blue, deepest red)");
    if s.show_boxes {
        if s.accel.is_bvh() {
            ComboBox::from_label("colour by").selected_text(s.box_color.label()).show_ui(ui, |ui| {
                for c in [BoxColor::Depth, BoxColor::SahShare, BoxColor::Overlap] {
                    ui.selectable_value(&mut s.box_color, c, c.label());
                }
            });
        }
        match s.box_color {
            BoxColor::SahShare if s.accel.is_bvh() => metric_legend(
                ui,
                "least",
                "costliest of its depth",
                "each box's subtree: its share of the tree's SAH cost, against the costliest subtree of the same depth",
            ),
            BoxColor::Overlap if s.accel.is_bvh() => metric_legend(
                ui,
                "0: children apart",
                "1: overlap fills it",
                "each box: the area where its two children's boxes overlap over its own area (rays there visit both)",
            ),
            _ => depth_legend(ui, app.main.built.as_ref().map_or(0, |b| b.levels.len().saturating_sub(1) as u32)),
        }
        // The range of the tree on screen; while a new one builds, the slider keeps its value.
        let levels = app.main.built.as_ref().map_or(0, |b| b.levels.len() as u32);
        if levels > 1 {
            let top = (levels - 1).max(s.box_depth).max(1);
            ui.add(Slider::new(&mut s.box_depth, 0..=top).text("depth"));
            ui.checkbox(&mut s.boxes_up_to, "all levels up to it");
        }
        if let Some(b) = &app.main.built {
            let d = if b.levels.len() == 1 { 0 } else { s.box_depth as usize };
            let up = s.boxes_up_to;
            let total: usize =
                b.levels.iter().enumerate().filter(|(k, _)| *k == d || (up && *k < d)).map(|(_, l)| l.len()).sum();
            if total > overlay::MAX_OUTLINES {
                ui.small(format!("drawing the first {} of {total} outlines", overlay::MAX_OUTLINES));
            }
        }
    }
}

/// The right panel: structure statistics, the last frame, the pixel under the cursor. In
/// compare mode the two structures' figures stand side by side.
pub fn stats(app: &mut ViewerApp, ui: &mut Ui) {
    // Its own panel id in compare mode: the two-column width is not kept after leaving it.
    let id = if app.applied.compare { "stats-compare" } else { "stats" };
    // Two columns get a fixed width: grown to their content, the panel's width (and with it the
    // image's size and the figures in it) depended on the frames drawn before.
    let panel = egui::Panel::right(id);
    let panel = if app.applied.compare { panel.exact_size(330.0) } else { panel.default_size(250.0) };
    panel.show(ui, |ui| {
        ui.heading("Statistics");
        let sides: Vec<&Side> = app.sides();
        let t = |text: String| app.timing(text);
        egui::Grid::new("stats-grid").num_columns(1 + sides.len()).striped(true).show(ui, |ui| {
            let mut row = |k: &str, f: &dyn Fn(&Side) -> Option<String>| {
                ui.label(k);
                for side in &sides {
                    ui.label(f(side).unwrap_or_else(|| "-".into()));
                }
                ui.end_row();
            };
            row("built", &|s| s.built.as_ref().map(|b| format!("{} ({})", b.name, b.stats.layout)));
            row("build", &|s| s.built.as_ref().map(|b| t(format!("{:.2} ms", b.stats.build_ms))));
            row("build + upload", &|s| s.built.as_ref().map(|b| t(format!("{:.1} ms", b.total_ms))));
            row("nodes / cells", &|s| s.built.as_ref().map(|b| b.stats.nodes.to_string()));
            row("leaves", &|s| {
                s.built.as_ref().map(|b| format!("{} ({} empty)", b.stats.leaves, b.stats.empty_leaves))
            });
            row("depth", &|s| {
                s.built
                    .as_ref()
                    .filter(|b| b.name != rayscope_core::select::Kind::Grid)
                    .map(|b| b.stats.depth.to_string())
            });
            row("refs per prim", &|s| {
                s.built
                    .as_ref()
                    .map(|b| format!("{:.2}", b.stats.primitive_references as f64 / b.stats.primitives.max(1) as f64))
            });
            row("SAH cost", &|s| s.built.as_ref().and_then(|b| b.stats.sah_cost).map(|c| format!("{c:.2}")));
            row("memory", &|s| s.built.as_ref().map(|b| format!("{:.1} KiB", b.stats.memory_bytes as f64 / 1024.0)));
            row("nodes / pixel", &|s| s.rendered.as_ref().map(|r| format!("{:.2}", mean(r, |p| p.nodes))));
            row("prims / pixel", &|s| s.rendered.as_ref().map(|r| format!("{:.2}", mean(r, |p| p.prims))));
            row("Mrays/s", &|s| s.rendered.as_ref().map(|r| t(format!("{:.2} ({})", r.mrays_per_s(), r.device))));
        });
        // What a build changed from what was asked (a budget met).
        for note in sides.iter().filter_map(|s| s.built.as_ref()).flat_map(|b| &b.stats.notes) {
            ui.colored_label(egui::Color32::from_rgb(255, 200, 90), note);
        }
        if let Some(r) = &app.main.rendered {
            let ms = app.timing(format!("{:.1} ms", r.ms));
            let (w, h) = (r.frame.camera.width, r.frame.camera.height);
            ui.label(format!("{w}x{h} traced in {ms}: {} rays, primary and shadow", r.rays));
        }
        let tracer = match app.tracer() {
            Tracer::Cpu => format!("tracer: CPU structures, {} threads", rayon::current_num_threads()),
            Tracer::Gpu => "tracer: GPU kernels".to_string(),
        };
        ui.label(tracer);
        ui.small(&app.gpu_note);
        ui.separator();
        ui.heading("Under the cursor");
        // The hover pixel may be from a frame of another size (a new one just arrived).
        let hovered = app
            .hover
            .zip(app.main.rendered.as_ref())
            .filter(|([x, y], r)| *x < r.frame.camera.width && *y < r.frame.camera.height);
        if let Some(([x, y], r)) = hovered {
            let cam = &r.frame.camera;
            let s = r.frame.samples[(y * cam.width + x) as usize];
            ui.label(format!("pixel {x}, {y}"));
            ui.label(format!("nodes {} · prims {}", s.nodes, s.prims));
            let h = &app.settings.heat;
            ui.label(format!("cost {:.1}", h.c_trav * s.nodes as f32 + h.c_isect * s.prims as f32));
            match s.hit {
                Some(hit) => ui.label(format!("triangle {} at t = {:.4}", hit.prim, hit.t)),
                None => ui.label("no hit"),
            };
        } else {
            ui.label("—");
        }
    });
}

/// Mean of a per-pixel count over a frame.
fn mean(r: &Rendered, f: fn(&rayscope_core::render::Sample) -> u32) -> f64 {
    r.frame.samples.iter().map(|s| f(s) as f64).sum::<f64>() / r.frame.samples.len().max(1) as f64
}

/// A scene's name as the panel shows it: a file's name without its folders (the full path is
/// in the hover text), so a long path cannot break the panel's layout.
fn short_name(name: &str) -> String {
    std::path::Path::new(name).file_name().map_or_else(|| name.to_string(), |f| f.to_string_lossy().into_owned())
}
