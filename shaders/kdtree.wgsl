// Closest hit and any hit on the k-d tree (crates/core/src/accel/kdtree/traverse.rs, step for
// step): front to back with a stack of (node, t_near, t_far); a hit inside the current leaf's
// interval ends the walk. Needs candidates.wgsl.

@group(0) @binding(2) var<storage, read> kd_nodes: array<KdNode>;

struct KdEntry {
    node: u32,
    near: f32,
    far: f32,
}

// crates/core/src/accel/kdtree: TRAVERSAL_STACK and KdNode::LEAF (tests/gpu.rs checks both).
const KD_STACK: u32 = 64u;
const KD_LEAF: u32 = 3u;

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    let root = begin_partition(ray);
    if (root.x > root.y) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    var t_near = root.x;
    var t_far = root.y;
    var stack: array<KdEntry, KD_STACK>;
    var sp = 0u;
    var index = 0u;
    loop {
        let node = kd_nodes[index];
        visited += 1u;
        let axis = node.flags & 3u;
        if (axis != KD_LEAF) {
            let oa = o[axis];
            let da = d[axis];
            let split = bitcast<f32>(node.data);
            let below_first = oa < split || (oa == split && da <= 0.0);
            let above = node.flags >> 2u;
            let first = select(above, index + 1u, below_first);
            let second = select(index + 1u, above, below_first);
            if (da == 0.0) {
                // Parallel to the plane: only the origin's side is ever crossed.
                index = first;
            } else {
                let t_plane = (split - oa) / da;
                if (t_plane == 0.0 && t_near <= 0.0) {
                    // Starts in the plane: triangles in it may lie on the other side.
                    if (sp < KD_STACK) {
                        stack[sp] = KdEntry(first, t_near, t_far);
                        sp += 1u;
                    }
                    index = second;
                    t_far = t_near;
                } else if (t_plane > t_far || t_plane <= 0.0) {
                    index = first;
                } else if (t_plane < t_near) {
                    index = second;
                } else {
                    if (sp < KD_STACK) {
                        stack[sp] = KdEntry(second, t_plane, t_far);
                        sp += 1u;
                    }
                    index = first;
                    t_far = t_plane;
                }
            }
            continue;
        }
        test_refs(node.data, node.flags >> 2u, o, d, ray.t_min, any_hit);
        if (best_slot != MISS && (any_hit || best_t <= t_far)) {
            break;
        }
        // Next stretch of the ray.
        var next = false;
        while (sp > 0u) {
            sp -= 1u;
            let e = stack[sp];
            if (e.near <= best_t) {
                index = e.node;
                t_near = e.near;
                t_far = e.far;
                next = true;
                break;
            }
        }
        if (!next) {
            break;
        }
    }
    return query_hit();
}
