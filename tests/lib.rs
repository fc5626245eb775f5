//! Shared checks for the integration tests: a candidate structure must answer exactly what the
//! brute-force reference answers.
//!
//! Agreement means: the same rays hit (identical masks); the nearest t within [`T_TOLERANCE`]
//! (relative); and the same primitive unless the two are tied, which is checked by testing the
//! candidate's primitive directly and finding it at the reported t.
//!
//! One discrepancy is excused, and only with proof: a ray that passes within rounding of a
//! triangle's edge ([`grazes`], judged in f64) may be reported as a hit by an f32 triangle test
//! although it lies outside the triangle's exact bounding box, which a structure rightly culls.
//! Such a hit is ambiguous, not lost; every other difference fails.

use glam::Vec3;
use rayscope_core::accel::{Accel, Hit, QueryStats};
use rayscope_core::geometry::{Aabb, Ray, Triangle, WatertightRay};
use rayscope_core::mesh::Mesh;
use rayscope_core::select::TriangleTest;

/// Relative tolerance on hit distances and closest-point distances.
pub const T_TOLERANCE: f32 = 1e-5;

/// Which triangle test a structure was built with (the direct re-test must use the same).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Test {
    /// Möller–Trumbore.
    Mt,
    /// Woop et al. watertight.
    Watertight,
}

impl From<TriangleTest> for Test {
    fn from(t: TriangleTest) -> Self {
        match t {
            TriangleTest::MollerTrumbore => Test::Mt,
            TriangleTest::Watertight => Test::Watertight,
        }
    }
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= T_TOLERANCE * a.abs().max(b.abs()).max(1e-30) || a == b
}

fn direct(tri: &Triangle, ray: &Ray, test: Test) -> Option<f32> {
    match test {
        Test::Mt => tri.intersect(ray, ray.t_max).map(|h| h.0),
        Test::Watertight => tri.intersect_watertight(&WatertightRay::new(ray), ray, ray.t_max).map(|h| h.0),
    }
}

/// Relative barycentric distance from an edge under which an f32 test may go either way.
const GRAZE: f64 = 1e-4;

/// True when `ray` meets `tri` (in exact-ish f64 arithmetic) within `GRAZE` (relative) of an edge or
/// vertex, misses it narrowly, or lies in its plane: the cases where f32 tests legitimately
/// disagree.
pub fn grazes(tri: &Triangle, ray: &Ray) -> bool {
    let (v0, v1, v2) = (tri.v0.as_dvec3(), tri.v1.as_dvec3(), tri.v2.as_dvec3());
    let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
    let (e1, e2) = (v1 - v0, v2 - v0);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() <= 1e-12 * e1.length() * e2.length() * d.length() {
        return true;
    }
    let s = o - v0;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let w = 1.0 - u - v;
    u.min(v).min(w).abs() < GRAZE || (u.min(v).min(w) < 0.0 && u.min(v).min(w) > -GRAZE)
}

/// Compare closest hits and any hits of `candidate` with `reference` on every ray.
/// `all` holds every face of the mesh by primitive index.
pub fn check_rays(
    reference: &dyn Accel,
    candidate: &dyn Accel,
    all: &[Triangle],
    rays: &[Ray],
    test: Test,
) -> Result<(), String> {
    let expected = reference.closest_hits(rays);
    let got = candidate.closest_hits(rays);
    let any = candidate.any_hits(rays);
    for (i, ray) in rays.iter().enumerate() {
        let ctx = || format!("{} ray {i} {ray:?}", candidate.name());
        let graze = |prim: u32| grazes(&all[prim as usize], ray);
        match (expected[i], got[i]) {
            (None, None) => {}
            (Some(e), None) if graze(e.prim) => {}
            (Some(e), Some(g)) if !close(e.t, g.t) && e.t < g.t && graze(e.prim) => {}
            (Some(e), Some(g)) => {
                if !close(e.t, g.t) {
                    return Err(format!(
                        "{}: t {} (prim {}) but brute force {} (prim {})",
                        ctx(),
                        g.t,
                        g.prim,
                        e.t,
                        e.prim
                    ));
                }
                if g.prim != e.prim {
                    let t = direct(&all[g.prim as usize], ray, test);
                    if !t.is_some_and(|t| close(t, e.t)) {
                        return Err(format!(
                            "{}: prim {} at {:?} is not tied with brute force's {}",
                            ctx(),
                            g.prim,
                            t,
                            e.prim
                        ));
                    }
                }
            }
            (e, g) => {
                return Err(format!("{}: hit masks differ: brute force {e:?}, candidate {g:?}", ctx()));
            }
        }
        match (expected[i], any[i]) {
            (None, None) => {}
            (Some(_), Some(a)) => {
                let t = direct(&all[a.prim as usize], ray, test);
                if !(t.is_some_and(|t| close(t, a.t)) && a.t >= ray.t_min && a.t <= ray.t_max) {
                    return Err(format!("{}: any hit {a:?} is not a real hit (direct test {t:?})", ctx()));
                }
            }
            (Some(_), None) if all.iter().all(|t| direct(t, ray, test).is_none() || grazes(t, ray)) => {}
            (e, a) => {
                return Err(format!("{}: any-hit mask differs: brute force {e:?}, any hit {a:?}", ctx()));
            }
        }
    }
    Ok(())
}

/// Compare closest points: same distance within tolerance (plus a hair of absolute slack for
/// points on the surface), and the reported point really lies on the reported primitive.
pub fn check_points(
    reference: &dyn Accel,
    candidate: &dyn Accel,
    all: &[Triangle],
    points: &[Vec3],
    scale: f32,
) -> Result<(), String> {
    let expected = reference.closest_points(points);
    let got = candidate.closest_points(points);
    let slack = 1e-6 * scale;
    for (i, (&q, (e, g))) in points.iter().zip(expected.iter().zip(&got)).enumerate() {
        let ctx = || format!("{} point {i} {q:?}", candidate.name());
        match (e, g) {
            (None, None) => {}
            (Some(e), Some(g)) => {
                if (e.distance - g.distance).abs() > T_TOLERANCE * e.distance + slack {
                    return Err(format!("{}: distance {} but brute force {}", ctx(), g.distance, e.distance));
                }
                let on = all[g.prim as usize].closest_point(q);
                if on.distance(g.point) > T_TOLERANCE * g.distance + slack {
                    return Err(format!("{}: point {:?} not on prim {}", ctx(), g.point, g.prim));
                }
            }
            _ => return Err(format!("{}: brute force {e:?}, candidate {g:?}", ctx())),
        }
    }
    Ok(())
}

/// The troublesome scenes every GPU kernel is checked on: empty, one triangle, flat, axis-aligned
/// boxes, all centroids or all boxes equal, and a dense cluster.
pub fn troublesome_scenes() -> Vec<Mesh> {
    use rayscope_core::mesh::scenes;
    vec![
        scenes::empty(),
        scenes::single_triangle(),
        scenes::flat_grid(16),
        scenes::cornell_box(),
        scenes::all_centroids_equal(300, 1),
        scenes::all_boxes_equal(300, 2),
        scenes::dense_cluster(3000, 3),
    ]
}

/// Rays that probe the edge cases of slab and triangle tests on `mesh`: along each axis in
/// both directions with `+0.0` and `-0.0` in the other components, starting outside the
/// box, inside a triangle's box, exactly on box faces, at vertices and at edge midpoints.
pub fn troublesome_rays(mesh: &Mesh) -> Vec<Ray> {
    let bounds = mesh.vertex_bounds();
    if bounds.is_empty() {
        return vec![Ray::new(Vec3::ZERO, Vec3::X), Ray::new(Vec3::ZERO, Vec3::new(-0.0, 1.0, -0.0))];
    }
    let tris = mesh.all_triangles();
    let step = (tris.len() / 40).max(1);
    let mut origins = vec![bounds.centroid(), bounds.min, bounds.max];
    for t in tris.iter().step_by(step) {
        let b = t.bounds();
        origins.extend([t.centroid(), b.centroid(), b.min, b.max, t.v0, 0.5 * (t.v1 + t.v2)]);
    }
    let mut rays = Vec::new();
    let outside = 2.0 * bounds.extent().max_element().max(1e-30);
    for o in origins {
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                for zero in [0.0f32, -0.0] {
                    let mut d = Vec3::splat(zero);
                    d[axis] = sign;
                    rays.push(Ray::new(o, d));
                    // The same line, started well outside the mesh.
                    rays.push(Ray::new(o - d * outside, d));
                }
            }
        }
        rays.push(Ray::new(o, (bounds.centroid() - o).normalize_or(Vec3::X)));
    }
    rays
}

/// A box slightly larger than `b` (for scale-aware tolerances).
pub fn scale_of(b: &Aabb) -> f32 {
    b.extent().length().max(1e-30)
}

/// Compare a GPU tracer's answers (with its per-ray [nodes or cells, primitives] counters)
/// to the CPU traversal of the same structure with triangle test `test`, ray by ray: the same
/// hit mask and primitive (a tie or a ray grazing an edge excepted, proven in f64), t within
/// 1e-4 relative, and the same counters wherever the answers are identical, but for at most
/// 0.5% of rays (f32 rounding on the device may decide a graze differently on the way, which
/// changes the pruning).
#[allow(clippy::too_many_arguments)]
pub fn compare_hits(
    what: &str,
    any_hit: bool,
    test: Test,
    all: &[Triangle],
    rays: &[Ray],
    expected: &[(Option<Hit>, QueryStats)],
    got: &[(Option<Hit>, [u32; 2])],
) {
    assert_eq!(got.len(), rays.len(), "{what}");
    let mut counter_mismatches = 0;
    for (i, ((e, stats), (g, counters))) in expected.iter().zip(got).enumerate() {
        let ray = &rays[i];
        let ctx = || format!("{what} any={any_hit} ray {i} {ray:?}: cpu {e:?} gpu {g:?}");
        match (e, g) {
            (None, None) => {}
            (Some(e), Some(g)) if !any_hit => {
                if (e.t - g.t).abs() <= 1e-4 * e.t.abs().max(1e-30) {
                    if e.prim != g.prim {
                        let t = direct(
                            &all[g.prim as usize],
                            &Ray::with_range(ray.origin, ray.direction, ray.t_min, f32::INFINITY),
                            test,
                        );
                        let tied = t.is_some_and(|t| (t - e.t).abs() <= 1e-4 * e.t.abs());
                        assert!(tied || grazes(&all[e.prim as usize], ray), "{}", ctx());
                    }
                } else {
                    // One side saw a nearer hit the other did not: it must be a graze.
                    let nearer = if e.t < g.t { e.prim } else { g.prim };
                    assert!(grazes(&all[nearer as usize], ray), "{}", ctx());
                }
            }
            (Some(_), Some(_)) => {}
            (Some(h), None) | (None, Some(h)) => assert!(grazes(&all[h.prim as usize], ray), "{}", ctx()),
        }
        if e.map(|h| (h.prim, h.t.to_bits())) == g.map(|h| (h.prim, h.t.to_bits())) {
            let nodes = stats.nodes_visited + stats.cells_walked;
            counter_mismatches += (counters[0] != nodes || counters[1] != stats.prims_tested) as usize;
        }
    }
    assert!(
        counter_mismatches * 200 <= rays.len(),
        "{what} any={any_hit}: counters differ on {counter_mismatches} rays"
    );
}

/// A model bundled in `assets/models`.
pub fn bundled(name: &str) -> Mesh {
    Mesh::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/models").join(name)).unwrap()
}

/// The nearest hit `(t, primitive)` of `ray` among `all`, by Möller–Trumbore in `f64`: the
/// reference for meshes whose coordinates leave `f32`'s comfortable range.
pub fn nearest_in_f64(all: &[Triangle], ray: &Ray) -> Option<(f64, u32)> {
    let (o, d) = (ray.origin.as_dvec3(), ray.direction.as_dvec3());
    let mut best: Option<(f64, u32)> = None;
    for (i, tri) in all.iter().enumerate() {
        let (v0, v1, v2) = (tri.v0.as_dvec3(), tri.v1.as_dvec3(), tri.v2.as_dvec3());
        let (e1, e2) = (v1 - v0, v2 - v0);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            continue;
        }
        let s = o - v0;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t >= 0.0 && best.is_none_or(|b| t < b.0) {
            best = Some((t, i as u32));
        }
    }
    best
}

/// `mesh` with every position multiplied by `s` (in f64, then rounded to f32: exact for powers
/// of two in range).
pub fn scaled(mesh: &Mesh, s: f64) -> Mesh {
    let positions = mesh.positions.iter().map(|p| (p.as_dvec3() * s).as_vec3()).collect();
    Mesh::new(format!("{} x{s:e}", mesh.name), positions, mesh.faces.clone())
}

/// Build options for a GPU kernel's CPU twin: the binary layout the kernels traverse (the
/// default CPU layout is eight-wide), so that counters compare node for node.
pub fn gpu_twin_options() -> rayscope_core::select::BuildOptions {
    rayscope_core::select::BuildOptions::default().with_layout(rayscope_core::accel::bvh::Layout::Bvh2)
}

/// The closed, jittered, tessellated sphere of the watertightness tests.
pub fn closed_sphere() -> Mesh {
    rayscope_core::mesh::scenes::sphere(48, 64, 1.0, 0.2, 11)
}

/// Rays from inside [`closed_sphere`] that must all hit it: random ones, and rays aimed exactly
/// at every vertex and edge midpoint from a few inside points.
pub fn closed_sphere_rays(mesh: &Mesh) -> Vec<Ray> {
    let inner = Aabb::new(Vec3::splat(-0.3), Vec3::splat(0.3));
    let mut rays = rayscope_core::workload::random_rays(&inner, 20_000, 12);
    for o in [Vec3::ZERO, Vec3::new(0.1, -0.2, 0.05), Vec3::new(-0.25, 0.1, 0.2)] {
        for &p in &mesh.positions {
            rays.push(Ray::new(o, p - o));
        }
        for f in &mesh.faces {
            let (a, b) = (mesh.positions[f[0] as usize], mesh.positions[f[1] as usize]);
            rays.push(Ray::new(o, 0.5 * (a + b) - o));
        }
    }
    rays
}
