// Closest point on the mesh through the BVH2: the CPU's BvhAccel::closest_point_with step for
// step (nearer child first by squared box distance, pruned by the best squared distance).
// Needs bvh.wgsl before it. Squared distances saturate at the largest f32 (as on the CPU), so
// that a point too far away to square still finds a triangle; until one is found (best ==
// MISS) every box is entered, as the CPU's infinite initial bound does.

fn closest_point(p: vec3<f32>) -> PointResult {
    visited = 0u;
    tested = 0u;
    node_bytes = 0u;
    steps = 0u;
    var best_d2 = F32_MAX;
    var best = MISS;
    var best_point = vec3<f32>(0.0);
    if (info.node_count == 0u) {
        return PointResult(best_point, MISS);
    }
    var stack: array<vec2<u32>, BVH_STACK>;
    var sp = 0u;
    var current = 0u;
    var walking = true;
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
                let q = closest_on_triangle(triangles[node.index + k], p);
                let e = q - p;
                let d2 = min(dot(e, e), F32_MAX);
                if (best == MISS || d2 < best_d2) {
                    best_d2 = d2;
                    best = node.index + k;
                    best_point = q;
                }
            }
        } else {
            let left = current + 1u;
            let right = node.index;
            node_bytes += 64u;
            let dl = box_distance_squared(nodes[left].min, nodes[left].max, p);
            let dr = box_distance_squared(nodes[right].min, nodes[right].max, p);
            let left_first = dl <= dr;
            let near = select(right, left, left_first);
            let near_d = select(dr, dl, left_first);
            let far = select(left, right, left_first);
            let far_d = select(dl, dr, left_first);
            if ((best == MISS || far_d < best_d2) && sp < BVH_STACK) {
                stack[sp] = vec2<u32>(far, bitcast<u32>(far_d));
                sp += 1u;
            }
            if (best == MISS || near_d < best_d2) {
                current = near;
                descend = true;
            }
        }
        if (!descend) {
            walking = false;
            while (sp > 0u) {
                sp -= 1u;
                let entry = stack[sp];
                if (best == MISS || bitcast<f32>(entry.y) < best_d2) {
                    current = entry.x;
                    walking = true;
                    break;
                }
            }
        }
    }
    if (best == MISS) {
        return PointResult(best_point, MISS);
    }
    return PointResult(best_point, ids[best]);
}
