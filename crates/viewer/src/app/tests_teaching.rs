//! The teaching views driven headless: the ray inspector stepped through, its queries
//! switched, and its explanations read (helpers from `tests.rs`).

use egui_kittest::kittest::Queryable;
use rayscope_core::accel::{Cull, Step};

use rayscope_core::accel::bvh::Layout;
use rayscope_core::select::Kind;

use super::ray_inspect::QueryKind;
use super::tests::{CENTRE, click, frames, harness};

#[test]
fn the_ray_inspector_steps_through_the_traversal() {
    let mut h = harness();
    click(&mut h, CENTRE);
    let total = h.state().inspection.as_ref().expect("the click traced a ray").rec.steps.len();
    assert_eq!(h.state().inspection.as_ref().unwrap().shown, total, "a click shows every step");
    assert!(h.query_all_by_label_contains(&format!("of {total} steps")).count() > 0, "the slider says how many");
    // `[` steps back, `]` forward; the current step is explained with its numbers.
    for _ in 0..3 {
        h.key_press(egui::Key::OpenBracket);
        h.run();
    }
    h.key_press(egui::Key::CloseBracket);
    h.run();
    let insp = h.state().inspection.as_ref().unwrap();
    assert_eq!(insp.shown, total - 2);
    h.get_by_label_contains(&format!("step {}: ", total - 2));
    // Stop on the first primitive hit: the slab numbers of the boxes before it, the hit drawn.
    let insp = h.state().inspection.as_ref().unwrap();
    let first_hit = insp.rec.steps.iter().position(|s| matches!(s, Step::Prim { t: Some(_), .. })).unwrap();
    assert!(insp.lines[first_hit].text.contains("the new best"), "{}", insp.lines[first_hit].text);
    assert!(insp.lines.iter().any(|l| l.text.starts_with("slab test") && l.detail.is_some()));
    h.state_mut().inspection.as_mut().unwrap().shown = first_hit + 1;
    frames(&mut h);
    h.get_by_label_contains("best so far: hit at t = ");
    // The triangle test of that step, term by term, with the watertight test's answer.
    h.get_by_label("the triangle test, term by term").click();
    h.run();
    let prim = h.state().inspection.as_ref().unwrap().hit.unwrap().prim;
    h.get_by_label_contains(&format!("Möller–Trumbore on triangle {prim}"));
    h.get_by_label_contains("det = e1 · p = ");
    h.get_by_label_contains("watertight test (Woop et al. 2013): hit at t = ");
    h.snapshot("viewer_ray_step_through");
}

#[test]
fn any_hit_and_the_shadow_ray_stop_early_and_say_how_much_they_saved() {
    let mut h = harness();
    click(&mut h, CENTRE);
    let closest = h.state().inspection.as_ref().unwrap().rec.clone();
    // Pruning is shown apart from plain misses.
    let pruned = closest.steps.iter().filter(|s| matches!(s, Step::Cull { why: Cull::Beyond { .. }, .. })).count();
    let missed = closest.steps.iter().filter(|s| matches!(s, Step::Cull { why: Cull::Missed, .. })).count();
    h.get_by_label_contains(&format!("{missed} missed, {pruned} pruned"));
    h.get_by_label("any hit").click();
    h.run();
    let insp = h.state().inspection.as_ref().unwrap();
    assert_eq!(insp.query, QueryKind::Any);
    assert!(insp.hit.is_some() && insp.rec.steps.len() <= closest.steps.len());
    assert_eq!(insp.closest_steps, closest.steps.len());
    h.get_by_label_contains("saved by stopping at the first hit");
    let shadow = insp.shadow_ray;
    // The bunny's body at the centre faces the light from above.
    let shadow = shadow.expect("the centre pixel traced a shadow ray");
    h.get_by_label("shadow ray").click();
    h.run();
    let insp = h.state().inspection.as_ref().unwrap();
    assert_eq!(insp.query, QueryKind::Shadow);
    assert_eq!(insp.ray.origin, shadow.origin);
    assert!(matches!(insp.rec.steps.last(), Some(Step::Stop(_))));
    h.get_by_label_contains(if insp.hit.is_some() { "the light is blocked" } else { "the light is visible" });
    frames(&mut h);
    h.snapshot("viewer_ray_shadow");
}

#[test]
fn a_click_finds_the_closest_point_step_by_step_for_every_structure() {
    use rayscope_core::accel::Accel;
    use rayscope_core::accel::brute::BruteForce;
    let mut h = harness();
    h.get_by_label("finds the closest point").click();
    h.run();
    for name in ["bvh-sah", "grid", "kd-sah", "octree"] {
        if name != "bvh-sah" {
            h.get_by_label("structure").click();
            h.run_steps(2);
            h.get_by_label(name).click();
            super::tests::settle(&mut h);
        }
        click(&mut h, CENTRE);
        let app = h.state();
        let insp = app.point_inspection.as_ref().expect("the click placed a query point");
        let (tris, ids) = app.scene.mesh.triangles();
        let brute = BruteForce::new(tris, ids).closest_point(insp.point).unwrap();
        let hit = insp.hit.unwrap();
        assert!((hit.distance - brute.distance).abs() <= 1e-5 * brute.distance.max(1.0), "{name}");
        // The best distance only shrinks, and ends on the answer.
        let bests: Vec<f32> = insp.lines.iter().map(|l| l.best).collect();
        assert!(bests.windows(2).all(|w| w[1] <= w[0]), "{name}");
        assert!((bests.last().unwrap() - hit.distance).abs() <= 1e-5 * hit.distance.max(1.0), "{name}");
        assert!(insp.rec.stats.prims_tested < 3674, "{name}: the search skipped most triangles");
        h.get_by_label_contains("pruned by distance");
    }
    // Half way through on the octree: the sphere of the best point so far, cells searched.
    let insp = h.state_mut().point_inspection.as_mut().unwrap();
    insp.shown = insp.lines.len() / 2;
    frames(&mut h);
    h.snapshot("viewer_closest_point_steps");
}

#[test]
fn shift_drag_moves_the_query_point_and_searches_again() {
    use rayscope_core::accel::Accel;
    use rayscope_core::accel::brute::BruteForce;
    let mut h = harness();
    h.get_by_label("finds the closest point").click();
    h.run();
    click(&mut h, CENTRE);
    let (before, eye) = (h.state().point_inspection.as_ref().unwrap().point, h.state().camera.eye());
    let shift = |h: &mut egui_kittest::Harness<'static, super::ViewerApp>, m| {
        h.event(egui::Event::ModifiersChanged(m));
        h.run();
    };
    shift(&mut h, egui::Modifiers::SHIFT);
    h.drag_at(CENTRE);
    h.run();
    let to = CENTRE + egui::vec2(60.0, -40.0);
    for k in 1..=6 {
        h.hover_at(CENTRE + (to - CENTRE) * (k as f32 / 6.0));
        h.run();
    }
    h.drop_at(to);
    h.run();
    shift(&mut h, egui::Modifiers::NONE);
    let app = h.state();
    let insp = app.point_inspection.as_ref().unwrap();
    assert_eq!(app.camera.eye(), eye, "the drag moved the point, not the camera");
    assert!(insp.point.distance(before) > 1e-3, "the point moved: {before} -> {}", insp.point);
    // In the plane facing the camera at the old depth.
    let forward = app.main.rendered.as_ref().unwrap().frame.camera.forward;
    assert!(((insp.point - before).dot(forward)).abs() < 1e-3 * app.scene.scale);
    let (tris, ids) = app.scene.mesh.triangles();
    let brute = BruteForce::new(tris, ids).closest_point(insp.point).unwrap();
    assert!((insp.hit.unwrap().distance - brute.distance).abs() <= 1e-5 * brute.distance.max(1.0));
    h.get_by_label_contains("shift + drag moves it");
}

#[test]
fn the_closest_point_cost_is_drawn_over_the_points_slice_plane() {
    use rayscope_core::accel::QueryStats;
    let mut h = harness();
    h.get_by_label("finds the closest point").click();
    h.run();
    click(&mut h, CENTRE);
    h.get_by_label("cost over the point's slice"); // below the fold here: set it directly
    h.state_mut().settings.point_slice = true;
    h.run();
    h.state_mut().slice.as_mut().expect("the slice started").finish();
    frames(&mut h);
    let app = h.state();
    let slice = app.slice.as_ref().unwrap();
    assert_eq!(slice.cost.len(), (slice.cols * slice.rows) as usize);
    // Every cell's point lies on the plane through the query point facing the camera.
    let cam = app.main.rendered.as_ref().unwrap().frame.camera;
    let depth = (app.point_inspection.as_ref().unwrap().point - cam.eye).dot(cam.forward);
    let points = slice.points(&cam);
    assert!(points.iter().all(|p| ((*p - cam.eye).dot(cam.forward) - depth).abs() < 1e-3 * depth));
    // Costs are the structure's own counts at those points, and they vary over the plane.
    let accel = app.main.built.as_ref().unwrap().structure.accel();
    for i in [0, slice.cost.len() / 2, slice.cost.len() - 1] {
        let mut s = QueryStats::default();
        accel.closest_point_counted(points[i], &mut s);
        assert_eq!(slice.cost[i], (s.nodes_visited + s.cells_walked + s.prims_tested) as f32, "cell {i}");
    }
    let (lo, hi) = slice.cost.iter().fold((f32::MAX, 0.0f32), |(a, b), &c| (a.min(c), b.max(c)));
    assert!(hi > 2.0 * lo, "{lo}..{hi}");
    h.snapshot("viewer_closest_point_slice");
}

#[test]
fn every_lesson_opens_with_its_inspector_and_caption() {
    use super::lessons::{LESSONS, Opens};
    let mut h = harness();
    for lesson in LESSONS {
        h.state_mut().start_lesson(lesson);
        super::tests::settle(&mut h);
        h.run_steps(2);
        frames(&mut h);
        let app = h.state();
        assert_eq!(app.scene_name, lesson.scene, "{}", lesson.name);
        assert_eq!(app.lesson.map(|l| (l.0.name, l.1)), Some((lesson.name, false)), "{}: opened", lesson.name);
        match lesson.opens {
            Opens::Nothing => assert!(app.inspection.is_none() && app.point_inspection.is_none()),
            Opens::Ray(q) => assert_eq!(app.inspection.as_ref().map(|i| i.query), Some(q), "{}", lesson.name),
            Opens::SlabTest => {
                let insp = app.inspection.as_ref().expect("the ray inspector");
                assert!(matches!(insp.rec.steps[insp.shown - 1], Step::Box { .. }));
                assert!(insp.lines[insp.shown - 1].detail.is_some(), "the slab's numbers per axis");
            }
            Opens::HitTest => {
                let insp = app.inspection.as_ref().expect("the ray inspector");
                assert!(matches!(insp.rec.steps[insp.shown - 1], Step::Prim { t: Some(_), .. }));
                h.get_by_label_contains("Möller–Trumbore on triangle");
            }
            Opens::Point => assert!(app.point_inspection.is_some(), "{}", lesson.name),
            Opens::RootNode => assert_eq!(app.selected, Some(0), "{}", lesson.name),
            Opens::Sweep(kind) => assert_eq!(app.sweep.as_ref().map(|s| s.kind), Some(kind), "{}", lesson.name),
        }
        if let Some(s) = h.state_mut().sweep.as_mut() {
            s.finish();
            h.run();
        }
        h.get_by_label_contains(&lesson.caption[..40]);
        h.snapshot(format!("lesson_{}", lesson.name));
    }
}

#[test]
fn every_structure_is_overlaid_by_depth() {
    let mut h = harness();
    for (name, depth, snapshot) in [
        ("kd-sah", 4, "viewer_kd_planes_depth_4"),
        ("octree", 2, "viewer_octree_cells_depth_2"),
        ("grid", 0, "viewer_grid_cells"),
    ] {
        h.get_by_label("structure").click();
        h.run_steps(2);
        h.get_by_label(name).click();
        super::tests::settle(&mut h);
        let what = match name {
            "kd-sah" => "k-d split planes by depth",
            "octree" => "octree cells by depth",
            _ => "grid cells holding triangles",
        };
        if !h.state().settings.show_boxes {
            h.get_by_label(what).click();
        }
        h.state_mut().settings.box_depth = depth;
        h.run();
        frames(&mut h);
        let built = h.state().main.built.as_ref().unwrap();
        assert!(built.levels.len() > depth as usize && !built.levels[depth as usize].is_empty(), "{name}");
        h.snapshot(snapshot);
    }
}

#[test]
fn bvh_boxes_are_coloured_by_sah_share_or_by_overlap_with_a_legend() {
    use super::overlay::BoxColor;
    let mut h = harness();
    h.get_by_label("BVH node boxes by depth").click();
    h.run();
    h.state_mut().settings.box_depth = 4;
    // (The menu sits below the fold of the side panel at this window size: set it directly.)
    for (color, item, legend, snapshot) in [
        (BoxColor::SahShare, "SAH share", "costliest of its depth", "viewer_boxes_sah_share"),
        (BoxColor::Overlap, "children overlap", "1: overlap fills it", "viewer_boxes_overlap"),
    ] {
        h.state_mut().settings.box_color = color;
        h.run();
        h.get_by_label("colour by");
        assert_eq!(color.label(), item);
        h.get_by_label_contains(legend);
        frames(&mut h);
        h.snapshot(snapshot);
    }
    let m = h.state().main.built.as_ref().unwrap().metrics.clone().expect("a BVH has node metrics");
    assert!((m.sah_share[0] - 1.0).abs() < 1e-6 && m.overlap.iter().any(|&o| o > 0.0));
}

#[test]
fn a_sweep_plots_cost_against_grid_density_and_across_structures() {
    let mut h = harness();
    h.get_by_label("plots: cost and leaf histograms, cost by depth").click();
    super::tests::settle(&mut h);
    h.get_by_label("sweeps").click();
    h.run();
    h.get_by_label("grid λ (cells per triangle)").click();
    h.run();
    h.state_mut().sweep.as_mut().expect("the click started a sweep").finish();
    h.run();
    frames(&mut h);
    let points = h.state().sweep.as_ref().unwrap().points.clone();
    assert_eq!(points.len(), 8);
    assert!(points.windows(2).all(|w| w[0].x < w[1].x));
    // Too coarse is dear: the cheapest density is not the coarsest, and the coarsest costs more
    // than the default λ = 2.
    let cheapest = points.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)).unwrap();
    assert!(cheapest.x > 0.125, "{points:?}");
    assert!(points[0].cost > points.iter().find(|p| p.x == 2.0).unwrap().cost, "{points:?}");
    h.get_by_label_contains("grid λ (cells per triangle): 8 of 8 measured");
    h.snapshot("viewer_sweep_grid_density");
    h.get_by_label("every structure").click();
    h.run();
    h.state_mut().sweep.as_mut().unwrap().finish();
    let points = &h.state().sweep.as_ref().unwrap().points;
    assert_eq!(points.len(), Kind::STRUCTURES.len());
    assert!(points.iter().all(|p| p.cost > 0.0));
    assert!(points.iter().filter(|p| p.label.starts_with("bvh")).all(|p| p.sah.is_some()));
}

#[test]
fn a_click_picks_a_kd_node_and_shows_its_sah_terms() {
    use rayscope_core::accel::NodeRef;
    let mut h = harness();
    h.get_by_label("structure").click();
    h.run_steps(2);
    h.get_by_label("kd-sah").click();
    super::tests::settle(&mut h);
    h.get_by_label("picks a node").click();
    h.state_mut().settings.box_depth = 3;
    h.run();
    click(&mut h, CENTRE);
    let node = h.state().kd_selected.expect("the click picked a k-d node");
    let built = h.state().main.built.as_ref().unwrap();
    assert!(built.levels[3].contains(&NodeRef::Kd(node)), "the node at the overlay's depth");
    h.get_by_label_contains(&format!("k-d node {node}"));
    h.get_by_label_contains("λ · (K_T + K_I");
    h.get_by_label_contains("straddle the plane");
    h.snapshot("viewer_kd_node_inspector");
}

#[test]
fn a_click_picks_an_octree_node_or_a_grid_cell_and_says_what_it_lists() {
    use rayscope_core::accel::{NodeKind, NodeRef};
    let mut h = harness();
    apply(&mut h, |s| (s.accel, s.click, s.box_depth) = (Kind::Octree, super::ClickAction::Node, 3));
    click(&mut h, CENTRE);
    let node = h.state().cell_selected.expect("the click picked an octree node");
    let built = h.state().main.built.as_ref().unwrap();
    assert!(built.levels[3].contains(&node), "the node at the overlay's depth: {node}");
    h.get_by_label_contains(&format!("{node} · depth 3"));
    h.get_by_label_contains("children (octants, outlined); references below each:");
    h.snapshot("viewer_octree_node");
    // Deeper than the tree: the deepest node the ray entered, a leaf.
    apply(&mut h, |s| s.box_depth = 40);
    click(&mut h, CENTRE);
    let app = h.state();
    let (node, built) = (app.cell_selected.unwrap(), app.main.built.as_ref().unwrap());
    let inspect = built.structure.inspect();
    let Some(NodeKind::Leaf(n)) = inspect.node_kind(node) else { panic!("{node} is a leaf") };
    // How many of its primitives other leaves list, counted here from the leaves themselves.
    let others = |slot: u32| {
        built.levels.iter().flatten().filter(|&&m| m != node && inspect.leaf_slots(m).contains(&slot)).count()
    };
    let shared = inspect.leaf_slots(node).into_iter().filter(|&s| others(s) > 0).count();
    h.get_by_label_contains(&format!("lists {n} primitives"));
    h.get_by_label_contains(&format!("{shared} of them are listed in other leaves too"));
    // The grid: the cell where the pixel's hit counted lists the hit triangle.
    apply(&mut h, |s| s.accel = Kind::Grid);
    click(&mut h, CENTRE);
    let app = h.state();
    let node = app.cell_selected.expect("the click picked a cell");
    assert!(matches!(node, NodeRef::Cell(_)));
    // (The click nudged the camera: pick again through the frame now on screen.)
    let (r, built) = (app.main.rendered.as_ref().unwrap(), app.main.built.as_ref().unwrap());
    let [x, y] = app.hover.unwrap();
    let hit = r.frame.samples[(y * r.frame.camera.width + x) as usize].hit.expect("the centre hits the bunny").prim;
    let node = super::cell_inspect::pick(built, &r.frame.camera.ray(x, y), 0).unwrap();
    let inspect = built.structure.inspect();
    let ids: Vec<u32> = inspect.leaf_slots(node).iter().map(|&s| inspect.slot_shape(s).unwrap().1).collect();
    assert!(ids.contains(&hit), "{node} lists triangle {hit}: {ids:?}");
    h.get_by_label_contains("of them are listed in other cells too");
    h.snapshot("viewer_grid_cell");
    // The octree in the tree browser.
    apply(&mut h, |s| (s.accel, s.show_tree) = (Kind::Octree, true));
    h.state_mut().dock = Some(super::panels::Dock::Tree);
    frames(&mut h);
    h.get_by_label_contains("octree node 0 · 8 octants");
}

#[test]
fn the_tree_browser_lists_nodes_and_selects_and_frames_them() {
    let mut h = harness();
    h.get_by_label("tree browser").click();
    h.run();
    frames(&mut h);
    let share = |app: &super::ViewerApp| app.main.built.as_ref().unwrap().stats.sah_cost.unwrap();
    assert!(share(h.state()) > 0.0);
    h.get_by_label_contains("node 0 · inner · 3674 prims");
    h.get_by_label_contains("node 1 · ");
    h.snapshot("viewer_tree_browser");
    let target = h.state().camera.target;
    // The second row's "frame" points the camera at node 1.
    h.query_all_by_label("frame").nth(1).expect("a frame button per row").click();
    h.run();
    assert_ne!(h.state().camera.target, target, "framed on node 1");
    h.query_all_by_label("select").next().unwrap().click();
    h.run();
    assert_eq!(h.state().selected, Some(0));
    assert_eq!(h.state().dock, Some(super::panels::Dock::Node));
}

#[test]
fn the_sphere_scene_is_traced_by_every_structure_and_its_tests_explained() {
    use rayscope_core::accel::Accel;
    use rayscope_core::accel::brute::BruteForce;
    use rayscope_core::shape::Shape;
    let mut h = harness();
    h.get_by_label("scene").click();
    h.run_steps(2);
    h.get_by_label(super::scene::SPHERES).click();
    h.run_steps(4);
    h.state_mut().finish_load();
    super::tests::settle(&mut h);
    let shapes = h.state().scene.shapes().expect("a scene of shapes").to_vec();
    h.get_by_label_contains("24 spheres, 2 rectangles, 12 triangles");
    let ids: Vec<u32> = (0..shapes.len() as u32).collect();
    let brute = BruteForce::new(shapes.clone(), ids);
    // Every structure (every BVH layout too) gives brute force's answer, shown by kind: on the
    // big sphere (primitive 2) and the floor (0).
    click(&mut h, CENTRE); // opens the ray dock, which moves the image
    for name in Kind::STRUCTURES {
        for layout in Layout::ALL {
            if layout != Layout::Bvh2 && !name.is_bvh() {
                continue;
            }
            apply(&mut h, |s| (s.accel, s.options.layout) = (name, layout));
            let built = h.state().main.built.as_ref().unwrap();
            let expected = if name.is_bvh() { layout.name() } else { built.stats.layout.as_str() };
            assert_eq!((built.name, built.stats.layout.as_str()), (name, expected));
            for target in [2, 0] {
                let at = screen_of(&h, target);
                click(&mut h, at);
                let insp = h.state().inspection.as_ref().unwrap();
                let want = brute.closest_hit(&insp.ray).expect("the ray meets the scene");
                let got = insp.hit.expect("the structure finds it");
                assert_eq!((got.prim, got.t), (want.prim, want.t), "{name} {layout:?}");
                assert_eq!(want.prim, target, "{name}: the click hit what it aimed at");
                assert_eq!(insp.frame_sample.hit.map(|h| h.prim), Some(want.prim), "{name}: the image agrees");
                let kind = shapes[want.prim as usize].kind();
                h.get_by_label_contains(&format!("hit: {kind} {} at t = ", want.prim));
            }
        }
    }
    apply(&mut h, |s| (s.accel, s.options.layout) = (Kind::BvhSah, Layout::Bvh2));
    let at = screen_of(&h, 0);
    click(&mut h, at);
    h.get_by_label_contains("ray–rectangle on primitive 0");
    h.get_by_label_contains("inside the rectangle: hit");
    let at = screen_of(&h, 2);
    click(&mut h, at);
    let insp = h.state().inspection.as_ref().unwrap();
    let Shape::Sphere(s) = shapes[2] else { panic!("primitive 2 is the big sphere") };
    let t = s.intersect(&insp.ray, f32::INFINITY).unwrap().0;
    h.get_by_label_contains("ray–sphere on primitive 2");
    h.get_by_label_contains(&format!("hit at the near root t0 = {t:.4}"));
    h.get_by_label_contains("Δ/4 = a·(r² - dist²) = ");
    h.snapshot("viewer_sphere_test");
    // The node inspector and the tree browser read the BVH over shapes too.
    apply(&mut h, |s| s.click = super::ClickAction::Node);
    h.state_mut().selected = Some(0);
    h.state_mut().dock = Some(super::panels::Dock::Node);
    frames(&mut h);
    h.get_by_label_contains(&format!("node 0 · depth 0 · {} primitives", shapes.len()));
    h.get_by_label_contains("S_A = ");
}

/// Change the settings as the panel would, without the pause for typing, and let the build and
/// its frame finish.
fn apply(h: &mut egui_kittest::Harness<'static, super::ViewerApp>, change: impl Fn(&mut super::Settings)) {
    let app = h.state_mut();
    change(&mut app.settings);
    change(&mut app.applied);
    app.edited.0 = app.settings.clone();
    super::tests::settle(h);
}

/// The screen position of the middle pixel (in scan order) among those whose hit is `prim`
/// in the frame on screen.
fn screen_of(h: &egui_kittest::Harness<'static, super::ViewerApp>, prim: u32) -> egui::Pos2 {
    let app = h.state();
    let (frame, rect) = (&app.main.rendered.as_ref().unwrap().frame, app.image_rect.unwrap());
    let cam = frame.camera;
    let hits: Vec<usize> =
        (0..frame.samples.len()).filter(|&i| frame.samples[i].hit.is_some_and(|h| h.prim == prim)).collect();
    let i = hits[hits.len() / 2] as u32;
    let (x, y) = ((i % cam.width) as f32 + 0.5, (i / cam.width) as f32 + 0.5);
    rect.left_top() + egui::vec2(x / cam.width as f32 * rect.width(), y / cam.height as f32 * rect.height())
}

#[test]
fn the_readme_shows_every_lesson_with_its_snapshot_and_caption() {
    let readme = include_str!("../../../../README.md");
    for lesson in super::lessons::LESSONS {
        let entry = format!("**{}** (`--lesson {}`): {}", lesson.title, lesson.name, squash(lesson.caption));
        assert!(readme.contains(&entry), "README lacks: {entry}");
        let picture = format!("(crates/viewer/tests/snapshots/lesson_{}.png)", lesson.name);
        assert!(readme.contains(&picture), "README lacks {picture}");
    }
}

/// A caption as one line (its source wraps with `\` continuations).
fn squash(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[test]
fn every_character_in_the_sources_strings_has_a_glyph_in_both_fonts() {
    // A glyph no font has is tofu in the window (and a panic under kittest): collect every
    // non-ASCII character on the code lines of core and the viewer, and lay each one out in
    // both families.
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut chars = std::collections::BTreeSet::new();
    for dir in [root.join("src"), root.join("../core/src")] {
        let mut stack = vec![dir];
        while let Some(d) = stack.pop() {
            for entry in std::fs::read_dir(&d).unwrap().flatten() {
                let path = entry.path();
                if path.is_dir() {
                    stack.push(path);
                } else if path.extension().is_some_and(|e| e == "rs") {
                    let text = std::fs::read_to_string(&path).unwrap();
                    let code = text.lines().filter(|l| !l.trim_start().starts_with("//"));
                    chars.extend(
                        code.flat_map(|l| l.split("//").next().unwrap_or("").chars()).filter(|c| !c.is_ascii()),
                    );
                }
            }
        }
    }
    assert!(chars.contains(&'λ'), "the scan found the panels' Greek");
    let mut missing = Vec::new();
    for &c in &chars {
        for mono in [false, true] {
            let laid_out = std::panic::catch_unwind(|| {
                let mut h = egui_kittest::Harness::new_ui(move |ui| {
                    if mono {
                        ui.monospace(c.to_string());
                    } else {
                        ui.label(c.to_string());
                    }
                });
                h.run();
            });
            if laid_out.is_err() {
                missing.push((c, if mono { "monospace" } else { "proportional" }));
            }
        }
    }
    assert!(missing.is_empty(), "no glyph for {missing:?}");
}
