// Closest hit and any hit on the uniform grid (crates/core/src/accel/grid/walk.rs and
// traverse.rs, step for step): the 3D DDA of Amanatides & Woo 1987 from the cell where the ray
// enters the grid; a hit within the current cell ends the walk. `visited` counts cells walked.
// Needs candidates.wgsl.

@group(0) @binding(2) var<storage, read> cell_start: array<u32>;

// Stands in for +inf on axes the ray never steps along (shaders may not rely on infinities).
const NEVER: f32 = 3.4028235e38;

fn trace_ray(ray: Ray, any_hit: bool) -> Hit {
    let span = begin_partition(ray);
    if (span.x > span.y) {
        return query_hit();
    }
    let o = ray.origin;
    let d = ray.dir;
    let t_end = span.y;
    let res = vec3<i32>(info.res);
    let f = floor((o + span.x * d - info.lo) * info.inv_cell_size);
    var cell = vec3<i32>(clamp(f, vec3<f32>(0.0), vec3<f32>(info.res - 1u)));
    var step = vec3<i32>(0);
    var t_next = vec3<f32>(NEVER);
    var t_delta = vec3<f32>(NEVER);
    for (var a = 0u; a < 3u; a++) {
        // One cell on this axis: the slab test already confines the ray, never step.
        if (res[a] == 1 || d[a] == 0.0) {
            continue;
        }
        let size = info.cell_size[a];
        var boundary = info.lo[a] + f32(cell[a]) * size;
        step[a] = -1;
        if (d[a] > 0.0) {
            boundary = info.lo[a] + f32(cell[a] + 1) * size;
            step[a] = 1;
        }
        t_next[a] = (boundary - o[a]) / d[a];
        t_delta[a] = size / abs(d[a]);
    }
    var t = span.x;
    loop {
        var axis = 2u;
        if (t_next.x <= t_next.y && t_next.x <= t_next.z) {
            axis = 0u;
        } else if (t_next.y <= t_next.z) {
            axis = 1u;
        }
        let leave = t_next[axis];
        visited += 1u;
        let c = u32((cell.z * res.y + cell.y) * res.x + cell.x);
        let first = cell_start[c];
        test_refs(first, cell_start[c + 1u] - first, o, d, ray.t_min, any_hit);
        if (best_slot != MISS && (any_hit || best_t <= min(leave, t_end))) {
            break;
        }
        if (leave > t_end) {
            break;
        }
        cell[axis] += step[axis];
        if (cell[axis] < 0 || cell[axis] >= res[axis]) {
            break;
        }
        t = max(leave, t);
        t_next[axis] += t_delta[axis];
    }
    return query_hit();
}
