//! The WGSL kernels of `shaders/`, assembled and validated.
//!
//! WGSL has no `#include`: a kernel is `common.wgsl`, then the triangle test's file, then
//! `candidates.wgsl` for the space partitions, then the structure's traversal file, then an
//! entry-point file.

pub use rayscope_core::select::{Family, TriangleTest};

/// Which batch a kernel answers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Entry {
    /// Rays from a buffer.
    Rays,
    /// Pinhole camera rays generated on the device.
    Camera,
    /// Closest points (BVH only).
    Points,
}

/// How a BVH lies in device memory (the kernels differ, the answers do not).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum GpuLayout {
    /// The binary tree's 32-byte nodes as built: a node, then its children's nodes.
    #[default]
    Bvh2,
    /// Two-box nodes (`rayscope_core::accel::bvh::TwoBoxBvh`, 64 bytes): both children's boxes
    /// in one fetch. Rays only: closest points stay on `Bvh2`.
    Bvh2x,
    /// Compressed eight-wide nodes (`rayscope_core::accel::bvh::CwBvh`, 80 bytes): eight
    /// quantized child boxes in one fetch. Rays only.
    Cwbvh,
}

impl GpuLayout {
    /// Every layout.
    pub const ALL: [GpuLayout; 3] = [GpuLayout::Bvh2, GpuLayout::Bvh2x, GpuLayout::Cwbvh];

    /// The name the CLI and the reports use.
    pub fn name(self) -> &'static str {
        match self {
            GpuLayout::Bvh2 => "bvh2",
            GpuLayout::Bvh2x => "bvh2x",
            GpuLayout::Cwbvh => "cwbvh",
        }
    }
}

/// Every structure family with kernels (one kernel per family and entry: the builders of a
/// family share its layout).
pub const STRUCTURES: [Family; 4] = [Family::Bvh, Family::KdTree, Family::Grid, Family::Octree];
/// Every entry point.
pub const ENTRIES: [Entry; 3] = [Entry::Rays, Entry::Camera, Entry::Points];

const COMMON: &str = include_str!("../../../shaders/common.wgsl");
const TRIANGLE_MT: &str = include_str!("../../../shaders/triangle_mt.wgsl");
const TRIANGLE_WATERTIGHT: &str = include_str!("../../../shaders/triangle_watertight.wgsl");
const CANDIDATES: &str = include_str!("../../../shaders/candidates.wgsl");
const BVH: &str = include_str!("../../../shaders/bvh.wgsl");
const BVH2X: &str = include_str!("../../../shaders/bvh2x.wgsl");
const CWBVH: &str = include_str!("../../../shaders/cwbvh.wgsl");
const BVH_POINTS: &str = include_str!("../../../shaders/bvh_points.wgsl");
const KDTREE: &str = include_str!("../../../shaders/kdtree.wgsl");
const GRID: &str = include_str!("../../../shaders/grid.wgsl");
const OCTREE: &str = include_str!("../../../shaders/octree.wgsl");
const ENTRY_RAYS: &str = include_str!("../../../shaders/entry_rays.wgsl");
const ENTRY_CAMERA: &str = include_str!("../../../shaders/entry_camera.wgsl");
const ENTRY_POINTS: &str = include_str!("../../../shaders/entry_points.wgsl");

/// Every `.wgsl` file, by name, as written (for validation and reports).
pub const FILES: [(&str, &str); 14] = [
    ("common.wgsl", COMMON),
    ("triangle_mt.wgsl", TRIANGLE_MT),
    ("triangle_watertight.wgsl", TRIANGLE_WATERTIGHT),
    ("candidates.wgsl", CANDIDATES),
    ("bvh.wgsl", BVH),
    ("bvh2x.wgsl", BVH2X),
    ("cwbvh.wgsl", CWBVH),
    ("bvh_points.wgsl", BVH_POINTS),
    ("kdtree.wgsl", KDTREE),
    ("grid.wgsl", GRID),
    ("octree.wgsl", OCTREE),
    ("entry_rays.wgsl", ENTRY_RAYS),
    ("entry_camera.wgsl", ENTRY_CAMERA),
    ("entry_points.wgsl", ENTRY_POINTS),
];

/// The kernel for a structure, its device layout (BVH only: ignored for the others), an entry
/// point and a triangle test, or `None` where that combination does not exist (closest points
/// are a kernel of the binary BVH layout only, and test no ray).
pub fn kernel(kind: Family, layout: GpuLayout, entry: Entry, test: TriangleTest) -> Option<(String, String)> {
    let layout = crate::bindings::layout_of(kind, layout);
    let (structure, parts): (&str, &[&str]) = match (kind, layout) {
        (Family::Bvh, GpuLayout::Bvh2) => ("bvh", &[BVH]),
        (Family::Bvh, GpuLayout::Bvh2x) => ("bvh2x", &[BVH2X]),
        (Family::Bvh, GpuLayout::Cwbvh) => ("cwbvh", &[CWBVH]),
        (Family::KdTree, _) => ("kdtree", &[CANDIDATES, KDTREE]),
        (Family::Grid, _) => ("grid", &[CANDIDATES, GRID]),
        (Family::Octree, _) => ("octree", &[CANDIDATES, OCTREE]),
        (Family::Brute, _) => return None,
    };
    let (name, tail): (&str, &[&str]) = match entry {
        Entry::Rays => ("rays", &[ENTRY_RAYS]),
        Entry::Camera => ("camera", &[ENTRY_CAMERA]),
        Entry::Points if structure == "bvh" => ("points", &[BVH_POINTS, ENTRY_POINTS]),
        Entry::Points => return None,
    };
    // Closest points test no ray: one kernel serves both tests.
    let test = if entry == Entry::Points { TriangleTest::default() } else { test };
    let triangle = match test {
        TriangleTest::MollerTrumbore => TRIANGLE_MT,
        TriangleTest::Watertight => TRIANGLE_WATERTIGHT,
    };
    let source = [&[COMMON, triangle][..], parts, tail].concat().join("\n");
    Some((format!("{structure}+{name}+{}", test.name()), source))
}

/// Every distinct kernel, by name (`structure+entry+test`), as compiled.
pub fn kernels() -> Vec<(String, String)> {
    let mut seen = std::collections::HashSet::new();
    let combos = STRUCTURES.iter().flat_map(|&k| {
        GpuLayout::ALL
            .into_iter()
            .flat_map(move |l| ENTRIES.iter().flat_map(move |&e| TriangleTest::ALL.map(|t| (k, l, e, t))))
    });
    combos.filter_map(|(k, l, e, t)| kernel(k, l, e, t)).filter(|(name, _)| seen.insert(name.clone())).collect()
}

/// Parse and validate WGSL with naga, returning the module or an annotated error.
pub fn validate(name: &str, source: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| e.emit_to_string_with_path(source, name))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| e.emit_to_string_with_path(source, name))?;
    Ok(module)
}
