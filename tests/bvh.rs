//! BVH-specific properties: deterministic parallel builds, refit, the depth guard, statistics,
//! and the SAH ordering of the builders on the bundled bunny.

use glam::Vec3;
use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel, Layout};
use rayscope_core::accel::{Accel, QueryStats};
use rayscope_core::geometry::Triangle;
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::workload;
use rayscope_tests::{Test, bundled, check_rays};

#[test]
fn parallel_build_equals_serial_build() {
    let mesh = scenes::soup(60_000, 0.02, 21);
    let (tris, ids) = mesh.triangles();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(4).build().unwrap();
    for builder in Builder::ALL {
        let serial = BvhAccel::build(&tris, &ids, &BuildParams { builder, parallel: false, ..Default::default() });
        let parallel = pool
            .install(|| BvhAccel::build(&tris, &ids, &BuildParams { builder, parallel: true, ..Default::default() }));
        assert_eq!(serial.bvh().nodes, parallel.bvh().nodes, "{}", builder.label());
        assert_eq!(serial.bvh().prim_order, parallel.bvh().prim_order, "{}", builder.label());
    }
}

#[test]
fn refit_after_motion_matches_brute_force() {
    let mesh = scenes::soup(2000, 0.05, 22);
    let (tris, ids) = mesh.triangles();
    let mut bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
    // Move every vertex along a swirl; same topology.
    let warp = |p: Vec3| Vec3::new(p.x + 0.3 * (4.0 * p.y).sin(), p.y * 1.5, p.z - 0.2 * (3.0 * p.x).cos());
    let moved: Vec<Triangle> = tris.iter().map(|t| Triangle::new(warp(t.v0), warp(t.v1), warp(t.v2))).collect();
    bvh.refit(&moved);
    assert_eq!(bvh.validate(), Ok(()));
    let moved_mesh = Mesh::from_triangles("moved", &moved);
    let brute = BruteForce::new(moved.clone(), ids.clone());
    let rays = workload::random_rays(&moved_mesh.vertex_bounds(), 3000, 23);
    // ids are 0..n here, so the moved list doubles as the all-faces list.
    assert_eq!(check_rays(&brute, &bvh, &moved, &rays, Test::Mt), Ok(()));
}

#[test]
fn depth_guard_keeps_adversarial_trees_traversable() {
    // Triangles at geometrically growing distances: the SAH peels them off one per level.
    let tris: Vec<Triangle> = (0..400)
        .map(|i| {
            let x = 1.08f32.powi(i);
            Triangle::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x, 1.0, 0.0), Vec3::new(x, 0.0, 1.0))
        })
        .collect();
    let ids: Vec<u32> = (0..tris.len() as u32).collect();
    for builder in Builder::ALL {
        let bvh = BvhAccel::build(&tris, &ids, &BuildParams { builder, max_leaf_size: 1, ..Default::default() });
        assert_eq!(bvh.validate(), Ok(()), "{}", builder.label());
        let rays: Vec<_> = (0..400)
            .map(|i| rayscope_core::geometry::Ray::new(Vec3::new(-1.0, 0.1, 0.1 + i as f32 * 1e-3), Vec3::X))
            .collect();
        let brute = BruteForce::new(tris.clone(), ids.clone());
        assert_eq!(check_rays(&brute, &bvh, &tris, &rays, Test::Mt), Ok(()), "{}", builder.label());
    }
}

#[test]
fn statistics_are_consistent() {
    let mesh = bundled("bunny.ply");
    let (tris, ids) = mesh.triangles();
    for builder in Builder::ALL {
        let bvh = BvhAccel::build(&tris, &ids, &BuildParams::with_builder(builder));
        let s = bvh.stats();
        assert_eq!(s.nodes, 2 * s.leaves - 1);
        assert_eq!(s.leaf_size_histogram.iter().sum::<usize>(), s.leaves);
        let refs: usize = s.leaf_size_histogram.iter().enumerate().map(|(k, n)| k * n).sum();
        assert_eq!(refs, tris.len());
        assert!(s.depth >= (s.leaves as f64).log2().ceil() as usize);
        assert!(s.leaf_size_histogram.len() <= 9);
    }
}

#[test]
fn binned_sah_is_within_two_percent_of_the_sweep_and_beats_the_medians_on_the_bunny() {
    let mesh = bundled("bunny.ply");
    let (tris, ids) = mesh.triangles();
    let cost = |b| BvhAccel::build(&tris, &ids, &BuildParams::with_builder(b)).bvh().sah_cost();
    let (binned, sweep, median, midpoint) =
        (cost(Builder::BinnedSah), cost(Builder::SweepSah), cost(Builder::ObjectMedian), cost(Builder::SpatialMedian));
    assert!(binned <= 1.02 * sweep, "binned {binned} vs sweep {sweep}");
    assert!(binned < median && binned < midpoint, "binned {binned}, median {median}, midpoint {midpoint}");
}

#[test]
fn counters_count_and_uncounted_queries_agree() {
    let mesh = bundled("teapot.ply");
    let (tris, ids) = mesh.triangles();
    let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
    let rays = workload::primary_rays(&mesh.vertex_bounds(), 64, 64);
    let plain = bvh.closest_hits(&rays);
    let counted = bvh.closest_hits_counted(&rays);
    let mut total = QueryStats::default();
    for (p, (c, s)) in plain.iter().zip(&counted) {
        assert_eq!(p, c);
        if c.is_some() {
            assert!(s.prims_tested >= 1 && s.nodes_visited >= 1 && s.boxes_tested >= 1);
        }
        total += *s;
    }
    assert!(total.boxes_tested >= total.nodes_visited);
    // Brute force tests every primitive on every ray.
    let brute = BruteForce::new(tris.clone(), ids);
    let mut s = QueryStats::default();
    brute.closest_hit_counted(&rays[0], &mut s);
    assert_eq!(s.prims_tested as usize, tris.len());
}

#[test]
fn wide_layouts_hold_every_leaf_once_and_visit_fewer_nodes() {
    let mesh = bundled("bunny.ply");
    let (tris, ids) = mesh.triangles();
    let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
    let leaves = bvh.stats().leaves;
    let rays = workload::primary_rays(&mesh.vertex_bounds(), 64, 64);
    let nodes = |a: &dyn Accel| a.closest_hits_counted(&rays).iter().map(|(_, s)| s.nodes_visited as u64).sum::<u64>();
    let four = bvh.clone().with_layout(Layout::Bvh4);
    let eight = bvh.clone().with_layout(Layout::Bvh8);
    let (w4, w8) = (four.wide4().unwrap(), eight.wide8().unwrap());
    let leaf_slots = |counts: &mut dyn Iterator<Item = u32>| counts.filter(|&c| c > 0).count();
    assert_eq!(leaf_slots(&mut w4.tree.nodes.iter().flat_map(|n| (0..4).map(|k| n.count(k)))), leaves);
    assert_eq!(leaf_slots(&mut w8.tree.nodes.iter().flat_map(|n| (0..8).map(|k| n.count(k)))), leaves);
    assert!(w4.tree.nodes.len() < bvh.stats().nodes / 2);
    assert!(
        w8.tree.nodes.len() < w4.tree.nodes.len() * 2 / 3,
        "{} eight-wide vs {} four-wide nodes",
        w8.tree.nodes.len(),
        w4.tree.nodes.len()
    );
    assert!(nodes(&four) < nodes(&bvh));
    assert!(nodes(&eight) < nodes(&four));
    assert_eq!((four.stats().layout.as_str(), eight.stats().layout.as_str()), ("bvh4", "bvh8"));
}
