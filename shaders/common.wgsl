// Shared by every rayscope kernel: the layouts mirrored by crates/gpu/src/layout.rs (a test
// checks sizes and offsets through naga), the slab test and the Möller–Trumbore test, written
// to give the same answers as the CPU code in crates/core/src/geometry.

struct Ray {
    origin: vec3<f32>,
    t_min: f32,
    dir: vec3<f32>,
    t_max: f32,
}

struct Hit {
    t: f32,
    prim: u32,
    u: f32,
    v: f32,
}

struct Triangle {
    v0: vec3<f32>,
    v1: vec3<f32>,
    v2: vec3<f32>,
}

struct BvhNode {
    min: vec3<f32>,
    index: u32,
    max: vec3<f32>,
    count: u32,
}

struct Params {
    ray_count: u32,
    any_hit: u32,
    node_count: u32,
    pad: u32,
}

const MISS: u32 = 0xffffffffu;
// 1 + 2·γ(3): see SLAB_EXIT_WIDEN in crates/core/src/geometry/mod.rs.
const SLAB_EXIT_WIDEN: f32 = 1.0000004;

// Slab test clipped to [t_min, t_max]; returns (enter, exit), a miss when enter > exit.
// Shaders may not rely on IEEE infinities and NaN, so an axis with a zero direction component
// is handled by comparison, with the CPU's semantics: no constraint for an origin inside or on
// the slab, a miss outside.
fn slab(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, d: vec3<f32>, inv: vec3<f32>, t_min: f32, t_max: f32) -> vec2<f32> {
    var enter = t_min;
    var exit = t_max;
    for (var k = 0u; k < 3u; k++) {
        if (d[k] == 0.0) {
            if (o[k] < lo[k] || o[k] > hi[k]) {
                return vec2<f32>(1.0, 0.0);
            }
        } else {
            let negative = d[k] < 0.0;
            let near = select(lo[k], hi[k], negative);
            let far = select(hi[k], lo[k], negative);
            let t_near = (near - o[k]) * inv[k];
            let t_far = (far - o[k]) * inv[k] * SLAB_EXIT_WIDEN;
            enter = select(enter, t_near, t_near > enter);
            exit = select(exit, t_far, t_far < exit);
        }
    }
    return vec2<f32>(enter, exit);
}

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
