//! Structs shared with the WGSL kernels. Each has a twin in `shaders/common.wgsl`; the tests
//! compare sizes and field offsets with naga's layout of the WGSL, so the two cannot drift.

use bytemuck::{Pod, Zeroable};
use rayscope_core::geometry::{Ray, Triangle};

pub use rayscope_core::accel::bvh::BvhNode;

/// A ray. Infinite `t_max` is stored as `f32::MAX`: shaders may not rely on infinities.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRay {
    /// Origin.
    pub origin: [f32; 3],
    /// Smallest accepted t.
    pub t_min: f32,
    /// Direction.
    pub dir: [f32; 3],
    /// Largest accepted t.
    pub t_max: f32,
}

impl From<&Ray> for GpuRay {
    fn from(r: &Ray) -> Self {
        let finite = |t: f32| if t.is_finite() { t } else { f32::MAX.copysign(t) };
        Self {
            origin: r.origin.to_array(),
            t_min: finite(r.t_min),
            dir: r.direction.to_array(),
            t_max: finite(r.t_max),
        }
    }
}

/// A hit: `prim == u32::MAX` for a miss.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuHit {
    /// Distance.
    pub t: f32,
    /// Mesh primitive index, or `u32::MAX`.
    pub prim: u32,
    /// Barycentric u.
    pub u: f32,
    /// Barycentric v.
    pub v: f32,
}

/// A triangle; WGSL's `vec3<f32>` is 16-byte aligned, hence the padding.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    /// First corner.
    pub v0: [f32; 3],
    /// Padding.
    pub _pad0: f32,
    /// Second corner.
    pub v1: [f32; 3],
    /// Padding.
    pub _pad1: f32,
    /// Third corner.
    pub v2: [f32; 3],
    /// Padding.
    pub _pad2: f32,
}

impl From<&Triangle> for GpuTriangle {
    fn from(t: &Triangle) -> Self {
        Self { v0: t.v0.to_array(), v1: t.v1.to_array(), v2: t.v2.to_array(), ..Default::default() }
    }
}

/// Kernel parameters (a uniform).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Params {
    /// Rays in the batch.
    pub ray_count: u32,
    /// Nonzero for any-hit queries.
    pub any_hit: u32,
    /// Nodes of the BVH (0 for an empty mesh).
    pub node_count: u32,
    /// Padding to 16 bytes.
    pub pad: u32,
}

const _: () = assert!(size_of::<GpuRay>() == 32 && size_of::<GpuHit>() == 16 && size_of::<GpuTriangle>() == 48);
const _: () = assert!(size_of::<BvhNode>() == 32 && size_of::<Params>() == 16);

/// A shared struct as Rust lays it out: WGSL name, size, and (field, offset) pairs.
pub type StructLayout = (&'static str, usize, Vec<(&'static str, usize)>);

/// Every shared struct's Rust layout, for the test against naga's layout of the WGSL.
pub fn rust_layouts() -> Vec<StructLayout> {
    use std::mem::offset_of;
    vec![
        (
            "Ray",
            size_of::<GpuRay>(),
            vec![
                ("origin", offset_of!(GpuRay, origin)),
                ("t_min", offset_of!(GpuRay, t_min)),
                ("dir", offset_of!(GpuRay, dir)),
                ("t_max", offset_of!(GpuRay, t_max)),
            ],
        ),
        (
            "Hit",
            size_of::<GpuHit>(),
            vec![
                ("t", offset_of!(GpuHit, t)),
                ("prim", offset_of!(GpuHit, prim)),
                ("u", offset_of!(GpuHit, u)),
                ("v", offset_of!(GpuHit, v)),
            ],
        ),
        (
            "Triangle",
            size_of::<GpuTriangle>(),
            vec![
                ("v0", offset_of!(GpuTriangle, v0)),
                ("v1", offset_of!(GpuTriangle, v1)),
                ("v2", offset_of!(GpuTriangle, v2)),
            ],
        ),
        (
            "BvhNode",
            size_of::<BvhNode>(),
            vec![
                ("min", offset_of!(BvhNode, min)),
                ("index", offset_of!(BvhNode, index)),
                ("max", offset_of!(BvhNode, max)),
                ("count", offset_of!(BvhNode, count)),
            ],
        ),
        (
            "Params",
            size_of::<Params>(),
            vec![
                ("ray_count", offset_of!(Params, ray_count)),
                ("any_hit", offset_of!(Params, any_hit)),
                ("node_count", offset_of!(Params, node_count)),
                ("pad", offset_of!(Params, pad)),
            ],
        ),
    ]
}
