//! The cases that break structures: coincident centroids, identical boxes, flat and tiny and
//! huge meshes, one triangle, none, clusters; rays along axes with signed zeros and rays that
//! start inside boxes, on faces and at vertices.

use rayscope_core::accel::brute::BruteForce;
use rayscope_core::accel::bvh::{BuildParams, Builder, BvhAccel};
use rayscope_core::mesh::{Mesh, scenes};
use rayscope_core::workload;
use rayscope_tests::{Test, check_points, check_rays, scale_of, troublesome_rays};

fn scenes() -> Vec<Mesh> {
    vec![
        scenes::all_centroids_equal(300, 1),
        scenes::all_boxes_equal(300, 2),
        scenes::flat_grid(16),
        scenes::single_triangle(),
        scenes::empty(),
        scenes::cornell_box(),
        scenes::dense_cluster(3000, 3),
        // f32 Möller–Trumbore multiplies three coordinates, so 1e±9 is about as far as its
        // results stay meaningful (1e±13 would leave the f32 range).
        scenes::scaled_soup(300, 1e9, 4),
        scenes::scaled_soup(300, 1e-9, 5),
        scenes::sphere(12, 16, 1.0, 0.05, 6),
    ]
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
                let params = BuildParams {
                    builder,
                    max_leaf_size,
                    ..BuildParams::default()
                };
                let bvh = BvhAccel::build(&tris, &ids, &params);
                let what = format!("{} {} max_leaf={max_leaf_size}", mesh.name, builder.label());
                assert_eq!(bvh.validate(), Ok(()), "{what}");
                assert_eq!(
                    check_rays(&brute, &bvh, &all, &rays, Test::Mt),
                    Ok(()),
                    "{what}"
                );
                if !bounds.is_empty() {
                    assert_eq!(
                        check_points(&brute, &bvh, &all, &points, scale_of(&bounds)),
                        Ok(()),
                        "{what}"
                    );
                }
            }
        }
    }
}

#[test]
fn coincident_centroids_and_boxes_still_give_bounded_leaves() {
    for mesh in [
        scenes::all_centroids_equal(1000, 7),
        scenes::all_boxes_equal(1000, 8),
    ] {
        let (tris, ids) = mesh.triangles();
        for builder in Builder::ALL {
            let bvh = BvhAccel::build(&tris, &ids, &BuildParams::with_builder(builder));
            let s = bvh.bvh().stats(tris.len(), 36);
            assert!(
                s.leaf_size_histogram.len() <= 9,
                "{} {}: leaves over max size",
                mesh.name,
                builder.label()
            );
            assert_eq!(s.primitive_references, tris.len());
        }
    }
}

#[test]
fn empty_and_single_triangle_structures() {
    let empty =
        BvhAccel::<rayscope_core::geometry::Triangle>::build(&[], &[], &BuildParams::default());
    assert!(empty.bvh().nodes.is_empty());
    let ray = rayscope_core::geometry::Ray::new(glam::Vec3::ZERO, glam::Vec3::X);
    use rayscope_core::accel::Accel;
    assert_eq!(empty.closest_hit(&ray), None);
    assert_eq!(empty.any_hit(&ray), None);
    assert_eq!(empty.closest_point(glam::Vec3::ZERO), None);
    let one = scenes::single_triangle();
    let (tris, ids) = one.triangles();
    let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
    assert_eq!(bvh.bvh().nodes.len(), 1);
    let down = rayscope_core::geometry::Ray::new(
        glam::Vec3::new(0.2, 0.2, 1.0),
        glam::Vec3::new(-0.0, 0.0, -1.0),
    );
    assert_eq!(bvh.closest_hit(&down).map(|h| h.prim), Some(0));
}
