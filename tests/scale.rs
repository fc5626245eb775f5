//! Answers must not depend on the unit a mesh was modelled in: the bundled meshes and their
//! standard workloads scaled by `2^k`, `k` from -100 to +100, give the hits and closest points
//! of scale 1, scaled by the same `2^k` — bit for bit, on every structure and both triangle
//! tests (see `geometry::UnitFrame`).

use glam::Vec3;
use rayscope_core::accel::{Hit, PointHit};
use rayscope_core::geometry::Ray;
use rayscope_core::mesh::Mesh;
use rayscope_core::select::{self, BuildOptions, Kind, TriangleTest};
use rayscope_core::workload;
use rayscope_tests::{bundled, grazes, nearest_in_f64, scaled};

fn pow2(k: i32) -> f64 {
    2f64.powi(k)
}

/// Rays with origins scaled by `2^k`: the same lines, so `t` scales by `2^k` too.
fn scaled_rays(rays: &[Ray], k: i32) -> Vec<Ray> {
    rays.iter().map(|r| Ray::new((r.origin.as_dvec3() * pow2(k)).as_vec3(), r.direction)).collect()
}

fn scaled_hit(h: Hit, k: i32) -> Hit {
    Hit { t: (h.t as f64 * pow2(k)) as f32, ..h }
}

fn scaled_point_hit(h: PointHit, k: i32) -> PointHit {
    let s = pow2(k);
    PointHit { point: (h.point.as_dvec3() * s).as_vec3(), distance: (h.distance as f64 * s) as f32, prim: h.prim }
}

/// The standard camera's rays (a small image), random rays and the diffuse bounces, as in
/// `docs/workloads.md`, at scale 1.
fn workload_rays(mesh: &Mesh) -> Vec<Ray> {
    let bounds = mesh.vertex_bounds();
    let primary = workload::primary_rays(&bounds, 48, 36);
    let reference = select::build(mesh, Kind::BvhSah, &BuildOptions::default()).unwrap();
    let hits = reference.closest_hits(&primary);
    let diffuse = workload::diffuse_rays(&primary, &hits, &mesh.all_triangles(), &bounds, 3);
    let mut rays = primary;
    rays.extend(workload::random_rays(&bounds, 400, 4));
    rays.extend(diffuse);
    rays
}

fn check(mesh: &Mesh, name: Kind, test: TriangleTest, ks: impl Iterator<Item = i32>) {
    let options = BuildOptions { triangle_test: test, ..BuildOptions::default() };
    let rays = workload_rays(mesh);
    let points = workload::random_points(&mesh.vertex_bounds(), 100, 5);
    let at_one = select::build(mesh, name, &options).unwrap();
    let hits = at_one.closest_hits(&rays);
    let near = at_one.closest_points(&points);
    let hit = hits.iter().filter(|h| h.is_some()).count();
    assert!(hit > 200, "the workload hits the mesh: {hit} of {}", rays.len());
    for k in ks {
        let what = format!("{} {name} {test:?} at 2^{k}", mesh.name);
        let accel = select::build(&scaled(mesh, pow2(k)), name, &options).unwrap();
        let expected: Vec<_> = hits.iter().map(|h| h.map(|h| scaled_hit(h, k))).collect();
        assert_eq!(accel.closest_hits(&scaled_rays(&rays, k)), expected, "{what}: closest hits");
        let any: Vec<bool> = accel.any_hits(&scaled_rays(&rays, k)).iter().map(Option::is_some).collect();
        assert_eq!(any, hits.iter().map(Option::is_some).collect::<Vec<_>>(), "{what}: any hits");
        let scaled_points: Vec<Vec3> = points.iter().map(|p| (p.as_dvec3() * pow2(k)).as_vec3()).collect();
        let expected: Vec<_> = near.iter().map(|h| h.map(|h| scaled_point_hit(h, k))).collect();
        assert_eq!(accel.closest_points(&scaled_points), expected, "{what}: closest points");
    }
}

#[test]
fn every_scale_from_2_to_the_minus_100_to_2_to_the_100_gives_the_same_answers() {
    let bunny = bundled("bunny.ply");
    for test in [TriangleTest::MollerTrumbore, TriangleTest::Watertight] {
        check(&bunny, Kind::BvhSah, test, -100..=100);
    }
    // Every structure (and brute force) on both meshes, every fifth power and the extremes.
    let teapot = bundled("teapot.ply");
    for name in Kind::STRUCTURES.into_iter().chain([Kind::Brute]) {
        for mesh in [&bunny, &teapot] {
            check(mesh, name, TriangleTest::MollerTrumbore, (-100..=100).step_by(5));
        }
    }
}

#[test]
fn a_mesh_near_1e30_or_1e_minus_30_is_hit_where_brute_force_in_f64_says() {
    // Without the frame every ray missed here: e2 · (s × e1) overflows (or underflows) f32.
    for scale in [1e30f64, 1e-30] {
        let big = scaled(&bundled("bunny.ply"), scale);
        let bounds = big.vertex_bounds();
        let rays = workload::primary_rays(&bounds, 32, 24);
        let accel = select::build(&big, Kind::BvhSah, &BuildOptions::default()).unwrap();
        let hits = accel.closest_hits(&rays);
        let all = big.all_triangles();
        let mut hit = 0;
        for (ray, h) in rays.iter().zip(&hits) {
            let exact = nearest_in_f64(&all, ray);
            if h.is_some() != exact.is_some() {
                assert!(all.iter().any(|t| grazes(t, ray)), "{scale:e}: {ray:?} {h:?} vs {exact:?}");
                continue;
            }
            if let (Some(h), Some((t, _))) = (h, exact) {
                assert!(((h.t as f64 - t) / t).abs() < 1e-4, "{scale:e}: t {} vs {t}", h.t);
                hit += 1;
            }
        }
        assert!(hit > 100, "{scale:e}: {hit} hits");
    }
}

#[test]
fn a_point_2e19_away_still_has_a_closest_point() {
    let mesh = bundled("bunny.ply");
    for name in Kind::STRUCTURES.into_iter().chain([Kind::Brute]) {
        let accel = select::build(&mesh, name, &BuildOptions::default()).unwrap();
        for p in [Vec3::new(2e19, 0.0, 0.0), Vec3::new(-1e38, 1.0, 1e38), Vec3::new(0.0, 1e25, 0.0)] {
            let h = accel.closest_point(p).unwrap_or_else(|| panic!("{name}: no closest point to {p}"));
            let exact = h.point.as_dvec3().distance(p.as_dvec3());
            assert!(h.distance.is_finite() && h.prim < mesh.faces.len() as u32, "{name}: {h:?}");
            assert_eq!(h.distance, exact as f32, "{name}: the distance of the point returned");
            // Every point of the mesh is the same f32 distance away at this range.
            let all = mesh.all_triangles();
            let best =
                all.iter().map(|t| t.closest_point(p).as_dvec3().distance(p.as_dvec3())).fold(f64::INFINITY, f64::min);
            assert!((exact - best) / best < 1e-6, "{name}: {exact} vs {best}");
        }
    }
}
