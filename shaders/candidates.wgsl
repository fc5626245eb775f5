// Shared by the space partitions (k-d tree, grid, octree), whose leaves and cells list
// primitives by index and share them: the mailbox and the leaf test of
// crates/core/src/accel/candidates.rs, so the GPU tests and counts exactly what the CPU does.

@group(0) @binding(3) var<storage, read> refs: array<u32>;

// The last primitive tested in each of 16 direct-mapped slots.
var<private> mailbox: array<u32, 16>;

fn begin_candidates(t_max: f32) {
    begin_query(t_max);
    for (var k = 0u; k < 16u; k++) {
        mailbox[k] = MISS;
    }
}

// Start a query on a space partition: reset the state and clip the ray to the structure's box
// (StructureInfo lo, hi); returns (enter, exit), a miss (enter > exit) also for an empty
// structure or a ray the structures do not answer.
fn begin_partition(ray: Ray) -> vec2<f32> {
    begin_candidates(ray.t_max);
    if (info.node_count == 0u || !ray_valid(ray)) {
        return vec2<f32>(1.0, 0.0);
    }
    begin_ray(ray.dir);
    return slab(info.lo, info.hi, ray.origin, ray.dir, inverse_dir(ray.dir), ray.t_min, ray.t_max);
}

// Test refs[first .. first + count] not tested before; with `any_hit`, stop at the first hit.
fn test_refs(first: u32, count: u32, o: vec3<f32>, d: vec3<f32>, t_min: f32, any_hit: bool) {
    for (var k = 0u; k < count; k++) {
        let p = refs[first + k];
        let slot = p & 15u;
        if (mailbox[slot] == p) {
            continue;
        }
        mailbox[slot] = p;
        tested += 1u;
        let h = intersect_triangle(triangles[p], o, d, t_min, best_t);
        if (h.w != 0.0) {
            best_t = h.x;
            best_slot = p;
            best_uv = h.yz;
            if (any_hit) {
                return;
            }
        }
    }
}
