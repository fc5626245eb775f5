// Entry point: the rays of a pinhole camera, generated on the device, one invocation per pixel
// (row 0 at the top, pixel index y · width + x); writes the hit and the counters per pixel.
// Needs a structure file.

@group(1) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(1) var<storage, read_write> hits: array<Hit>;
@group(1) @binding(2) var<storage, read_write> counters: array<Counters>;
@group(1) @binding(3) var<uniform> query: Query;

// The ray through the centre of pixel (x, y): see Camera in common.wgsl.
fn camera_ray(x: u32, y: u32) -> Ray {
    let sx = f32(2u * x + 1u) * camera.sx_scale - camera.sx_bias;
    let sy = camera.sy_bias - f32(2u * y + 1u) * camera.sy_scale;
    let d = camera.forward + camera.right * sx + camera.up * sy;
    return Ray(camera.eye, 0.0, d, 3.4028235e38);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= query.width || gid.y >= query.height) {
        return;
    }
    let i = gid.y * query.width + gid.x;
    hits[i] = trace_ray(camera_ray(gid.x, gid.y), query.any_hit != 0u);
    counters[i] = counters_now();
}
