//! Watertightness (after pbrt's `Triangle.Watertight`): rays from inside a closed, jittered,
//! tessellated sphere must all hit it, also when aimed exactly at vertices and edges; and on
//! the bundled meshes, rays from the standard camera aimed at the edges two triangles share
//! hit no farther than the edge, with the default triangle test.

use std::collections::HashMap;

use rayscope_core::accel::bvh::Layout;
use rayscope_core::geometry::Ray;
use rayscope_core::mesh::Mesh;
use rayscope_core::select::{self, BuildOptions, Kind, TriangleTest};
use rayscope_core::workload::Camera;
use rayscope_tests::{bundled, closed_sphere, closed_sphere_rays};

#[test]
fn watertight_is_the_default() {
    assert_eq!(BuildOptions::default().triangle_test, TriangleTest::Watertight);
}

#[test]
fn rays_from_inside_a_closed_sphere_all_hit() {
    let mesh = closed_sphere();
    let options = BuildOptions::default();
    let rays = closed_sphere_rays(&mesh);
    for (name, layout) in Kind::STRUCTURES.into_iter().chain([Kind::Brute]).flat_map(|n| Layout::ALL.map(|l| (n, l))) {
        let accel = select::build(&mesh, name, &BuildOptions { layout, ..options }).unwrap();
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

/// Rays from the standard camera's eye to points on every edge shared by exactly two
/// triangles that both face the eye (so the ray crosses the surface there, not grazes a
/// silhouette): the edge's midpoint and its quarter points, each at t = 1.
fn shared_edge_rays(mesh: &Mesh) -> Vec<Ray> {
    let eye = Camera::standard(&mesh.vertex_bounds()).eye.as_vec3();
    let mut faces_of: HashMap<(u32, u32), Vec<usize>> = HashMap::new();
    for (f, face) in mesh.faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (face[k], face[(k + 1) % 3]);
            faces_of.entry((a.min(b), a.max(b))).or_default().push(f);
        }
    }
    let p = |i: u32| mesh.positions[i as usize];
    let normal = |f: usize| {
        let [a, b, c] = mesh.faces[f];
        (p(b) - p(a)).cross(p(c) - p(a)).normalize_or_zero()
    };
    let mut rays = Vec::new();
    let mut edges: Vec<_> = faces_of.into_iter().filter(|(_, f)| f.len() == 2).collect();
    edges.sort_unstable();
    for ((a, b), faces) in edges {
        let (a, b) = (p(a), p(b));
        let towards = |f: usize| normal(f).dot((0.5 * (a + b) - eye).normalize());
        let (s0, s1) = (towards(faces[0]), towards(faces[1]));
        // Both triangles seen from the same side, clearly: the ray crosses the surface.
        if s0 * s1 > 0.0 && s0.abs().min(s1.abs()) > 0.05 {
            for w in [0.25, 0.5, 0.75] {
                rays.push(Ray::new(eye, a.lerp(b, w) - eye));
            }
        }
    }
    rays
}

/// Rays aimed at shared edges that hit nothing or only something beyond the edge: rays that
/// slipped through the surface.
fn escaped(mesh: &Mesh, test: TriangleTest, rays: &[Ray]) -> usize {
    let options = BuildOptions { triangle_test: test, ..BuildOptions::default() };
    let accel = select::build(mesh, Kind::BvhSah, &options).unwrap();
    accel.closest_hits(rays).iter().filter(|h| h.is_none_or(|h| h.t > 1.0 + 1e-5)).count()
}

#[test]
fn no_ray_slips_through_a_shared_edge_of_the_bundled_meshes_by_default() {
    let mut mt_escapes = 0;
    for file in ["teapot.ply", "bunny.ply", "dragon_48k.ply"] {
        let mesh = bundled(file);
        let rays = shared_edge_rays(&mesh);
        assert!(rays.len() > mesh.faces.len() / 2, "{file}: only {} rays", rays.len());
        let default = BuildOptions::default().triangle_test;
        for kind in Kind::STRUCTURES {
            let accel = select::build(&mesh, kind, &BuildOptions::default()).unwrap();
            let bad = accel.closest_hits(&rays).iter().filter(|h| h.is_none_or(|h| h.t > 1.0 + 1e-5)).count();
            assert_eq!(bad, 0, "{file} {kind} ({}): {bad} of {} rays slipped through", default.name(), rays.len());
        }
        let mt = escaped(&mesh, TriangleTest::MollerTrumbore, &rays);
        eprintln!("{file}: {} edge rays; Möller–Trumbore lets {mt} through", rays.len());
        mt_escapes += mt;
    }
    // The check can fail: the textbook test does let rays through on these very rays.
    assert!(mt_escapes > 0, "Möller–Trumbore let no ray through: the rays do not probe the edges");
}
