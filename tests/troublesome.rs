//! The cases that break structures: coincident centroids, identical boxes, flat and tiny and
//! huge meshes, one triangle, none, clusters; rays along axes with signed zeros and rays that
//! start inside boxes, on faces and at vertices.

#[path = "scale.rs"]
mod scale;

use glam::Vec3;
use rayscope_core::accel::Accel;
use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel, Layout};
use rayscope_core::accel::grid::{Grid, GridParams};
use rayscope_core::accel::kdtree::{KdParams, KdSplit, KdTree};
use rayscope_core::accel::octree::{Octree, OctreeParams};
use rayscope_core::geometry::{Aabb, Ray, Triangle};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::workload;
use rayscope_tests::{Test, check_points, check_rays, scale_of, troublesome_rays, troublesome_scenes};

fn scenes() -> Vec<Mesh> {
    let mut all = troublesome_scenes();
    all.extend([
        // Raw structures in f32: Möller–Trumbore multiplies three coordinates, so 1e±9 is about
        // as far as they go; `select::build` traces any scale in a unit frame (scale.rs).
        scenes::scaled_soup(300, 1e9, 4),
        scenes::scaled_soup(300, 1e-9, 5),
        scenes::sphere(12, 16, 1.0, 0.05, 6),
    ]);
    all
}

#[test]
fn every_builder_survives_every_troublesome_scene() {
    for mesh in scenes() {
        let (tris, ids) = mesh.triangles();
        let all = mesh.all_triangles();
        let brute = BruteForce::new(tris.clone(), ids.clone());
        let bounds = mesh.vertex_bounds();
        let mut rays = troublesome_rays(&mesh);
        rays.extend(workload::random_rays(&bounds, 300, 9));
        let points = workload::random_points(&bounds, 100, 10);
        for builder in Builder::ALL {
            for max_leaf_size in [1, 8] {
                let params = BuildParams { builder, max_leaf_size, ..BuildParams::default() };
                let binary = BvhAccel::build(&tris, &ids, &params);
                assert_eq!(binary.validate(), Ok(()), "{} {}", mesh.name, builder.label());
                for layout in Layout::ALL {
                    let bvh = binary.clone().with_layout(layout);
                    let what = format!("{} {} max_leaf={max_leaf_size} {}", mesh.name, builder.label(), layout.name());
                    assert_eq!(check_rays(&brute, &bvh, &all, &rays, Test::Mt), Ok(()), "{what}");
                    if !bounds.is_empty() {
                        assert_eq!(check_points(&brute, &bvh, &all, &points, scale_of(&bounds)), Ok(()), "{what}");
                    }
                }
            }
        }
    }
}

#[test]
fn the_spatial_subdivisions_survive_every_troublesome_scene() {
    for mesh in scenes() {
        let (tris, ids) = mesh.triangles();
        let all = mesh.all_triangles();
        let brute = BruteForce::new(tris.clone(), ids.clone());
        let bounds = mesh.vertex_bounds();
        let mut rays = troublesome_rays(&mesh);
        rays.extend(workload::random_rays(&bounds, 300, 9));
        rays.extend(grid_line_rays(&bounds, 8));
        let points = workload::random_points(&bounds, 100, 10);
        // Default density, a single cell, and far too fine.
        let settings = [
            GridParams::default(),
            GridParams { resolution: Some([1, 1, 1]), ..Default::default() },
            GridParams { resolution: Some([8, 8, 8]), ..Default::default() },
            GridParams { density: 64.0, ..Default::default() },
        ];
        let kd_settings = [
            KdParams::default(),
            KdParams { split: KdSplit::Median, ..KdParams::default() },
            KdParams { max_depth: Some(0), ..KdParams::default() },
        ];
        for params in kd_settings {
            let kd = KdTree::build(&tris, &ids, &params);
            let what = format!("{} kd {:?}", mesh.name, params);
            assert_eq!(check_rays(&brute, &kd, &all, &rays, Test::Mt), Ok(()), "{what}");
            if !bounds.is_empty() {
                assert_eq!(check_points(&brute, &kd, &all, &points, scale_of(&bounds)), Ok(()), "{what}");
            }
        }
        for params in [
            OctreeParams::default(),
            OctreeParams { leaf_size: 1, max_depth: Some(16) },
            OctreeParams { leaf_size: 1, max_depth: Some(0) },
        ] {
            let octree = Octree::build(&tris, &ids, &params);
            let what = format!("{} octree {:?}", mesh.name, params);
            assert_eq!(check_rays(&brute, &octree, &all, &rays, Test::Mt), Ok(()), "{what}");
            if !bounds.is_empty() {
                assert_eq!(check_points(&brute, &octree, &all, &points, scale_of(&bounds)), Ok(()), "{what}");
            }
        }
        for params in settings {
            let grid = Grid::build(&tris, &ids, &params);
            let what = format!("{} grid {:?} ({:?})", mesh.name, params, grid.resolution());
            assert_eq!(check_rays(&brute, &grid, &all, &rays, Test::Mt), Ok(()), "{what}");
            if !bounds.is_empty() {
                assert_eq!(check_points(&brute, &grid, &all, &points, scale_of(&bounds)), Ok(()), "{what}");
            }
        }
    }
}

/// Rays exactly along the lines and planes of a `k × k × k` grid over `bounds`, through cell
/// corners, axis-parallel with signed zeros and diagonal.
fn grid_line_rays(bounds: &Aabb, k: u32) -> Vec<Ray> {
    if bounds.is_empty() {
        return Vec::new();
    }
    let mut rays = Vec::new();
    let size = bounds.extent() / k as f32;
    let outside = bounds.min - bounds.extent();
    for i in 0..=k {
        for j in 0..=k {
            let (u, v) = (i as f32, j as f32);
            for (o, d) in [
                (Vec3::new(outside.x, bounds.min.y + u * size.y, bounds.min.z + v * size.z), Vec3::new(1.0, 0.0, -0.0)),
                (Vec3::new(bounds.min.x + u * size.x, outside.y, bounds.min.z + v * size.z), Vec3::new(-0.0, 1.0, 0.0)),
                (Vec3::new(bounds.min.x + u * size.x, bounds.min.y + v * size.y, outside.z), Vec3::new(0.0, -0.0, 1.0)),
            ] {
                rays.push(Ray::new(o, d));
            }
        }
    }
    // Through cell corners diagonally.
    rays.extend((0..=k).map(|i| Ray::new(outside, bounds.min + size * i as f32 - outside)));
    rays
}

#[test]
fn a_triangle_spanning_hundreds_of_cells_and_a_dense_cluster() {
    let mut tris = vec![Triangle::new(Vec3::new(-1.0, -1.0, 0.3), Vec3::new(2.0, -1.0, 0.7), Vec3::new(0.5, 2.0, 0.5))];
    tris.extend(scenes::soup(500, 0.05, 41).all_triangles());
    let mesh = Mesh::from_triangles("spanning", &tris);
    let (tris, ids) = mesh.triangles();
    let grid = Grid::build(&tris, &ids, &GridParams { resolution: Some([40, 40, 40]), ..Default::default() });
    let cells_with_big = (0..grid.cell_count()).filter(|&i| {
        let r = grid.resolution();
        let c = glam::UVec3::new(i as u32 % r.x, (i as u32 / r.x) % r.y, i as u32 / (r.x * r.y));
        grid.cell_primitives(c).contains(&0)
    });
    assert!(cells_with_big.count() > 300, "the big triangle is listed only where it crosses");
    let brute = BruteForce::new(tris.clone(), ids.clone());
    let rays = workload::random_rays(&mesh.vertex_bounds(), 2000, 42);
    assert_eq!(check_rays(&brute, &grid, &mesh.all_triangles(), &rays, Test::Mt), Ok(()));
    let cluster = scenes::dense_cluster(5000, 43);
    let (tris, ids) = cluster.triangles();
    let grid = Grid::build(&tris, &ids, &GridParams::default());
    let octree = Octree::build(&tris, &ids, &OctreeParams::default());
    let kd = KdTree::build(&tris, &ids, &KdParams::default());
    let brute = BruteForce::new(tris.clone(), ids.clone());
    let rays = workload::random_rays(&cluster.vertex_bounds(), 2000, 44);
    let all = cluster.all_triangles();
    assert_eq!(check_rays(&brute, &grid, &all, &rays, Test::Mt), Ok(()));
    assert_eq!(check_rays(&brute, &octree, &all, &rays, Test::Mt), Ok(()));
    assert_eq!(check_rays(&brute, &kd, &all, &rays, Test::Mt), Ok(()));
    // The adaptive structures go deep where the cluster is.
    assert!(octree.stats().depth >= 6, "{:?}", octree.stats());
    assert!(kd.stats().depth >= 10, "{:?}", kd.stats());
}

#[test]
fn the_grid_walk_visits_cells_in_order_without_gaps() {
    let mesh = scenes::soup(200, 0.1, 45);
    let (tris, ids) = mesh.triangles();
    let grid = Grid::build(&tris, &ids, &GridParams { resolution: Some([7, 5, 9]), ..Default::default() });
    for ray in workload::random_rays(&mesh.vertex_bounds(), 500, 46) {
        let visits: Vec<_> = grid.walk(&ray, f32::INFINITY).collect();
        for w in visits.windows(2) {
            let step = w[1].cell.as_ivec3() - w[0].cell.as_ivec3();
            assert_eq!(step.abs().element_sum(), 1, "face neighbours only: {w:?}");
            assert!(w[1].t_enter >= w[0].t_enter && w[0].t_exit <= w[1].t_exit);
        }
        for v in &visits {
            // The cell's box contains the ray's midpoint in that cell (within rounding).
            let mid = ray.at(0.5 * (v.t_enter + v.t_exit));
            let b = grid.cell_box(v.cell);
            let slack = 1e-4 * mesh.vertex_bounds().extent().max_element();
            assert!(b.distance_squared(mid) <= slack * slack, "{v:?} {b:?} {mid:?}");
        }
    }
}

#[test]
fn coincident_centroids_and_boxes_still_give_bounded_leaves() {
    for mesh in [scenes::all_centroids_equal(1000, 7), scenes::all_boxes_equal(1000, 8)] {
        let (tris, ids) = mesh.triangles();
        for builder in Builder::ALL {
            let bvh = BvhAccel::build(&tris, &ids, &BuildParams::with_builder(builder));
            let s = bvh.bvh().stats(tris.len(), 36);
            assert!(s.leaf_size_histogram.len() <= 9, "{} {}: leaves over max size", mesh.name, builder.label());
            assert_eq!(s.primitive_references, tris.len());
        }
    }
}

#[test]
fn empty_and_single_triangle_structures() {
    let empty = BvhAccel::<rayscope_core::geometry::Triangle>::build(&[], &[], &BuildParams::default());
    assert!(empty.bvh().nodes.is_empty());
    let ray = Ray::new(Vec3::ZERO, Vec3::X);
    assert_eq!(empty.closest_hit(&ray), None);
    assert_eq!(empty.any_hit(&ray), None);
    assert_eq!(empty.closest_point(Vec3::ZERO), None);
    let empty_grid = Grid::<Triangle>::build(&[], &[], &GridParams::default());
    let empty_octree = Octree::<Triangle>::build(&[], &[], &OctreeParams::default());
    assert_eq!(empty_octree.closest_hit(&ray), None);
    assert_eq!(empty_octree.closest_point(Vec3::ZERO), None);
    assert_eq!(empty_grid.closest_hit(&ray), None);
    assert_eq!(empty_grid.closest_point(Vec3::ZERO), None);
    let one = scenes::single_triangle();
    let (tris, ids) = one.triangles();
    let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
    assert_eq!(bvh.bvh().nodes.len(), 1);
    let down = rayscope_core::geometry::Ray::new(glam::Vec3::new(0.2, 0.2, 1.0), glam::Vec3::new(-0.0, 0.0, -1.0));
    assert_eq!(bvh.closest_hit(&down).map(|h| h.prim), Some(0));
}
