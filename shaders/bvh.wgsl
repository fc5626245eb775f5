// Closest hit and any hit on the flat BVH2 (crates/core/src/accel/bvh/layout/node.rs): the CPU's
// traversal (bvh/traverse/binary.rs) step for step, nearer child first by entry distance, far child pushed
// with its entry and skipped once beyond the best hit. Triangles are in leaf order.

@group(0) @binding(2) var<storage, read> nodes: array<BvhNode>;

const BVH_STACK: u32 = 64u;

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    begin_query(ray.t_max);
    if (info.node_count == 0u || !ray_valid(ray)) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    let inv = inverse_dir(d);
    begin_ray(d);
    var stack: array<vec2<u32>, BVH_STACK>;
    var sp = 0u;
    var current = 0u;
    let root = slab(nodes[0].min, nodes[0].max, o, d, inv, ray.t_min, best_t);
    node_bytes = 32u;
    steps = 1u;
    var walking = root.x <= root.y;
    while (walking) {
        let node = nodes[current];
        visited += 1u;
        // The node, then its children's boxes (inner) or its triangles (leaf).
        node_bytes += 32u;
        steps += 2u;
        var descend = false;
        if (node.count > 0u) {
            for (var k = 0u; k < node.count; k++) {
                tested += 1u;
                let h = intersect_triangle(triangles[node.index + k], o, d, ray.t_min, best_t);
                if (h.w != 0.0) {
                    best_t = h.x;
                    best_slot = node.index + k;
                    best_uv = h.yz;
                    if (any_hit) {
                        break;
                    }
                }
            }
            if (any_hit && best_slot != MISS) {
                break;
            }
        } else {
            let left = current + 1u;
            let right = node.index;
            node_bytes += 64u;
            let l = slab(nodes[left].min, nodes[left].max, o, d, inv, ray.t_min, best_t);
            let r = slab(nodes[right].min, nodes[right].max, o, d, inv, ray.t_min, best_t);
            let hit_l = l.x <= l.y;
            let hit_r = r.x <= r.y;
            if (hit_l && hit_r) {
                let left_first = l.x <= r.x;
                let far = select(left, right, left_first);
                let far_t = select(l.x, r.x, left_first);
                if (sp < BVH_STACK) {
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
    return query_hit();
}
