// Closest hit and any hit on the compressed eight-wide BVH (crates/core/src/accel/bvh/layout/cwbvh.rs;
// Ylitie, Karras & Laine 2017, Algorithm 1 without triangle postponing). A node group is
// (first inner child, bits of the children still to visit in the top byte | the parent's inner
// mask); a triangle group (first triangle, a bit per triangle hit). Children come in octant
// order: the slot of the ray's octant first. The walk is the CPU twin's (bvh/traverse/cwbvh.rs)
// step for step, so the answers and the counters are the same. The root's box is in `info`.

@group(0) @binding(2) var<storage, read> cw_nodes: array<CwNode>;

const CW_STACK: u32 = 64u;

fn byte_of(word: u32, k: u32) -> u32 {
    return (word >> (8u * k)) & 0xffu;
}

fn step_of(biased: u32) -> f32 {
    return bitcast<f32>(biased << 23u);
}

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    begin_query(ray.t_max);
    if (info.node_count == 0u || !ray_valid(ray)) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    let inv = inverse_dir(d);
    begin_ray(d);
    let root = slab(info.lo, info.hi, o, d, inv, ray.t_min, best_t);
    if (root.x > root.y) {
        return query_hit();
    }
    let inv_octant = 7u - (select(0u, 4u, d.x < 0.0) | select(0u, 2u, d.y < 0.0) | select(0u, 1u, d.z < 0.0));
    var stack: array<vec2<u32>, CW_STACK>;
    var sp = 0u;
    // The root alone, as the highest bit of a group.
    var group = vec2<u32>(0u, 0x80000000u);
    loop {
        var tris = vec2<u32>(0u, 0u);
        if ((group.y & 0xff000000u) != 0u) {
            let bit = firstLeadingBit(group.y);
            group.y &= ~(1u << bit);
            let slot = (bit - 24u) ^ inv_octant;
            let index = group.x + countOneBits(group.y & 0xffu & ((1u << slot) - 1u));
            if ((group.y & 0xff000000u) != 0u && sp < CW_STACK) {
                stack[sp] = group;
                sp += 1u;
            }
            var node = cw_nodes[index];
            visited += 1u;
            steps += 1u;
            node_bytes += 80u;
            let p = bitcast<vec3<f32>>(node.p);
            let e = node.e_imask;
            let step = vec3<f32>(step_of(e & 0xffu), step_of((e >> 8u) & 0xffu), step_of((e >> 16u) & 0xffu));
            let imask = e >> 24u;
            var inner = 0u;
            var leaves = 0u;
            for (var s = 0u; s < 8u; s++) {
                let w = s >> 2u;
                let k = s & 3u;
                let code = byte_of(node.slot_meta[w], k);
                if (code == 0u) {
                    continue;
                }
                let qlo = vec3<u32>(byte_of(node.q[0][w], k), byte_of(node.q[0][2u + w], k), byte_of(node.q[1][w], k));
                let qhi = vec3<u32>(byte_of(node.q[1][2u + w], k), byte_of(node.q[2][w], k), byte_of(node.q[2][2u + w], k));
                let t = slab(p + step * vec3<f32>(qlo), p + step * vec3<f32>(qhi), o, d, inv, ray.t_min, best_t);
                if (t.x > t.y) {
                    continue;
                }
                if ((imask & (1u << s)) != 0u) {
                    inner |= 1u << (24u + (s ^ inv_octant));
                } else {
                    leaves |= (code >> 5u) << (code & 31u);
                }
            }
            group = vec2<u32>(node.child_base, inner | imask);
            tris = vec2<u32>(node.tri_base, leaves);
        }
        while (tris.y != 0u) {
            let k = tris.x + countTrailingZeros(tris.y);
            tris.y &= tris.y - 1u;
            tested += 1u;
            let h = intersect_triangle(triangles[k], o, d, ray.t_min, best_t);
            if (h.w != 0.0) {
                best_t = h.x;
                best_slot = k;
                best_uv = h.yz;
                if (any_hit) {
                    return query_hit();
                }
            }
        }
        if ((group.y & 0xff000000u) == 0u) {
            if (sp == 0u) {
                break;
            }
            sp -= 1u;
            group = stack[sp];
        }
    }
    return query_hit();
}
