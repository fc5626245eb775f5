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
