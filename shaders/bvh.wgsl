// Closest hit and any hit on the flat BVH2 (crates/core/src/accel/bvh/node.rs), one ray per
// invocation: the CPU's traversal (traverse.rs) step for step, nearer child first by entry
// distance, far child pushed with its entry and skipped once beyond the best hit. Counters
// record nodes visited and primitives tested per ray, as the CPU's do. Needs common.wgsl.

@group(0) @binding(0) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(1) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(2) var<storage, read> ids: array<u32>;
@group(0) @binding(3) var<storage, read> rays: array<Ray>;
@group(0) @binding(4) var<storage, read_write> hits: array<Hit>;
@group(0) @binding(5) var<storage, read_write> counters: array<vec2<u32>>;
@group(0) @binding(6) var<uniform> params: Params;

const STACK_SIZE: u32 = 64u;

@compute @workgroup_size(64)
fn trace(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.ray_count) {
        return;
    }
    let ray = rays[i];
    var result = Hit(0.0, MISS, 0.0, 0.0);
    var visited = 0u;
    var tested = 0u;
    let valid = params.node_count > 0u && any(ray.dir != vec3<f32>(0.0));
    let o = ray.origin;
    let d = ray.dir;
    let inv = 1.0 / select(d, vec3<f32>(1.0), d == vec3<f32>(0.0));
    var best_t = ray.t_max;
    var best = MISS;
    var best_uv = vec2<f32>(0.0);
    var stack: array<vec2<u32>, 64>;
    var sp = 0u;
    var current = 0u;
    var walking = false;
    if (valid) {
        let root = slab(nodes[0].min, nodes[0].max, o, d, inv, ray.t_min, best_t);
        walking = root.x <= root.y;
    }
    while (walking) {
        let node = nodes[current];
        visited += 1u;
        var descend = false;
        if (node.count > 0u) {
            for (var k = 0u; k < node.count; k++) {
                tested += 1u;
                let h = intersect_triangle(triangles[node.index + k], o, d, ray.t_min, best_t);
                if (h.w != 0.0) {
                    best_t = h.x;
                    best = node.index + k;
                    best_uv = h.yz;
                    if (params.any_hit != 0u) {
                        break;
                    }
                }
            }
            if (params.any_hit != 0u && best != MISS) {
                break;
            }
        } else {
            let left = current + 1u;
            let right = node.index;
            let l = slab(nodes[left].min, nodes[left].max, o, d, inv, ray.t_min, best_t);
            let r = slab(nodes[right].min, nodes[right].max, o, d, inv, ray.t_min, best_t);
            let hit_l = l.x <= l.y;
            let hit_r = r.x <= r.y;
            if (hit_l && hit_r) {
                let left_first = l.x <= r.x;
                let far = select(left, right, left_first);
                let far_t = select(l.x, r.x, left_first);
                if (sp < STACK_SIZE) {
                    stack[sp] = vec2<u32>(far, bitcast<u32>(far_t));
                    sp += 1u;
                }
                current = select(right, left, left_first);
                descend = true;
            } else if (hit_l) {
                current = left;
                descend = true;
            } else if (hit_r) {
                current = right;
                descend = true;
            }
        }
        if (!descend) {
            // Pop the next node whose box starts before the best hit.
            walking = false;
            while (sp > 0u) {
                sp -= 1u;
                let entry = stack[sp];
                if (bitcast<f32>(entry.y) <= best_t) {
                    current = entry.x;
                    walking = true;
                    break;
                }
            }
        }
    }
    if (best != MISS) {
        result = Hit(best_t, ids[best], best_uv.x, best_uv.y);
    }
    hits[i] = result;
    counters[i] = vec2<u32>(visited, tested);
}
