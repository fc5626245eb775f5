// Closest hit and any hit on the two-box BVH2 (crates/core/src/accel/bvh/layout/two_box.rs; Aila &
// Laine 2009): each node holds both children's boxes and references, so one 64-byte fetch
// decides both children. The decisions are bvh.wgsl's and the CPU twin's (bvh/traverse/two_box.rs):
// nearer child first, ties to the first, the far one pushed with its entry and skipped once
// beyond the best hit. The root's box and reference are in `info`.

@group(0) @binding(2) var<storage, read> two_box_nodes: array<TwoBoxNode>;

const BVH_STACK: u32 = 64u;
const TWO_BOX_LEAF: u32 = 0x80000000u;

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    begin_query(ray.t_max);
    if (info.node_count == 0u || !ray_valid(ray)) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    let inv = inverse_dir(d);
    begin_ray(d);
    let count_mask = (1u << info.count_bits) - 1u;
    var stack: array<vec2<u32>, BVH_STACK>;
    var sp = 0u;
    var current = info.root;
    let root = slab(info.lo, info.hi, o, d, inv, ray.t_min, best_t);
    var walking = root.x <= root.y;
    while (walking) {
        visited += 1u;
        // One fetch: the node (inner) or the leaf's triangles.
        steps += 1u;
        var descend = false;
        if ((current & TWO_BOX_LEAF) != 0u) {
            let first = (current & ~TWO_BOX_LEAF) >> info.count_bits;
            let count = current & count_mask;
            for (var k = 0u; k < count; k++) {
                tested += 1u;
                let h = intersect_triangle(triangles[first + k], o, d, ray.t_min, best_t);
                if (h.w != 0.0) {
                    best_t = h.x;
                    best_slot = first + k;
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
            let node = two_box_nodes[current];
            node_bytes += 64u;
            let l = slab(node.a_lo, node.a_hi, o, d, inv, ray.t_min, best_t);
            let r = slab(node.b_lo, node.b_hi, o, d, inv, ray.t_min, best_t);
            let hit_l = l.x <= l.y;
            let hit_r = r.x <= r.y;
            if (hit_l && hit_r) {
                let left_first = l.x <= r.x;
                let far = select(node.a_ref, node.b_ref, left_first);
                let far_t = select(l.x, r.x, left_first);
                if (sp < BVH_STACK) {
                    stack[sp] = vec2<u32>(far, bitcast<u32>(far_t));
                    sp += 1u;
                }
                current = select(node.b_ref, node.a_ref, left_first);
                descend = true;
            } else if (hit_l) {
                current = node.a_ref;
                descend = true;
            } else if (hit_r) {
                current = node.b_ref;
                descend = true;
            }
        }
        if (!descend) {
            // Pop the next child whose box starts before the best hit.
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
