// Entry point: a batch of arbitrary rays from a buffer, one invocation per ray; writes the hit
// and the counters (nodes or cells visited, primitives tested). Needs a structure file.

@group(1) @binding(0) var<storage, read> rays: array<Ray>;
@group(1) @binding(1) var<storage, read_write> hits: array<Hit>;
@group(1) @binding(2) var<storage, read_write> counters: array<Counters>;
@group(1) @binding(3) var<uniform> query: Query;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= query.count) {
        return;
    }
    hits[i] = trace_ray(rays[i], query.any_hit != 0u);
    counters[i] = counters_now();
}
