//! Procedural scenes for tests, benchmarks and the viewer: ordinary ones and the troublesome
//! cases every structure must survive. All are deterministic for a given seed.

use glam::{Mat3, Vec3};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

use super::Mesh;
use crate::geometry::Triangle;

fn rng(seed: u64) -> Pcg64Mcg {
    Pcg64Mcg::seed_from_u64(seed)
}

fn unit_vec(r: &mut Pcg64Mcg) -> Vec3 {
    Vec3::new(r.random::<f32>(), r.random::<f32>(), r.random::<f32>())
}

/// `n` random triangles in the unit cube, edges up to `size` long.
pub fn soup(n: usize, size: f32, seed: u64) -> Mesh {
    let mut r = rng(seed);
    let tris: Vec<Triangle> = (0..n)
        .map(|_| {
            let c = unit_vec(&mut r);
            let mut corner = || c + (unit_vec(&mut r) - 0.5) * size;
            Triangle::new(corner(), corner(), corner())
        })
        .collect();
    Mesh::from_triangles(format!("soup-{n}"), &tris)
}

/// A closed UV sphere of `stacks × slices` quads (poles as fans) with shared vertices, each
/// vertex's radius jittered by up to `jitter` (relative). Closed and watertight whatever the
/// jitter, since neighbouring faces share vertex indices.
pub fn sphere(stacks: u32, slices: u32, radius: f32, jitter: f32, seed: u64) -> Mesh {
    assert!(stacks >= 2 && slices >= 3);
    let mut r = rng(seed);
    let mut positions = Vec::new();
    let mut jittered = |dir: Vec3| dir * radius * (1.0 + jitter * (2.0 * r.random::<f32>() - 1.0));
    positions.push(jittered(Vec3::Y));
    for i in 1..stacks {
        let theta = std::f32::consts::PI * i as f32 / stacks as f32;
        for j in 0..slices {
            let phi = std::f32::consts::TAU * j as f32 / slices as f32;
            positions.push(jittered(Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())));
        }
    }
    positions.push(jittered(-Vec3::Y));
    let south = positions.len() as u32 - 1;
    let ring = |i: u32, j: u32| 1 + (i - 1) * slices + j % slices;
    let mut faces = Vec::new();
    for j in 0..slices {
        faces.push([0, ring(1, j + 1), ring(1, j)]);
        faces.push([south, ring(stacks - 1, j), ring(stacks - 1, j + 1)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            let (a, b, c, d) = (ring(i, j), ring(i, j + 1), ring(i + 1, j), ring(i + 1, j + 1));
            faces.push([a, b, d]);
            faces.push([a, d, c]);
        }
    }
    Mesh::new(format!("sphere-{stacks}x{slices}"), positions, faces)
}

fn quad(out: &mut Vec<Triangle>, a: Vec3, b: Vec3, c: Vec3, d: Vec3) {
    out.push(Triangle::new(a, b, c));
    out.push(Triangle::new(a, c, d));
}

fn cuboid(out: &mut Vec<Triangle>, lo: Vec3, hi: Vec3, rotate_y: f32) {
    let centre = (lo + hi) / 2.0;
    let rot = Mat3::from_rotation_y(rotate_y);
    let p = |x: f32, y: f32, z: f32| centre + rot * (Vec3::new(x, y, z) - centre);
    let (a, b) = (lo, hi);
    let c = [
        p(a.x, a.y, a.z),
        p(b.x, a.y, a.z),
        p(b.x, b.y, a.z),
        p(a.x, b.y, a.z),
        p(a.x, a.y, b.z),
        p(b.x, a.y, b.z),
        p(b.x, b.y, b.z),
        p(a.x, b.y, b.z),
    ];
    for [i, j, k, l] in [[0, 1, 2, 3], [5, 4, 7, 6], [4, 0, 3, 7], [1, 5, 6, 2], [3, 2, 6, 7], [4, 5, 1, 0]] {
        quad(out, c[i], c[j], c[k], c[l]);
    }
}

/// A Cornell-box-like room: floor, ceiling, three walls, two rotated blocks; axis-aligned faces
/// and flat boxes galore.
pub fn cornell_box() -> Mesh {
    let mut t = Vec::new();
    let (l, h) = (Vec3::ZERO, Vec3::ONE);
    quad(
        &mut t,
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(h.x, l.y, l.z),
        Vec3::new(h.x, l.y, h.z),
        Vec3::new(l.x, l.y, h.z),
    );
    quad(
        &mut t,
        Vec3::new(l.x, h.y, l.z),
        Vec3::new(l.x, h.y, h.z),
        Vec3::new(h.x, h.y, h.z),
        Vec3::new(h.x, h.y, l.z),
    );
    quad(
        &mut t,
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(l.x, h.y, l.z),
        Vec3::new(h.x, h.y, l.z),
        Vec3::new(h.x, l.y, l.z),
    );
    quad(
        &mut t,
        Vec3::new(l.x, l.y, l.z),
        Vec3::new(l.x, l.y, h.z),
        Vec3::new(l.x, h.y, h.z),
        Vec3::new(l.x, h.y, l.z),
    );
    quad(
        &mut t,
        Vec3::new(h.x, l.y, l.z),
        Vec3::new(h.x, h.y, l.z),
        Vec3::new(h.x, h.y, h.z),
        Vec3::new(h.x, l.y, h.z),
    );
    cuboid(&mut t, Vec3::new(0.15, 0.0, 0.2), Vec3::new(0.45, 0.6, 0.5), 0.3);
    cuboid(&mut t, Vec3::new(0.55, 0.0, 0.5), Vec3::new(0.85, 0.3, 0.8), -0.3);
    Mesh::from_triangles("cornell-box", &t)
}

/// `n` different triangles whose bounding-box centres (what builders split by) are all exactly
/// the origin: corners `a`, `-a` and `a ⊙ s` with `|s| < 1` per component. No centre split
/// can separate them.
pub fn all_centroids_equal(n: usize, seed: u64) -> Mesh {
    let mut r = rng(seed);
    let tris: Vec<Triangle> = (0..n)
        .map(|_| {
            let a = unit_vec(&mut r) + 0.1;
            let s = 1.8 * (unit_vec(&mut r) - 0.5);
            Triangle::new(a, -a, a * s)
        })
        .collect();
    Mesh::from_triangles(format!("centroids-equal-{n}"), &tris)
}

/// `n` different triangles with the same bounding box (the unit cube): each spans the cube's
/// diagonal and has a random third corner inside.
pub fn all_boxes_equal(n: usize, seed: u64) -> Mesh {
    let mut r = rng(seed);
    let tris: Vec<Triangle> = (0..n).map(|_| Triangle::new(Vec3::ZERO, Vec3::ONE, unit_vec(&mut r))).collect();
    Mesh::from_triangles(format!("boxes-equal-{n}"), &tris)
}

/// A flat `k × k` grid of quads in the plane `y = 0` (zero-thickness boxes everywhere).
pub fn flat_grid(k: u32) -> Mesh {
    let mut t = Vec::new();
    let s = 1.0 / k as f32;
    for i in 0..k {
        for j in 0..k {
            let (x, z) = (i as f32 * s, j as f32 * s);
            quad(
                &mut t,
                Vec3::new(x, 0.0, z),
                Vec3::new(x + s, 0.0, z),
                Vec3::new(x + s, 0.0, z + s),
                Vec3::new(x, 0.0, z + s),
            );
        }
    }
    Mesh::from_triangles(format!("flat-{k}x{k}"), &t)
}

/// Most triangles packed in a tiny region of an otherwise large, sparse scene: the "teapot in a
/// stadium" case that uniform subdivisions handle badly.
pub fn dense_cluster(n: usize, seed: u64) -> Mesh {
    let mut mesh_tris: Vec<Triangle> =
        soup(n / 10, 0.1, seed).all_triangles().iter().map(|t| scale(t, 100.0)).collect();
    mesh_tris.extend(soup(n - n / 10, 0.002, seed + 1).all_triangles().iter().map(|t| scale(t, 0.5)));
    Mesh::from_triangles(format!("dense-cluster-{n}"), &mesh_tris)
}

fn scale(t: &Triangle, s: f32) -> Triangle {
    Triangle::new(t.v0 * s, t.v1 * s, t.v2 * s)
}

/// A random soup scaled by `s` (1e15 or 1e-15 test huge and tiny coordinates).
pub fn scaled_soup(n: usize, s: f32, seed: u64) -> Mesh {
    let tris: Vec<Triangle> = soup(n, 0.2, seed).all_triangles().iter().map(|t| scale(t, s)).collect();
    Mesh::from_triangles(format!("soup-{n}-x{s:e}"), &tris)
}

/// One triangle.
pub fn single_triangle() -> Mesh {
    Mesh::from_triangles("single", &[Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y)])
}

/// No triangles at all.
pub fn empty() -> Mesh {
    Mesh::new("empty", Vec::new(), Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn troublesome_scenes_are_what_they_claim() {
        let m = all_centroids_equal(50, 1);
        assert!(m.all_triangles().iter().all(|t| t.bounds().centroid() == Vec3::ZERO));
        assert_eq!(m.kept.len(), 50);
        let m = all_boxes_equal(50, 1);
        let b = m.all_triangles()[0].bounds();
        assert!(m.all_triangles().iter().all(|t| t.bounds() == b));
        let m = sphere(8, 12, 1.0, 0.1, 3);
        assert_eq!(m.faces.len(), 2 * 12 * 7);
        assert_eq!(m.dropped(), 0);
    }
}
