// The watertight triangle test (Woop, Benthin & Wald, "Watertight Ray/Triangle Intersection",
// JCGT 2013): crates/core/src/geometry/triangle.rs, `intersect_watertight`, operation for
// operation, with the exact-sign fallback of crates/core/src/geometry/exact.rs (f32 only: WGSL
// has no f64). Every triangle test file defines `begin_ray` and `intersect_triangle`.

// Per ray: the axis permutation that makes the largest direction component z (x and y
// swapped when it is negative, to keep the winding) and the shear that maps the ray to +z.
var<private> wt_axes: vec3<u32>;
var<private> wt_shear: vec3<f32>;

fn begin_ray(d: vec3<f32>) {
    let a = abs(d);
    // The first largest component, as glam's `max_position`.
    var kz = 0u;
    var top = a.x;
    if (a.y > top) {
        kz = 1u;
        top = a.y;
    }
    if (a.z > top) {
        kz = 2u;
    }
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    if (d[kz] < 0.0) {
        let swap = kx;
        kx = ky;
        ky = swap;
    }
    wt_axes = vec3<u32>(kx, ky, kz);
    wt_shear = vec3<f32>(d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]);
}

// x itself, through a value the compiler cannot see (info.zero is 0 at run time). Without it
// the algebraic simplifications a shader compiler may make (`a - (a - b)` to `b`, `x + (a - x)`
// to `a`: Mesa does both for operations not marked exact, which WGSL cannot mark) undo the
// error-free steps below; every value used twice in such a pattern goes through it once.
fn opaque(x: f32) -> f32 {
    return bitcast<f32>(bitcast<u32>(x) ^ info.zero);
}

// a = hi + lo, hi the upper half of the significand (Veltkamp).
fn split(a: f32) -> vec2<f32> {
    let c = 4097.0 * a;
    let hi = c - (opaque(c) - a);
    return vec2<f32>(hi, a - hi);
}

// a·b = x + y exactly (Dekker).
fn two_product(a: f32, b: f32) -> vec2<f32> {
    let x = a * b;
    let sa = split(a);
    let sb = split(b);
    let err = ((x - sa.x * sb.x) - sa.y * sb.x) - sa.x * sb.y;
    return vec2<f32>(x, sa.y * sb.y - err);
}

// a + b = x + y exactly (Knuth).
fn two_sum(a: f32, b: f32) -> vec2<f32> {
    let x = a + b;
    let bv = opaque(x) - a;
    let av = opaque(x) - bv;
    return vec2<f32>(x, (a - av) + (b - bv));
}

// a − b = x + y exactly.
fn two_diff(a: f32, b: f32) -> vec2<f32> {
    let x = a - b;
    let bv = opaque(a) - x;
    let av = opaque(x) + bv;
    return vec2<f32>(x, (a - av) + (bv - b));
}

// px·qy − py·qx with the exact sign (Shewchuk's Two_Two_Diff, summed smallest first).
fn cross_exact(px: f32, py: f32, qx: f32, qy: f32) -> f32 {
    let a = two_product(px, qy);
    let b = two_product(py, qx);
    let i = two_diff(a.y, b.y);
    let j = two_sum(a.x, i.x);
    let k = two_diff(j.y, b.x);
    let top = two_sum(j.x, k.x);
    let x0 = i.y;
    let x1 = k.y;
    let x2 = top.y;
    let x3 = top.x;
    let sum = ((x0 + x1) + x2) + x3;
    if (sum != 0.0) {
        return sum;
    }
    if (x3 != 0.0) {
        return x3;
    }
    if (x2 != 0.0) {
        return x2;
    }
    if (x1 != 0.0) {
        return x1;
    }
    return x0;
}

// (t, u, v, 1) for a hit with t in [t_min, t_max], w = 0 for a miss; `begin_ray(d)` first.
fn intersect_triangle(tri: Triangle, o: vec3<f32>, d: vec3<f32>, t_min: f32, t_max: f32) -> vec4<f32> {
    let miss = vec4<f32>(0.0);
    let kx = wt_axes.x;
    let ky = wt_axes.y;
    let kz = wt_axes.z;
    let a = tri.v0 - o;
    let b = tri.v1 - o;
    let c = tri.v2 - o;
    // Shear and scale the vertices so that the ray becomes the +z axis.
    let ax = a[kx] - wt_shear.x * a[kz];
    let ay = a[ky] - wt_shear.y * a[kz];
    let bx = b[kx] - wt_shear.x * b[kz];
    let by = b[ky] - wt_shear.y * b[kz];
    let cx = c[kx] - wt_shear.x * c[kz];
    let cy = c[ky] - wt_shear.y * c[kz];
    var u = cx * by - cy * bx;
    var v = ax * cy - ay * cx;
    var w = bx * ay - by * ax;
    if (u == 0.0 || v == 0.0 || w == 0.0) {
        u = cross_exact(cx, cy, bx, by);
        v = cross_exact(ax, ay, cx, cy);
        w = cross_exact(bx, by, ax, ay);
    }
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) {
        return miss;
    }
    let det = u + v + w;
    if (det == 0.0) {
        return miss;
    }
    let az = wt_shear.z * a[kz];
    let bz = wt_shear.z * b[kz];
    let cz = wt_shear.z * c[kz];
    let t_scaled = u * az + v * bz + w * cz;
    let inv_det = 1.0 / det;
    let t = t_scaled * inv_det;
    if (t >= t_min && t <= t_max && abs(t) <= F32_MAX) {
        return vec4<f32>(t, v * inv_det, w * inv_det, 1.0);
    }
    return miss;
}
