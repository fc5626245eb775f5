// Shared by every rayscope kernel: the layouts mirrored by crates/gpu/src/layout.rs (a test
// checks sizes and offsets through naga), the bindings every structure has, the per-query
// state, the slab test and the closest point on a triangle, written to give the same answers
// as the CPU code in crates/core/src/geometry.
//
// A kernel is this file, then one triangle test (triangle_mt.wgsl or triangle_watertight.wgsl:
// `begin_ray` and `intersect_triangle`), then (for the space partitions) candidates.wgsl, then
// one structure file defining `trace_ray` (bvh, kdtree, grid, octree), then one entry file
// (entry_*.wgsl).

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

// Two children's boxes and references (crates/core/src/accel/bvh/layout/two_box.rs): a reference is an
// inner node's index, or TWO_BOX_LEAF | first << info.count_bits | count for a leaf.
struct TwoBoxNode {
    a_lo: vec3<f32>,
    a_ref: u32,
    a_hi: vec3<f32>,
    b_ref: u32,
    b_lo: vec3<f32>,
    pad0: u32,
    b_hi: vec3<f32>,
    pad1: u32,
}

// A compressed eight-wide node (crates/core/src/accel/bvh/layout/cwbvh.rs): the grid corner's f32
// bits, the three step exponents and the inner-slot mask (one byte each, e_x lowest), where
// the inner children and the leaves' triangles start, a meta byte per slot (Rust's `meta`),
// and 8-bit boxes: words 0-5 of q hold the minima (x slots 0-3, x 4-7, y 0-3, ...), words
// 6-11 the maxima.
struct CwNode {
    p: vec3<u32>,
    e_imask: u32,
    child_base: u32,
    tri_base: u32,
    slot_meta: vec2<u32>,
    q: array<vec4<u32>, 3>,
}

struct KdNode {
    data: u32,
    flags: u32,
}

struct OctNode {
    min: vec3<f32>,
    index: u32,
    max: vec3<f32>,
    count: u32,
}

// What a structure's kernel needs besides its arrays.
struct StructureInfo {
    lo: vec3<f32>,
    node_count: u32,
    hi: vec3<f32>,
    zero: u32,
    res: vec3<u32>,
    root: u32,
    cell_size: vec3<f32>,
    count_bits: u32,
    inv_cell_size: vec3<f32>,
    pad3: u32,
}

// A batch: how many queries, which kind, and the image size for camera rays.
struct Query {
    count: u32,
    any_hit: u32,
    width: u32,
    height: u32,
}

// The pinhole camera of crates/core/src/render/camera.rs, in f32: the ray through pixel (i, j)
// has direction forward + sx·right + sy·up, sx = (2i + 1)·sx_scale - sx_bias,
// sy = sy_bias - (2j + 1)·sy_scale (not normalised: no division or square root to round).
struct Camera {
    eye: vec3<f32>,
    sx_scale: f32,
    forward: vec3<f32>,
    sx_bias: f32,
    right: vec3<f32>,
    sy_scale: f32,
    up: vec3<f32>,
    sy_bias: f32,
}

// The work of one query: nodes (or cells) visited and primitives tested, as the CPU counts
// them, and (BVH kernels; 0 elsewhere) the bytes of nodes read and the fetches that wait on the
// one before.
struct Counters {
    visited: u32,
    tested: u32,
    node_bytes: u32,
    steps: u32,
}

// A closest point: the point and the mesh id of its triangle (MISS for an empty mesh).
struct PointResult {
    point: vec3<f32>,
    prim: u32,
}

// Every structure: triangles (in the structure's order), their mesh ids, its StructureInfo.
@group(0) @binding(0) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(1) var<storage, read> ids: array<u32>;
@group(0) @binding(4) var<uniform> info: StructureInfo;

// The running state of one query: the best hit so far (a slot into `triangles`) and the work.
var<private> best_t: f32;
var<private> best_slot: u32;
var<private> best_uv: vec2<f32>;
var<private> visited: u32;
var<private> tested: u32;
var<private> node_bytes: u32;
var<private> steps: u32;

fn begin_query(t_max: f32) {
    best_t = t_max;
    best_slot = MISS;
    best_uv = vec2<f32>(0.0);
    visited = 0u;
    tested = 0u;
    node_bytes = 0u;
    steps = 0u;
}

fn counters_now() -> Counters {
    return Counters(visited, tested, node_bytes, steps);
}

// The answer, with the triangle reported by its mesh id.
fn query_hit() -> Hit {
    if (best_slot == MISS) {
        return Hit(0.0, MISS, 0.0, 0.0);
    }
    return Hit(best_t, ids[best_slot], best_uv.x, best_uv.y);
}

// Rays the structures answer: a non-zero direction (the host turns non-finite input into
// rays with a zero direction).
fn ray_valid(ray: Ray) -> bool {
    return any(ray.dir != vec3<f32>(0.0));
}

// 1 / d, with 1 on zero components (the slab test handles those by comparison).
fn inverse_dir(d: vec3<f32>) -> vec3<f32> {
    return 1.0 / select(d, vec3<f32>(1.0), d == vec3<f32>(0.0));
}

const MISS: u32 = 0xffffffffu;
// Where squared distances saturate (f32::MAX).
const F32_MAX: f32 = 3.4028235e38;
// 1 + 2·γ(3): see SLAB_EXIT_WIDEN in crates/core/src/geometry/mod.rs.
const SLAB_EXIT_WIDEN: f32 = 1.0000004;

// Slab test clipped to [t_min, t_max]; returns (enter, exit), a miss when enter > exit.
// Shaders may not rely on IEEE infinities and NaN, so an axis with a zero direction component
// is handled by comparison, with the CPU's semantics: no constraint for an origin inside or on
// the slab, a miss outside.
fn slab(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, d: vec3<f32>, inv: vec3<f32>, t_min: f32, t_max: f32) -> vec2<f32> {
    // Branch-free (selects, no early return): the per-axis loop with an early return that
    // this replaced gave lane-dependent answers on lavapipe inside the octree's traversal.
    let zero = d == vec3<f32>(0.0);
    let negative = d < vec3<f32>(0.0);
    let near = select(lo, hi, negative);
    let far = select(hi, lo, negative);
    let t_near = select((near - o) * inv, vec3<f32>(t_min), zero);
    let t_far = select((far - o) * inv * SLAB_EXIT_WIDEN, vec3<f32>(t_max), zero);
    let enter = max(max(t_min, t_near.x), max(t_near.y, t_near.z));
    let exit = min(min(t_max, t_far.x), min(t_far.y, t_far.z));
    let outside = zero & ((o < lo) | (o > hi));
    return select(vec2<f32>(enter, exit), vec2<f32>(1.0, 0.0), any(outside));
}

// Closest point on a triangle (Ericson, Real-Time Collision Detection, §5.1.5), the CPU's
// Triangle::closest_point operation for operation.
fn closest_on_triangle(tri: Triangle, p: vec3<f32>) -> vec3<f32> {
    let a = tri.v0;
    let b = tri.v1;
    let c = tri.v2;
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if (d1 <= 0.0 && d2 <= 0.0) {
        return a;
    }
    let bp = p - b;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if (d3 >= 0.0 && d4 <= d3) {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if (d6 >= 0.0 && d5 <= d6) {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

// Squared distance from p to a box (0 inside).
fn box_distance_squared(lo: vec3<f32>, hi: vec3<f32>, p: vec3<f32>) -> f32 {
    let d = max(max(lo - p, p - hi), vec3<f32>(0.0));
    return min(dot(d, d), F32_MAX);
}
