//! Property tests: on random soups, rays and points, every builder's BVH (every layout, both
//! triangle tests, and the GPU's compressed nodes walked on the CPU), both k-d trees, the
//! uniform grid and the octree answer what brute force answers.

use proptest::prelude::*;
use rayscope_core::Primitive;
use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel, CwBvh, Layout};
use rayscope_core::accel::grid::{Grid, GridParams};
use rayscope_core::accel::kdtree::{KdParams, KdSplit, KdTree};
use rayscope_core::accel::octree::{Octree, OctreeParams};
use rayscope_core::accel::{Accel, Cull, NodeRef, QueryStats, Recorder, Step, Stop};
use rayscope_core::geometry::WatertightTriangle;
use rayscope_core::mesh::scenes;
use rayscope_core::workload;
use rayscope_tests::{Test, check_points, check_rays, scale_of};

fn builder() -> impl Strategy<Value = Builder> {
    prop_oneof![
        Just(Builder::BinnedSah),
        Just(Builder::SweepSah),
        Just(Builder::ObjectMedian),
        Just(Builder::SpatialMedian)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn bvh_equals_brute_force(
        n in 0usize..300,
        size in 0.01f32..0.6,
        seed in any::<u64>(),
        builder in builder(),
        bins in 2usize..40,
        max_leaf in 1usize..12,
        c_trav in 0.0f32..4.0,
        density in 0.05f32..8.0,
        res in [1u32..24, 1u32..24, 1u32..24],
        depth in 0usize..12,
    ) {
        let mesh = scenes::soup(n, size, seed);
        let (tris, ids) = mesh.triangles();
        let all = mesh.all_triangles();
        let params = BuildParams { builder, bins, max_leaf_size: max_leaf, c_trav, ..BuildParams::default() };
        let bvh = BvhAccel::build(&tris, &ids, &params);
        prop_assert_eq!(bvh.validate(), Ok(()));
        let brute = BruteForce::new(tris.clone(), ids.clone());
        let bounds = mesh.vertex_bounds();
        let rays = workload::random_rays(&bounds, 200, seed ^ 1);
        prop_assert_eq!(check_rays(&brute, &bvh, &all, &rays, Test::Mt), Ok(()));
        let points = workload::random_points(&bounds, 60, seed ^ 2);
        prop_assert_eq!(check_points(&brute, &bvh, &all, &points, scale_of(&bounds)), Ok(()));
        for layout in [Layout::Bvh4, Layout::Bvh8] {
            let wide = bvh.clone().with_layout(layout);
            prop_assert_eq!(check_rays(&brute, &wide, &all, &rays, Test::Mt), Ok(()), "{:?}", layout);
            prop_assert_eq!(check_points(&brute, &wide, &all, &points, scale_of(&bounds)), Ok(()), "{:?}", layout);
        }

        // The uniform grid, at the density drawn and at an explicit resolution.
        for params in [GridParams { density, resolution: None }, GridParams { density, resolution: Some(res) }] {
            let grid = Grid::build(&tris, &ids, &params);
            prop_assert_eq!(check_rays(&brute, &grid, &all, &rays, Test::Mt), Ok(()), "grid {:?}", params);
            prop_assert_eq!(check_points(&brute, &grid, &all, &points, scale_of(&bounds)), Ok(()), "grid {:?}", params);
        }

        // Both k-d trees, at the depth drawn and the default.
        for (split, max_depth) in [(KdSplit::Sah, None), (KdSplit::Sah, Some(depth)), (KdSplit::Median, Some(depth))] {
            let kd = KdTree::build(&tris, &ids, &KdParams { split, max_depth, c_trav, ..KdParams::default() });
            prop_assert_eq!(check_rays(&brute, &kd, &all, &rays, Test::Mt), Ok(()), "kd {:?} {:?}", split, max_depth);
            prop_assert_eq!(check_points(&brute, &kd, &all, &points, scale_of(&bounds)), Ok(()), "kd {:?}", split);
        }

        // The octree, at the leaf size and depth drawn.
        let octree = Octree::build(&tris, &ids, &OctreeParams { leaf_size: max_leaf, max_depth: Some(depth) });
        prop_assert_eq!(check_rays(&brute, &octree, &all, &rays, Test::Mt), Ok(()), "octree");
        prop_assert_eq!(check_points(&brute, &octree, &all, &points, scale_of(&bounds)), Ok(()), "octree");

        let wt: Vec<_> = tris.iter().copied().map(WatertightTriangle).collect();
        let bvh_wt = BvhAccel::build(&wt, &ids, &params);
        let brute_wt = BruteForce::new(wt, ids);
        prop_assert_eq!(check_rays(&brute_wt, &bvh_wt, &all, &rays, Test::Watertight), Ok(()));
        // The wide layouts' packed leaves (four triangles per test, rays and points).
        for layout in [Layout::Bvh4, Layout::Bvh8] {
            let wide = bvh_wt.clone().with_layout(layout);
            prop_assert_eq!(check_rays(&brute_wt, &wide, &all, &rays, Test::Watertight), Ok(()), "{:?}", layout);
            prop_assert_eq!(check_points(&brute_wt, &wide, &all, &points, scale_of(&bounds)), Ok(()), "{:?}", layout);
        }
        // The GPU's compressed eight-wide nodes, walked on the CPU: the same nearest t as the
        // binary tree (itself equal to brute force above), and a hit for any hit exactly then.
        let prim_bounds: Vec<_> = bvh_wt.primitives().iter().map(Primitive::bounds).collect();
        let cw = CwBvh::new(bvh_wt.bvh(), &prim_bounds).unwrap();
        for ray in &rays {
            let want = bvh_wt.closest_hit(ray).map(|h| h.t);
            prop_assert_eq!(bvh_wt.trace_cwbvh(&cw, ray, false).0.map(|h| h.t), want, "cwbvh {:?}", ray);
            prop_assert_eq!(bvh_wt.trace_cwbvh(&cw, ray, true).0.is_some(), want.is_some(), "cwbvh any {:?}", ray);
        }
    }
}

/// The recording counter sees the same query as the plain one, for every structure and layout
/// and all three queries: same answer, same counts, one step per count, and steps that tell a
/// consistent story (one stop, at the end; culled nodes never entered; pruned nodes entered
/// beyond the best hit; the last improving primitive hit is the answer).
#[test]
fn recorded_queries_match_counted_ones_for_every_structure_and_layout() {
    use rayscope_core::select::{BuildOptions, Kind, build};
    let scenes = [scenes::soup(400, 0.3, 11), scenes::all_centroids_equal(60, 3), scenes::flat_grid(6)];
    for mesh in &scenes {
        let bounds = mesh.vertex_bounds();
        let rays = workload::random_rays(&bounds, 200, 12);
        let points = workload::random_points(&bounds, 60, 13);
        let mut names: Vec<(Kind, Layout)> = Kind::STRUCTURES.iter().map(|&n| (n, Layout::Bvh2)).collect();
        names.extend([
            (Kind::BvhSah, Layout::Bvh4),
            (Kind::BvhMedian, Layout::Bvh4),
            (Kind::BvhSah, Layout::Bvh8),
            (Kind::BvhMidpoint, Layout::Bvh8),
            (Kind::Brute, Layout::Bvh2),
        ]);
        for (name, layout) in names {
            let accel = build(mesh, name, &BuildOptions { layout, ..BuildOptions::default() }).unwrap();
            let label = format!("{name} {}", layout.name());
            let (mut culls, mut visits) = (0, 0);
            for ray in &rays {
                for any in [false, true] {
                    let mut stats = QueryStats::default();
                    let mut rec = Recorder::default();
                    let (hit, recorded) = if any {
                        (accel.any_hit_counted(ray, &mut stats), accel.any_hit_recorded(ray, &mut rec))
                    } else {
                        (accel.closest_hit_counted(ray, &mut stats), accel.closest_hit_recorded(ray, &mut rec))
                    };
                    assert_eq!(recorded, hit, "{label}");
                    assert_eq!(rec.stats, stats, "{label}");
                    check_steps(&rec, &label);
                    let improving: Vec<f32> = rec
                        .steps
                        .iter()
                        .filter_map(|s| match s {
                            Step::Prim { t, .. } => *t,
                            _ => None,
                        })
                        .collect();
                    assert!(improving.windows(2).all(|w| w[1] <= w[0]), "{label}: hits only improve");
                    if !any {
                        assert_eq!(improving.last().copied(), hit.map(|h| h.t), "{label}");
                    }
                    match rec.steps.last() {
                        Some(Step::Stop(Stop::AnyHit)) => assert!(any && hit.is_some(), "{label}"),
                        Some(Step::Stop(Stop::HitInside { t, exit })) => {
                            assert!(!any && t <= exit && Some(*t) == hit.map(|h| h.t), "{label}")
                        }
                        _ => {}
                    }
                    culls += rec.steps.iter().filter(|s| matches!(s, Step::Cull { .. })).count();
                    visits += stats.nodes_visited + stats.cells_walked;
                }
            }
            for &p in &points {
                let mut stats = QueryStats::default();
                let mut rec = Recorder::default();
                let hit = accel.closest_point_counted(p, &mut stats);
                assert_eq!(accel.closest_point_recorded(p, &mut rec), hit, "{label}");
                assert_eq!(rec.stats, stats, "{label}");
                check_steps(&rec, &label);
            }
            if name != Kind::Brute {
                assert!(visits > 0, "{label}");
            }
            if mesh.triangles().0.len() > 100 && (name.is_bvh() || name == Kind::Octree) {
                assert!(culls > 0, "{label} records culled nodes");
            }
        }
    }
}

/// One step per count, one stop at the end, culled nodes never entered, reasons that hold.
fn check_steps(rec: &Recorder, label: &str) {
    let count = |f: &dyn Fn(&Step) -> bool| rec.steps.iter().filter(|s| f(s)).count() as u32;
    let st = &rec.stats;
    assert_eq!(count(&|s| matches!(s, Step::Box { .. } | Step::BoxDistance { .. })), st.boxes_tested, "{label}");
    let cell = |n: &NodeRef| matches!(n, NodeRef::Cell(_));
    assert_eq!(count(&|s| matches!(s, Step::Visit { node, .. } if !cell(node))), st.nodes_visited, "{label}");
    assert_eq!(
        count(&|s| matches!(s, Step::Cell(_)) || matches!(s, Step::Visit { node, .. } if cell(node))),
        st.cells_walked,
        "{label}"
    );
    assert_eq!(count(&|s| matches!(s, Step::Prim { .. } | Step::PrimDistance { .. })), st.prims_tested, "{label}");
    assert_eq!(count(&|s| matches!(s, Step::Repeat { .. })), st.duplicates_skipped, "{label}");
    assert_eq!(count(&|s| matches!(s, Step::Stop(_))), 1, "{label}: one stop");
    assert!(matches!(rec.steps.last(), Some(Step::Stop(_))), "{label}: the stop comes last");
    let mut visited = std::collections::HashSet::new();
    let mut culled = std::collections::HashSet::new();
    for step in &rec.steps {
        match *step {
            Step::Visit { node, .. } => {
                assert!(!culled.contains(&node), "{label}: {node:?} entered after it was culled");
                visited.insert(node);
            }
            Step::Cull { node, why } => {
                assert!(!visited.contains(&node), "{label}: {node:?} culled after it was entered");
                culled.insert(node);
                match why {
                    Cull::Beyond { enter, best } => assert!(enter > best, "{label}"),
                    Cull::Farther { d2, best } => assert!(d2 >= best, "{label}"),
                    Cull::Missed => {}
                }
            }
            _ => {}
        }
    }
}

/// The explanation of a recording has a line per step, ends on the answer, and on the space
/// partitions shows the hit-in-leaf rule: some hits are found beyond their leaf and deferred.
#[test]
fn explanations_follow_the_recording() {
    use rayscope_core::accel::explain::{Query, explain};
    use rayscope_core::select::{BuildOptions, Kind, Structure};
    let mesh = scenes::soup(300, 0.5, 21);
    let rays = workload::random_rays(&mesh.vertex_bounds(), 300, 22);
    let runs = [
        (Kind::BvhSah, Layout::Bvh2),
        (Kind::BvhSah, Layout::Bvh4),
        (Kind::BvhSah, Layout::Bvh8),
        (Kind::KdSah, Layout::Bvh2),
        (Kind::Grid, Layout::Bvh2),
        (Kind::Octree, Layout::Bvh2),
    ];
    for (name, layout) in runs {
        let s = Structure::build(&mesh, name, &BuildOptions { layout, ..BuildOptions::default() }).unwrap();
        let (mut deferred, mut ordered) = (0, 0);
        for ray in &rays {
            let mut rec = Recorder::default();
            let hit = s.accel().closest_hit_recorded(ray, &mut rec);
            let lines = explain(&rec.steps, s.inspect(), Query::Ray(*ray));
            assert_eq!(lines.len(), rec.steps.len(), "{name}");
            let last = lines.last().unwrap();
            assert_eq!(last.best, hit.map_or(f32::INFINITY, |h| h.t), "{name}");
            assert!(last.text.starts_with("stop"), "{name}: {}", last.text);
            deferred += lines.iter().filter(|l| l.deferred).count();
            ordered += lines.iter().filter(|l| l.text.contains("pushed for later")).count();
            for (step, line) in rec.steps.iter().zip(&lines) {
                if let Step::Visit { node, .. } | Step::Box { node, .. } = step {
                    assert!(s.inspect().node_box(*node).is_some() || line.text.contains("empty"), "{name}: {node}");
                }
            }
        }
        if name != Kind::KdSah && name != Kind::Grid {
            assert!(ordered > 0, "{name}: the near/far order is said");
        }
        if name.is_bvh() {
            assert_eq!(deferred, 0, "{name}: a BVH has no leaf intervals");
        } else {
            assert!(deferred > 0, "{name}: some hit lies beyond its first leaf");
        }
    }
}

/// The lecture's other primitives: spheres, rectangles (ray–plane) and triangles in one scene,
/// through every structure and layout, against brute force (rays, any hits, closest points).
#[test]
fn mixed_spheres_planes_and_triangles_agree_with_brute_force_in_every_structure() {
    use rayscope_core::accel::Accel;
    use rayscope_core::shape::spheres_and_planes;
    let shapes = spheres_and_planes();
    let ids: Vec<u32> = (0..shapes.len() as u32).collect();
    let bounds = rayscope_core::shape::bounds(&shapes);
    let rays = workload::random_rays(&bounds, 3000, 31);
    let points = workload::random_points(&bounds, 400, 32);
    let brute = BruteForce::new(shapes.clone(), ids.clone());
    let mut structures: Vec<(String, Box<dyn Accel>)> = Vec::new();
    for builder in Builder::ALL {
        let bvh = BvhAccel::build(&shapes, &ids, &BuildParams::with_builder(builder));
        structures.push((format!("{builder:?} bvh4"), Box::new(bvh.clone().with_layout(Layout::Bvh4))));
        structures.push((format!("{builder:?} bvh8"), Box::new(bvh.clone().with_layout(Layout::Bvh8))));
        structures.push((format!("{builder:?}"), Box::new(bvh)));
    }
    for split in [KdSplit::Sah, KdSplit::Median] {
        structures.push((
            format!("kd {split:?}"),
            Box::new(KdTree::build(&shapes, &ids, &KdParams { split, ..KdParams::default() })),
        ));
    }
    structures.push(("grid".into(), Box::new(Grid::build(&shapes, &ids, &GridParams::default()))));
    structures.push(("octree".into(), Box::new(Octree::build(&shapes, &ids, &OctreeParams::default()))));
    let kinds = |prim: u32| shapes[prim as usize].kind();
    let mut hit_kinds = std::collections::HashSet::new();
    for (name, s) in &structures {
        for ray in &rays {
            let (want, got) = (brute.closest_hit(ray), s.closest_hit(ray));
            match (want, got) {
                (None, None) => {}
                (Some(w), Some(g)) => {
                    assert!((w.t - g.t).abs() <= 1e-5 * w.t.abs().max(1.0), "{name}: t {} vs {}", w.t, g.t);
                    assert!(w.prim == g.prim || w.t == g.t, "{name}: prim {} vs {} at t {}", w.prim, g.prim, w.t);
                    hit_kinds.insert(kinds(w.prim));
                }
                _ => panic!("{name}: brute {want:?}, structure {got:?}"),
            }
            assert_eq!(s.any_hit(ray).is_some(), want.is_some(), "{name}: any hit");
        }
        for &p in &points {
            let (w, g) = (brute.closest_point(p).unwrap(), s.closest_point(p).unwrap());
            assert!(
                (w.distance - g.distance).abs() <= 1e-5 * w.distance.max(1.0),
                "{name}: {} vs {}",
                w.distance,
                g.distance
            );
        }
    }
    assert_eq!(hit_kinds.len(), 3, "rays hit spheres, rectangles and triangles: {hit_kinds:?}");
}
