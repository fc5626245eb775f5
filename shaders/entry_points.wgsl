// Entry point: closest point on the mesh for a batch of points (xyz, w unused), one invocation
// per point. Needs a structure file with `closest_point` (bvh_points.wgsl).

@group(1) @binding(0) var<storage, read> points: array<vec4<f32>>;
@group(1) @binding(1) var<storage, read_write> results: array<PointResult>;
@group(1) @binding(2) var<storage, read_write> counters: array<Counters>;
@group(1) @binding(3) var<uniform> query: Query;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= query.count) {
        return;
    }
    results[i] = closest_point(points[i].xyz);
    counters[i] = counters_now();
}
