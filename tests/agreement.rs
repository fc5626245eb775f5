//! Property tests: on random soups, rays and points, every builder's BVH (both layouts, both
//! triangle tests), both k-d trees, the uniform grid and the octree answer what brute force answers.

use proptest::prelude::*;
use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel};
use rayscope_core::accel::grid::{Grid, GridParams};
use rayscope_core::accel::kdtree::{KdParams, KdSplit, KdTree};
use rayscope_core::accel::octree::{Octree, OctreeParams};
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
        let wide = bvh.clone().with_wide_layout();
        prop_assert_eq!(check_rays(&brute, &wide, &all, &rays, Test::Mt), Ok(()));
        let points = workload::random_points(&bounds, 60, seed ^ 2);
        prop_assert_eq!(check_points(&brute, &bvh, &all, &points, scale_of(&bounds)), Ok(()));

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
    }
}

/// The recording counter sees the same query as the plain one: same answer, same counts, and
/// one step per node visited, primitive tested and cell walked.
#[test]
fn recorded_queries_match_counted_ones_for_every_structure() {
    use rayscope_core::accel::{QueryStats, Recorder, Step};
    use rayscope_core::select::{ACCEL_NAMES, BuildOptions, build};
    let mesh = scenes::soup(400, 0.3, 11);
    let rays = workload::random_rays(&mesh.vertex_bounds(), 300, 12);
    for name in ACCEL_NAMES {
        let accel = build(&mesh, name, &BuildOptions::default()).unwrap();
        let (mut culls, mut visits) = (0, 0);
        for ray in &rays {
            let mut stats = QueryStats::default();
            let hit = accel.closest_hit_counted(ray, &mut stats);
            let mut rec = Recorder::default();
            assert_eq!(accel.closest_hit_recorded(ray, &mut rec), hit, "{name}");
            assert_eq!(rec.stats, stats, "{name}");
            let count = |f: fn(&Step) -> bool| rec.steps.iter().filter(|s| f(s)).count() as u32;
            assert_eq!(count(|s| matches!(s, Step::Visit(_))), stats.nodes_visited, "{name}");
            assert_eq!(count(|s| matches!(s, Step::Prim(_))), stats.prims_tested, "{name}");
            assert_eq!(count(|s| matches!(s, Step::Cell(_))), stats.cells_walked, "{name}");
            culls += count(|s| matches!(s, Step::Cull(_)));
            visits += stats.nodes_visited + stats.cells_walked;
        }
        assert!(visits > 0, "{name}");
        if name.starts_with("bvh") || *name == "octree" {
            assert!(culls > 0, "{name} records culled nodes");
        }
    }
}
