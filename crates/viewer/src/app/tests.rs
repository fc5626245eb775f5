//! The viewer driven headless with egui_kittest on the software adapter: open, switch
//! structures and modes, overlays; snapshots compared with the checked-in images in
//! `crates/viewer/tests/snapshots/` (`UPDATE_SNAPSHOTS=1` rewrites them).

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use rayscope_core::render::Mode;

use rayscope_core::select::Kind;

use super::{OrbitCamera, ViewerApp};

pub(super) fn harness() -> Harness<'static, ViewerApp> {
    // The render worker wakes the UI when a frame arrives: a step or two more than a
    // synchronous app needs to settle.
    let builder = Harness::builder().with_size(egui::vec2(1100.0, 740.0)).with_max_steps(32);
    let mut app = ViewerApp::new("bunny", None, super::open_gpu());
    // Without an adapter the viewer falls back to the CPU and says so in its status line, and
    // the picture tests would fail on snapshot differences: say the cause instead.
    assert!(app.gpu.is_some(), "the viewer tests paint through wgpu and need an adapter: {}", app.gpu_note);
    app.hide_timings = true;
    app.finish_build();
    let mut h = builder.wgpu().build_ui_state(|ui, app: &mut ViewerApp| app.show(&mut window(ui)), app);
    frames(&mut h);
    h
}

/// A top-level `Ui` over the whole window, as eframe hands the app (kittest's own `Ui` sits
/// inside an 8-point margin, which would move every panel).
fn window(ui: &egui::Ui) -> egui::Ui {
    let ctx = ui.ctx().clone();
    let rect = ctx.viewport_rect();
    let builder = egui::UiBuilder::new().layer_id(egui::LayerId::background()).max_rect(rect);
    egui::Ui::new(ctx, egui::Id::unique("viewer window"), builder)
}

/// Draw a frame (which asks the render worker for the image), wait until the worker's frame
/// is in, and draw it; again if drawing it asked for another (a panel that grew with the new
/// frame's figures resizes the image area), so that what a test reads or snapshots next is
/// the finished frame of the last request, not whatever the worker had done by then.
pub(super) fn frames(h: &mut Harness<'static, ViewerApp>) {
    h.run();
    for _ in 0..8 {
        let ctx = h.ctx.clone();
        h.state_mut().finish_render(&ctx, std::time::Duration::from_secs(120));
        assert!(h.state().frames_current(), "the worker delivered the frame asked for");
        h.run();
        if h.state().frames_current() {
            return;
        }
    }
    panic!("each frame drawn asked for another");
}

/// The middle of the image area (between the side panels): the bunny's body.
pub(super) const CENTRE: egui::Pos2 = egui::pos2(315.0 + (1100.0 - 315.0 - 250.0) / 2.0, 350.0);

/// A click of the primary button at `pos`, the pointer staying there.
pub(super) fn click(h: &mut Harness<'static, ViewerApp>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.run_steps(1);
    h.drag_at(pos);
    h.run_steps(1);
    let up = egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(up);
    // A press long enough to count as a drag moves the camera a little: wait for its frame.
    frames(h);
}

/// Let a build started by the last interaction finish, then its frame.
pub(super) fn settle(h: &mut Harness<'static, ViewerApp>) {
    h.run_steps(2);
    h.state_mut().finish_build();
    frames(h);
}

#[test]
fn opens_on_the_bunny_traced_by_the_cpu_on_a_software_adapter() {
    let mut h = harness();
    let app = h.state();
    let r = app.main.rendered.as_ref().expect("a frame was traced");
    // lavapipe is a software adapter: auto picks the CPU structures, and builds no upload.
    assert!(app.gpu.as_ref().is_some_and(|g| g.is_software()), "{}", app.gpu_note);
    assert_eq!(r.device, "cpu", "{}", app.gpu_note);
    assert!(app.main.built.as_ref().unwrap().gpu.is_err(), "nothing uploaded for a CPU tracer");
    assert!(r.frame.samples.iter().filter(|s| s.hit.is_some()).count() > 1000, "the bunny is in view");
    assert_eq!(app.main.built.as_ref().map(|b| b.name), Some(Kind::BvhSah));
    h.get_by_label_contains("tracer: CPU structures");
    h.snapshot("viewer_bunny_shaded");
}

#[test]
fn the_gpu_tracer_gives_the_cpu_tracers_picture() {
    let mut h = harness();
    let cpu = h.state().main.rendered.as_ref().unwrap().picture.clone();
    h.get_by_label("GPU").click();
    settle(&mut h);
    let app = h.state();
    let r = app.main.rendered.as_ref().unwrap();
    assert_eq!(r.device, "gpu");
    assert!(app.main.built.as_ref().unwrap().gpu.is_ok(), "uploaded for the GPU tracer");
    assert_eq!((r.picture.width, r.picture.height), (cpu.width, cpu.height));
    let differ = r.picture.pixels.iter().zip(&cpu.pixels).filter(|(a, b)| a != b).count();
    // As tests/render.rs allows: a few grazing rays may round differently on the device.
    assert!(differ * 500 <= cpu.pixels.len(), "{differ} pixels differ between the GPU and CPU tracers");
    h.get_by_label_contains("tracer: GPU kernels");
    h.get_by_label("CPU").click();
    settle(&mut h);
    assert_eq!(h.state().main.rendered.as_ref().unwrap().device, "cpu");
}

#[test]
fn overlays_never_trace_and_shading_options_only_shade() {
    let mut h = harness();
    let counts = |h: &Harness<'static, ViewerApp>| (h.state().worker.traces, h.state().worker.reshades);
    let start = counts(&h);
    // Overlays: node boxes, their depth, click mode, plots.
    h.get_by_label("BVH node boxes by depth").click();
    settle(&mut h);
    h.state_mut().settings.box_depth = 5;
    settle(&mut h);
    h.get_by_label("picks a node").click();
    settle(&mut h);
    h.get_by_label("inspects its ray").click();
    settle(&mut h);
    // (The plots dock is left out: it takes room from the image, which is then traced at its
    // new size.)
    assert_eq!(counts(&h), start, "overlay settings traced or shaded again");
    // Shading only: shaded -> normals -> shaded shade the kept frame (its shadow rays stay).
    let mode = |h: &mut Harness<'static, ViewerApp>, label: &str| {
        h.get_by_label("mode").click();
        h.run_steps(2);
        h.get_by_label(label).click();
        settle(h);
    };
    mode(&mut h, "normals");
    mode(&mut h, "shaded");
    assert_eq!(counts(&h), (start.0, start.1 + 2), "mode changes traced again");
    // A heatmap's legend band takes rows from the image: one trace at the new size; then the
    // colour map, the measure and the scale only shade.
    mode(&mut h, "heat: nodes");
    assert_eq!(counts(&h), (start.0 + 1, start.1 + 2));
    h.get_by_label("viridis").click();
    settle(&mut h);
    mode(&mut h, "heat: primitives");
    h.get_by_label("fixed scale").click();
    settle(&mut h);
    assert_eq!(counts(&h), (start.0 + 1, start.1 + 5), "heat options traced again");
    let r = h.state().main.rendered.as_ref().unwrap();
    let k = r.frame.samples.iter().position(|s| s.prims > 0).unwrap();
    let want = rayscope_core::render::Colormap::Viridis.color(r.frame.samples[k].prims as f32 / 50.0);
    assert_eq!(r.picture.pixels[k], want, "shaded again with the new map, measure and scale");
    // The camera moving traces.
    h.state_mut().camera.orbit(30.0, 0.0);
    frames(&mut h);
    assert_eq!(counts(&h).0, start.0 + 2);
}

#[test]
fn frames_come_from_the_worker_and_stale_ones_are_dropped() {
    let mut h = harness();
    let shown = h.state().images_shown;
    // Stall the worker, as a slow frame would: the UI keeps drawing and taking input.
    let gate = h.state().worker.gate.clone();
    let stall = gate.lock().unwrap();
    let mut generations = Vec::new();
    for _ in 0..3 {
        h.state_mut().camera.orbit(40.0, 0.0);
        h.run();
        generations.push(h.state().requested.as_ref().unwrap().2);
    }
    h.get_by_label("BVH node boxes by depth").click();
    h.run();
    assert!(h.state().settings.show_boxes, "input handled while a frame is traced");
    assert!(!h.state().frames_current(), "the stalled frame is not on screen yet");
    assert_eq!(h.state().images_shown, shown);
    drop(stall);
    frames(&mut h);
    let app = h.state();
    assert_eq!(app.shown, *generations.last().unwrap(), "the newest request is on screen");
    assert_eq!(app.images_shown, shown + 1, "superseded frames were abandoned or dropped, never shown");
    let camera = rayscope_core::render::PixelCamera::new(
        &app.camera.camera(),
        app.main.rendered.as_ref().unwrap().frame.camera.width,
        app.main.rendered.as_ref().unwrap().frame.camera.height,
    );
    assert_eq!(app.main.rendered.as_ref().unwrap().frame.camera, camera, "traced for the final camera");
}

#[test]
fn a_slow_frame_shows_its_rows_as_it_goes() {
    let mut h = harness();
    // A frame slower than the publishing interval (the worker stalled before its first band,
    // as a troublesome scene's frame would take that long) shows its finished rows first.
    let gate = h.state().worker.gate.clone();
    let stall = gate.lock().unwrap();
    h.state_mut().camera.orbit(25.0, 0.0);
    h.run();
    std::thread::sleep(std::time::Duration::from_millis(400));
    drop(stall);
    let ctx = h.ctx.clone();
    let mut updates = Vec::new();
    while !h.state().frames_current() {
        let u = h.state().worker.wait(std::time::Duration::from_secs(120)).expect("the worker answers");
        updates.push((u.complete, u.rows_done()));
        h.state_mut().take_update(&ctx, u);
        if !updates.last().unwrap().0 {
            // Checked before the next UI pass, which may already take the finished frame.
            let (texture, height) = h.state().main.partial.as_ref().expect("the rows done are drawn");
            assert!(texture.size()[1] < *height as usize, "only the rows done");
            h.run();
        }
    }
    let full = h.state().main.rendered.as_ref().unwrap().frame.camera.height;
    assert!(matches!(updates[0], (false, rows) if rows < full), "a partial frame first: {updates:?}");
    assert_eq!(updates.last(), Some(&(true, full)));
    h.run();
    assert!(h.state().main.partial.is_none(), "the finished frame replaces the partial one");
}

#[test]
fn panels_close_and_node_picking_works_on_every_structure() {
    let mut h = harness();
    click(&mut h, CENTRE);
    assert!(h.state().inspection.is_some());
    h.get_by_label("ray steps");
    h.get_by_label("close").click();
    h.run();
    assert!(h.state().inspection.is_none(), "the ray panel closed");
    assert!(h.query_by_label("ray steps").is_none());
    // A new inspection is dropped when the camera moves.
    click(&mut h, CENTRE);
    assert!(h.state().inspection.is_some());
    h.drag_at(CENTRE);
    h.run_steps(1);
    h.hover_at(CENTRE + egui::vec2(40.0, 0.0));
    h.run_steps(1);
    assert!(h.state().inspection.is_none(), "the inspection belongs to the old view");
    let up = egui::Event::PointerButton {
        pos: CENTRE + egui::vec2(40.0, 0.0),
        button: egui::PointerButton::Primary,
        pressed: false,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(up);
    frames(&mut h);
    // Node picking stays on for a grid: it picks cells.
    h.get_by_label("picks a node").click();
    h.run();
    assert_eq!(h.state().settings.click, super::ClickAction::Node);
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("grid").click();
    settle(&mut h);
    assert_eq!(h.state().settings.click, super::ClickAction::Node, "a grid's cells are picked too");
}

#[test]
fn typed_numbers_apply_after_a_pause_not_per_keystroke() {
    let mut h = harness();
    h.get_by_label("file").focus();
    h.run_steps(1);
    h.state_mut().settings.options.bvh.max_leaf_size = 6;
    h.run_steps(1);
    assert_eq!(h.state().applied.options.bvh.max_leaf_size, 8, "not while a field has focus");
    std::thread::sleep(super::EDIT_PAUSE);
    h.run_steps(1);
    assert_eq!(h.state().applied.options.bvh.max_leaf_size, 6, "after the pause");
}

#[test]
fn switching_structure_and_mode_rebuilds_and_rerenders() {
    let mut h = harness();
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("grid").click();
    settle(&mut h);
    assert_eq!(h.state().main.built.as_ref().map(|b| b.name), Some(Kind::Grid));
    h.get_by_label("mode").click();
    h.run_steps(2);
    h.get_by_label("heat: nodes").click();
    settle(&mut h);
    assert_eq!(h.state().settings.mode, Mode::HeatNodes);
    let r = h.state().main.rendered.as_ref().unwrap();
    assert_eq!(r.picture.height, r.frame.camera.height + rayscope_core::render::LEGEND_HEIGHT, "legend band");
    h.snapshot("viewer_grid_heat_nodes");
    // Depth images carry a band too (the distances of the grey ramp); shaded ones do not.
    for (label, mode, band) in [("depth", Mode::Depth, true), ("shaded", Mode::Shaded, false)] {
        h.get_by_label("mode").click();
        h.run_steps(2);
        // The open list's entry (a button; "depth" also names a statistic).
        h.get_by_role_and_label(egui::accesskit::Role::Button, label).click();
        settle(&mut h);
        assert_eq!(h.state().settings.mode, mode);
        let r = h.state().main.rendered.as_ref().unwrap();
        let rows = if band { rayscope_core::render::LEGEND_HEIGHT } else { 0 };
        assert_eq!(r.picture.height, r.frame.camera.height + rows, "{label}");
    }
}

#[test]
fn bvh_node_boxes_are_drawn_by_depth() {
    let mut h = harness();
    h.get_by_label("BVH node boxes by depth").click();
    settle(&mut h);
    assert!(h.state().settings.show_boxes);
    h.snapshot("viewer_bvh_boxes_depth_3");
}

#[test]
fn clicking_the_image_selects_a_node_and_the_keys_walk_the_tree() {
    let mut h = harness();
    // The centre of the image: the bunny's body.
    h.get_by_label("BVH node boxes by depth").click();
    h.run_steps(1);
    h.get_by_label("picks a node").click();
    settle(&mut h);
    click(&mut h, CENTRE);
    let picked = h.state().selected.expect("a node is selected");
    let topo = h.state().main.built.as_ref().unwrap().topology.clone().unwrap();
    assert_eq!(topo.depth[picked], 3, "picked at the overlay's depth");
    h.key_press(egui::Key::ArrowLeft);
    h.run();
    let child = h.state().selected.unwrap();
    assert_eq!(topo.parent[child] as usize, picked);
    h.key_press(egui::Key::ArrowUp);
    h.run();
    assert_eq!(h.state().selected, Some(picked));
    h.get_by_label_contains("C_trav + S_A/S_N");
    h.snapshot("viewer_node_inspector");
}

#[test]
fn compare_mode_shows_sah_and_median_on_one_heat_scale() {
    let mut h = harness();
    h.get_by_label("compare side by side with").click();
    settle(&mut h);
    h.get_by_label("mode").click();
    h.run_steps(2);
    h.get_by_label("heat: nodes").click();
    settle(&mut h);
    let app = h.state();
    let (a, b) = (app.main.rendered.as_ref().unwrap(), app.other.rendered.as_ref().unwrap());
    assert_eq!(app.other.built.as_ref().unwrap().name, Kind::BvhMedian);
    assert_eq!(a.frame.camera, b.frame.camera, "same camera");
    // One scale: the 99th percentile of both frames' node counts together.
    let values: Vec<f32> = a.frame.samples.iter().chain(&b.frame.samples).map(|s| s.nodes as f32).collect();
    let max = rayscope_core::render::shade::heat_max(&values, rayscope_core::render::HeatScale::Percentile(99.0));
    let colormap = app.settings.heat.colormap;
    for r in [a, b] {
        for (i, s) in r.frame.samples.iter().enumerate().step_by(97) {
            assert_eq!(r.picture.pixels[i], colormap.color(s.nodes as f32 / max));
        }
    }
    // The median tree visits more nodes per pixel than the SAH tree.
    let mean = |r: &super::render::Rendered| r.frame.samples.iter().map(|s| s.nodes as f64).sum::<f64>();
    assert!(mean(b) > mean(a));
    h.snapshot("viewer_compare_sah_median");
}

#[test]
fn clicking_a_pixel_inspects_its_ray_for_each_structure() {
    let mut h = harness();
    for (name, snapshot) in [("grid", "viewer_ray_grid_walk"), ("kd-sah", "viewer_ray_kd_splits"), ("bvh-sah", "")] {
        if name != "bvh-sah" {
            h.get_by_label("structure").click();
            h.run_steps(2);
            h.get_by_label(name).click();
            settle(&mut h);
        }
        click(&mut h, CENTRE);
        let app = h.state();
        let insp = app.inspection.as_ref().expect("the click traced a ray");
        let sample = insp.frame_sample;
        assert!(sample.hit.is_some(), "{name}: the centre pixel shows the bunny");
        // The recorded CPU query answers what the GPU frame showed at that pixel, with its counts.
        assert_eq!(insp.hit.map(|h| h.prim), sample.hit.map(|h| h.prim), "{name}");
        assert_eq!(insp.rec.stats.nodes_visited + insp.rec.stats.cells_walked, sample.nodes, "{name}");
        assert_eq!(insp.rec.stats.prims_tested, sample.prims, "{name}");
        assert!(!insp.rec.steps.is_empty());
        if !snapshot.is_empty() {
            // Seen from the side, the walk along the ray is visible (it is drawn in world space).
            let camera = h.state().camera;
            let at = insp.ray.at(insp.hit.unwrap().t).as_dvec3();
            let c = &mut h.state_mut().camera;
            c.target = at;
            c.distance *= 0.35;
            c.orbit(130.0, -30.0);
            frames(&mut h);
            h.snapshot(snapshot);
            h.state_mut().camera = camera;
            frames(&mut h);
        }
    }
}

#[test]
fn plots_panel_shows_the_histograms() {
    let mut h = harness();
    h.get_by_label("plots: cost and leaf histograms, cost by depth").click();
    settle(&mut h);
    assert!(h.state().settings.show_plots);
    h.get_by_label_contains("SAH cost by depth (total 25.24)");
    h.get_by_label("leaves (cells) by primitive count");
    h.snapshot("viewer_plots");
}

/// A file "dropped" on the window, as winit reports one.
#[derive(Debug)]
struct Dropped(std::path::PathBuf);

impl egui::DroppedFile for Dropped {
    fn path(&self) -> &std::path::Path {
        &self.0
    }
    fn bytes(&self) -> Result<Vec<u8>, String> {
        std::fs::read(&self.0).map_err(|e| e.to_string())
    }
}

fn models() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/models")
}

#[test]
fn camera_controls_move_the_view() {
    let mut h = harness();
    let start = h.state().camera;
    // Right-drag pans, the wheel zooms, W flies forward.
    let pos = CENTRE;
    h.hover_at(pos);
    h.run_steps(1);
    let button = |pressed, pos| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Secondary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    h.event(button(true, pos));
    h.run_steps(1);
    let full = h.state().main.rendered.as_ref().unwrap().frame.camera.width;
    h.hover_at(pos + egui::vec2(60.0, 0.0));
    h.run_steps(1);
    // While the camera moves, frames are traced at a third of the resolution.
    let ctx = h.ctx.clone();
    h.state_mut().finish_render(&ctx, std::time::Duration::from_secs(60));
    let moving = h.state().main.rendered.as_ref().unwrap().frame.camera.width;
    assert_eq!(moving, full / 3, "low resolution while moving");
    h.event(button(false, pos + egui::vec2(60.0, 0.0)));
    h.run_steps(2);
    frames(&mut h);
    assert_eq!(h.state().main.rendered.as_ref().unwrap().frame.camera.width, full, "full resolution when still");
    let panned = h.state().camera;
    assert!((panned.target - start.target).length() > 1e-3, "pan moves the target");
    assert_eq!(panned.distance, start.distance);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        modifiers: egui::Modifiers::NONE,
        source: egui::MouseWheelSource::Wheel,
    });
    h.run_steps(5);
    assert!(h.state().camera.distance < start.distance, "the wheel zooms in");
    let before = h.state().camera.target;
    h.key_down(egui::Key::W);
    h.run_steps(3);
    h.key_up(egui::Key::W);
    h.run_steps(1);
    let fwd = h.state().camera.camera().forward;
    assert!((h.state().camera.target - before).dot(fwd) > 0.0, "W flies forward");
    h.get_by_label("Standard view").click();
    h.run();
    assert_eq!(h.state().camera, OrbitCamera::standard(&h.state().scene.bounds));
}

#[test]
fn scenes_open_from_the_menu_a_path_and_a_drop() {
    let mut h = harness();
    h.get_by_label("scene").click();
    h.run_steps(2);
    h.get_by_label("all boxes equal").click();
    settle(&mut h);
    assert_eq!(h.state().scene.mesh.faces.len(), 500);
    let teapot = models().join("teapot.glb");
    h.get_by_label("file").focus();
    h.run_steps(1);
    h.get_by_label("file").type_text(teapot.to_str().unwrap());
    h.run_steps(1);
    assert_eq!(h.state().path_input, teapot.to_str().unwrap());
    h.get_by_label("Open").click();
    settle(&mut h);
    assert_eq!(h.state().scene.mesh.faces.len(), 992);
    h.input_mut().dropped_files.push(std::sync::Arc::new(Dropped(models().join("bunny.ply"))));
    settle(&mut h);
    assert_eq!(h.state().scene.mesh.faces.len(), 3674);
    // A bad file is reported in the window; the scene stays.
    h.input_mut().dropped_files.push(std::sync::Arc::new(Dropped("/nonexistent.ply".into())));
    settle(&mut h);
    assert!(h.state().load_error.as_deref().is_some_and(|e| e.contains("nonexistent")));
    h.get_by_label_contains("nonexistent");
    assert_eq!(h.state().scene.mesh.faces.len(), 3674);
}

#[test]
fn heat_scale_and_structure_parameters_take_effect() {
    let mut h = harness();
    h.get_by_label("mode").click();
    h.run_steps(2);
    h.get_by_label("heat: weighted cost").click();
    h.run_steps(2);
    h.get_by_label("viridis").click();
    h.run_steps(1);
    h.get_by_label("fixed scale").click();
    settle(&mut h);
    let s = &h.state().settings;
    assert_eq!(s.heat.colormap, rayscope_core::render::Colormap::Viridis);
    assert_eq!(s.heat.scale, rayscope_core::render::HeatScale::Fixed(50.0));
    let r = h.state().main.rendered.as_ref().unwrap();
    let v = |s: &rayscope_core::render::Sample| s.nodes as f32 + s.prims as f32;
    let k = r.frame.samples.iter().position(|s| v(s) > 0.0).unwrap();
    assert_eq!(r.picture.pixels[k], rayscope_core::render::Colormap::Viridis.color(v(&r.frame.samples[k]) / 50.0));
    // Octree with an explicit depth, grid with an explicit resolution: rebuilt as asked.
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("octree").click();
    h.run_steps(2);
    h.get_by_label("depth 8 + 1.3·log2 N").click();
    settle(&mut h);
    assert_eq!(h.state().settings.options.octree.max_depth, Some(8));
    assert!(h.state().main.built.as_ref().unwrap().stats.depth <= 8);
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("grid").click();
    h.run_steps(2);
    h.get_by_label("explicit resolution").click();
    settle(&mut h);
    assert_eq!(h.state().main.built.as_ref().unwrap().stats.nodes, 16 * 16 * 16);
    h.snapshot("viewer_grid_16_viridis_fixed");
}

/// The triangle test is a build option like the others: choosing Möller–Trumbore rebuilds the
/// structure with it (and the GPU copy with its kernels), and back.
#[test]
fn the_triangle_test_can_be_switched_and_rebuilds() {
    use rayscope_core::select::TriangleTest;
    let mut h = harness();
    let built = |h: &Harness<'static, ViewerApp>| match &h.state().main.built.as_ref().unwrap().structure {
        super::scene::Held::Mesh(s) => s.test(),
        super::scene::Held::Shapes(_) => panic!("the bunny is a mesh"),
    };
    assert_eq!(built(&h), TriangleTest::Watertight, "the default");
    h.get_by_label("triangle test").click();
    h.run_steps(2);
    h.get_by_label("Möller–Trumbore").click();
    settle(&mut h);
    assert_eq!(h.state().settings.options.triangle_test, TriangleTest::MollerTrumbore);
    assert_eq!(built(&h), TriangleTest::MollerTrumbore);
    if let Ok(gpu) = &h.state().main.built.as_ref().unwrap().gpu {
        assert_eq!(gpu.test(), TriangleTest::MollerTrumbore);
    }
    assert!(h.state().main.rendered.as_ref().unwrap().frame.samples.iter().any(|s| s.hit.is_some()));
}

#[test]
fn long_paths_grid_depth_and_ray_counts_read_plainly() {
    let mut h = harness();
    // A file deep in long folders: the panel names the file, the path is in the hover text.
    let dir =
        std::env::temp_dir().join(format!("rayscope-{}-{}", "a-very-long-folder-name-".repeat(6), std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("teapot.glb");
    std::fs::copy(models().join("teapot.glb"), &file).unwrap();
    h.state_mut().open(file.to_str().unwrap());
    settle(&mut h);
    h.get_by_label_contains("teapot.glb: 992 triangles");
    assert!(h.query_by_label_contains("a-very-long-folder-name").is_none(), "the path is not in the panel");
    // The shaded frame counts its shadow rays with its primary rays.
    let r = h.state().main.rendered.as_ref().unwrap();
    let pixels = r.frame.samples.len();
    let shadow = r.frame.shadow_rays(h.state().scene.surfaces(), h.state().scene.scale).len();
    assert!(shadow > 0);
    assert_eq!(r.rays, pixels + shadow, "primary and shadow rays");
    // The depth slider keeps its value while a new scene's tree builds (there is no tree to
    // take its range from yet).
    h.get_by_label("BVH node boxes by depth").click();
    h.run();
    h.state_mut().settings.box_depth = 9;
    h.state_mut().open("bunny");
    h.state_mut().finish_load();
    assert!(h.state().main.built.is_none());
    h.run_steps(3);
    assert_eq!(h.state().settings.box_depth, 9, "kept while the tree builds");
    settle(&mut h);
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("grid").click();
    settle(&mut h);
    assert!(h.state().main.built.as_ref().is_some_and(|b| b.name == Kind::Grid));
    let _ = std::fs::remove_dir_all(dir);
}
