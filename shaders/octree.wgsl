// Closest hit and any hit on the octree (crates/core/src/accel/octree/traverse.rs, step for
// step): the children an inner node's ray crosses are visited nearest entry first (empty
// leaves never); a node entered beyond the best hit is skipped. Needs candidates.wgsl.

@group(0) @binding(2) var<storage, read> oct_nodes: array<OctNode>;

// crates/core/src/accel/octree: OctNode::INNER and TRAVERSAL_STACK (seven children waiting per
// level, 17 levels, and one); tests/gpu.rs checks both.
const INNER: u32 = 0xffffffffu;
const OCT_STACK: u32 = 120u;

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    // StructureInfo holds the root's box.
    let root = begin_partition(ray);
    if (root.x > root.y) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    let inv = inverse_dir(d);
    var stack: array<vec2<u32>, OCT_STACK>;
    stack[0] = vec2<u32>(0u, bitcast<u32>(root.x));
    var sp = 1u;
    var keys: array<f32, 8>;
    // Child ordering uses loops of fixed trip count: an insertion sort (a `while` nested in
    // the pop loop) gave lane-dependent answers on lavapipe, wrong for 1 ray in 5 of the flat
    // test scene, with the same code right for each ray alone.
    while (sp > 0u) {
        sp -= 1u;
        let entry = stack[sp];
        if (bitcast<f32>(entry.y) <= best_t) {
            let node = oct_nodes[entry.x];
            visited += 1u;
            if (node.count != INNER) {
                test_refs(node.index, node.count, o, d, ray.t_min, any_hit);
                if (any_hit && best_slot != MISS) {
                    break;
                }
            } else {
                // Children hit, pushed largest entry first so the nearest pops next; among
                // equal entries the lower octant is pushed first, as the CPU's insertion sort does.
                var hit = 0u;
                for (var c = 0u; c < 8u; c++) {
                    let child = oct_nodes[node.index + c];
                    let s = slab(child.min, child.max, o, d, inv, ray.t_min, best_t);
                    keys[c] = s.x;
                    // Empty leaves are never entered (as on the CPU).
                    hit |= select(0u, 1u << c, s.x <= s.y && child.count != 0u);
                }
                let n = countOneBits(hit);
                for (var k = 0u; k < n; k++) {
                    var pick = 8u;
                    for (var c = 0u; c < 8u; c++) {
                        let open = (hit >> c) & 1u;
                        if (open != 0u && (pick == 8u || keys[c] > keys[min(pick, 7u)])) {
                            pick = c;
                        }
                    }
                    hit &= ~(1u << pick);
                    if (sp < OCT_STACK) {
                        stack[sp] = vec2<u32>(node.index + pick, bitcast<u32>(keys[pick]));
                        sp += 1u;
                    }
                }
            }
        }
    }
    return query_hit();
}
