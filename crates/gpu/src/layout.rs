//! Structs shared with the WGSL kernels. Each has a twin in `shaders/common.wgsl`; the tests
//! compare sizes and field offsets with naga's layout of the WGSL, so the two cannot drift.

use bytemuck::{Pod, Zeroable};
use rayscope_core::geometry::{Ray, Triangle};

pub use rayscope_core::accel::bvh::{BvhNode, CwNode, TwoBoxNode};
pub use rayscope_core::accel::kdtree::KdNode;
pub use rayscope_core::accel::octree::OctNode;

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
    /// Rays the CPU structures do not answer (non-finite input, zero direction) get a zero
    /// direction, which every kernel treats as a miss.
    fn from(r: &Ray) -> Self {
        let finite = |t: f32| if t.is_finite() { t } else { f32::MAX.copysign(t) };
        let dir = if r.is_valid() { r.direction.to_array() } else { [0.0; 3] };
        Self { origin: r.origin.to_array(), t_min: finite(r.t_min), dir, t_max: finite(r.t_max) }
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

/// What a structure's kernel needs besides its arrays (a uniform): the box (k-d tree, grid),
/// the node or cell count (0 for an empty mesh), and the grid's shape.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct StructureInfo {
    /// Box minimum.
    pub lo: [f32; 3],
    /// Nodes (or cells); 0 when there is nothing to traverse.
    pub node_count: u32,
    /// Box maximum.
    pub hi: [f32; 3],
    /// Always 0, but unknown to the shader compiler: the watertight kernel mixes it into its
    /// error-free arithmetic so that no algebraic simplification (`a - (a - b)` to `b`) undoes it.
    pub zero: u32,
    /// Grid cells per axis.
    pub res: [u32; 3],
    /// Two-box BVH: the root's child reference (the root is a leaf when the tree is one).
    pub root: u32,
    /// Grid cell width per axis.
    pub cell_size: [f32; 3],
    /// Two-box BVH: the low bits of a leaf reference that hold its count.
    pub count_bits: u32,
    /// `1 / cell_size`, 0 on a flat axis.
    pub inv_cell_size: [f32; 3],
    /// Padding.
    pub pad3: u32,
}

/// The work of one query, as the kernels count it: nodes (or grid cells) visited and
/// primitives tested as the CPU counts them, and, in the BVH kernels (0 in the others), the
/// bytes of nodes loaded and the loads that wait on the one before (a node's address is known
/// only once its parent is read; a leaf's triangles count as one).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct GpuCounters {
    /// Nodes (or cells) visited.
    pub visited: u32,
    /// Primitives tested.
    pub tested: u32,
    /// Bytes of nodes loaded.
    pub node_bytes: u32,
    /// Dependent loads.
    pub steps: u32,
}

/// One batch (a uniform): its size, its kind, and the image size for camera rays.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Query {
    /// Queries in the batch.
    pub count: u32,
    /// Nonzero for any-hit queries.
    pub any_hit: u32,
    /// Image width (camera rays).
    pub width: u32,
    /// Image height (camera rays).
    pub height: u32,
}

/// The pinhole camera in f32 (a uniform); see `rayscope_core::render::PixelCamera`, whose
/// formula the camera kernel repeats.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuCamera {
    /// Eye point.
    pub eye: [f32; 3],
    /// `sx = (2i + 1)·sx_scale - sx_bias`.
    pub sx_scale: f32,
    /// View direction.
    pub forward: [f32; 3],
    /// See `sx_scale`.
    pub sx_bias: f32,
    /// Right vector.
    pub right: [f32; 3],
    /// `sy = sy_bias - (2j + 1)·sy_scale`.
    pub sy_scale: f32,
    /// Up vector of the image plane.
    pub up: [f32; 3],
    /// See `sy_scale`.
    pub sy_bias: f32,
}

/// A closest point and the mesh id of its triangle (`u32::MAX` for none).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuPointResult {
    /// The point.
    pub point: [f32; 3],
    /// Mesh primitive index.
    pub prim: u32,
}

const _: () = assert!(size_of::<GpuRay>() == 32 && size_of::<GpuHit>() == 16 && size_of::<GpuTriangle>() == 48);
const _: () = assert!(size_of::<BvhNode>() == 32 && size_of::<KdNode>() == 8 && size_of::<OctNode>() == 32);
const _: () = assert!(size_of::<TwoBoxNode>() == 64 && size_of::<CwNode>() == 80 && size_of::<GpuCounters>() == 16);
// The WGSL twin reads the exponents and the mask as one word, and both box arrays as `q`.
const _: () = assert!(std::mem::offset_of!(CwNode, imask) == std::mem::offset_of!(CwNode, e) + 3);
const _: () = assert!(std::mem::offset_of!(CwNode, qhi) == std::mem::offset_of!(CwNode, qlo) + 24);
const _: () = assert!(size_of::<StructureInfo>() == 80 && size_of::<Query>() == 16 && size_of::<GpuCamera>() == 64);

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
            "TwoBoxNode",
            size_of::<TwoBoxNode>(),
            vec![
                ("a_lo", offset_of!(TwoBoxNode, a_lo)),
                ("a_ref", offset_of!(TwoBoxNode, a_ref)),
                ("a_hi", offset_of!(TwoBoxNode, a_hi)),
                ("b_ref", offset_of!(TwoBoxNode, b_ref)),
                ("b_lo", offset_of!(TwoBoxNode, b_lo)),
                ("b_hi", offset_of!(TwoBoxNode, b_hi)),
            ],
        ),
        (
            "CwNode",
            size_of::<CwNode>(),
            vec![
                ("p", offset_of!(CwNode, p)),
                ("e_imask", offset_of!(CwNode, e)),
                ("child_base", offset_of!(CwNode, child_base)),
                ("tri_base", offset_of!(CwNode, tri_base)),
                ("slot_meta", offset_of!(CwNode, meta)),
                ("q", offset_of!(CwNode, qlo)),
            ],
        ),
        (
            "Counters",
            size_of::<GpuCounters>(),
            vec![
                ("visited", offset_of!(GpuCounters, visited)),
                ("tested", offset_of!(GpuCounters, tested)),
                ("node_bytes", offset_of!(GpuCounters, node_bytes)),
                ("steps", offset_of!(GpuCounters, steps)),
            ],
        ),
        ("KdNode", size_of::<KdNode>(), vec![("data", offset_of!(KdNode, data)), ("flags", offset_of!(KdNode, flags))]),
        (
            "OctNode",
            size_of::<OctNode>(),
            vec![
                ("min", offset_of!(OctNode, min)),
                ("index", offset_of!(OctNode, index)),
                ("max", offset_of!(OctNode, max)),
                ("count", offset_of!(OctNode, count)),
            ],
        ),
        (
            "StructureInfo",
            size_of::<StructureInfo>(),
            vec![
                ("lo", offset_of!(StructureInfo, lo)),
                ("node_count", offset_of!(StructureInfo, node_count)),
                ("hi", offset_of!(StructureInfo, hi)),
                ("res", offset_of!(StructureInfo, res)),
                ("root", offset_of!(StructureInfo, root)),
                ("cell_size", offset_of!(StructureInfo, cell_size)),
                ("count_bits", offset_of!(StructureInfo, count_bits)),
                ("inv_cell_size", offset_of!(StructureInfo, inv_cell_size)),
            ],
        ),
        (
            "Query",
            size_of::<Query>(),
            vec![
                ("count", offset_of!(Query, count)),
                ("any_hit", offset_of!(Query, any_hit)),
                ("width", offset_of!(Query, width)),
                ("height", offset_of!(Query, height)),
            ],
        ),
        (
            "Camera",
            size_of::<GpuCamera>(),
            vec![
                ("eye", offset_of!(GpuCamera, eye)),
                ("sx_scale", offset_of!(GpuCamera, sx_scale)),
                ("forward", offset_of!(GpuCamera, forward)),
                ("sx_bias", offset_of!(GpuCamera, sx_bias)),
                ("right", offset_of!(GpuCamera, right)),
                ("sy_scale", offset_of!(GpuCamera, sy_scale)),
                ("up", offset_of!(GpuCamera, up)),
                ("sy_bias", offset_of!(GpuCamera, sy_bias)),
            ],
        ),
        (
            "PointResult",
            size_of::<GpuPointResult>(),
            vec![("point", offset_of!(GpuPointResult, point)), ("prim", offset_of!(GpuPointResult, prim))],
        ),
    ]
}

/// A constant's value as Rust holds it, for the test against the WGSL's declaration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConstValue {
    /// A `u32` constant.
    U32(u32),
    /// An `f32` constant (compared bit for bit).
    F32(f32),
}

/// Every constant the kernels share with Rust, by its WGSL name (declared in `shaders/`):
/// stack depths, node tags and the miss marker, which the test compares with naga's reading of
/// the kernels so that a change on one side cannot go unnoticed.
pub fn rust_constants() -> Vec<(&'static str, ConstValue)> {
    use ConstValue::{F32, U32};
    use rayscope_core::accel::{bvh, kdtree, octree};
    vec![
        ("BVH_STACK", U32(bvh::MAX_DEPTH as u32)),
        ("KD_STACK", U32(kdtree::TRAVERSAL_STACK as u32)),
        ("KD_LEAF", U32(kdtree::KdNode::LEAF)),
        ("OCT_STACK", U32(octree::TRAVERSAL_STACK as u32)),
        ("INNER", U32(OctNode::INNER)),
        ("TWO_BOX_LEAF", U32(bvh::TWO_BOX_LEAF)),
        ("CW_STACK", U32(bvh::CW_STACK as u32)),
        ("MISS", U32(u32::MAX)),
        ("F32_MAX", F32(f32::MAX)),
        ("NEVER", F32(f32::MAX)),
        ("SLAB_EXIT_WIDEN", F32(rayscope_core::geometry::SLAB_EXIT_WIDEN)),
    ]
}
