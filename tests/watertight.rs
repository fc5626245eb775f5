//! Watertightness (after pbrt's `Triangle.Watertight`): rays from inside a closed, jittered,
//! tessellated sphere must all hit it, also when aimed exactly at vertices and edges.

use glam::Vec3;
use rayscope_core::geometry::Ray;
use rayscope_core::mesh::scenes;
use rayscope_core::select::{self, BuildOptions, Kind, TriangleTest};
use rayscope_core::workload;

#[test]
fn rays_from_inside_a_closed_sphere_all_hit() {
    let mesh = scenes::sphere(48, 64, 1.0, 0.2, 11);
    let options = BuildOptions { triangle_test: TriangleTest::Watertight, ..Default::default() };
    let mut rays: Vec<Ray> = Vec::new();
    let inner = rayscope_core::geometry::Aabb::new(Vec3::splat(-0.3), Vec3::splat(0.3));
    // Random origins and directions inside.
    rays.extend(workload::random_rays(&inner, 20_000, 12));
    // Aimed exactly at every vertex and edge midpoint from a few inside points.
    for o in [Vec3::ZERO, Vec3::new(0.1, -0.2, 0.05), Vec3::new(-0.25, 0.1, 0.2)] {
        for &p in &mesh.positions {
            rays.push(Ray::new(o, p - o));
        }
        for f in &mesh.faces {
            let (a, b) = (mesh.positions[f[0] as usize], mesh.positions[f[1] as usize]);
            rays.push(Ray::new(o, 0.5 * (a + b) - o));
        }
    }
    for (name, wide) in Kind::STRUCTURES.into_iter().chain([Kind::Brute]).flat_map(|n| [(n, false), (n, true)]) {
        let accel = select::build(&mesh, name, &BuildOptions { wide, ..options }).unwrap();
        let misses: Vec<usize> =
            accel.closest_hits(&rays).iter().enumerate().filter(|(_, h)| h.is_none()).map(|(i, _)| i).collect();
        assert!(
            misses.is_empty(),
            "{name}: {} of {} rays escaped, first {:?}",
            misses.len(),
            rays.len(),
            rays[misses[0]]
        );
    }
}
