// The Möller–Trumbore triangle test (crates/core/src/geometry/triangle.rs, `intersect`).
// Every triangle test file defines `begin_ray` (per-ray set-up, none here) and
// `intersect_triangle`.

fn begin_ray(d: vec3<f32>) {}

// Möller & Trumbore 1997, two-sided: (t, u, v, 1) for a hit with t in [t_min, t_max], w = 0
// for a miss. Comparisons are written so that a NaN rejects, as on the CPU.
fn intersect_triangle(tri: Triangle, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> vec4<f32> {
    let miss = vec4<f32>(0.0);
    let e1 = tri.v1 - tri.v0;
    let e2 = tri.v2 - tri.v0;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if (det == 0.0) {
        return miss;
    }
    let inv_det = 1.0 / det;
    let s = o - tri.v0;
    let u = dot(s, p) * inv_det;
    if (!(u >= 0.0 && u <= 1.0)) {
        return miss;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv_det;
    if (!(v >= 0.0 && u + v <= 1.0)) {
        return miss;
    }
    let t = dot(e2, q) * inv_det;
    if (t >= t_min && t <= t_max) {
        return vec4<f32>(t, u, v, 1.0);
    }
    return miss;
}
