//! Group 0 of each structure's kernels: the buffers its upload makes, by binding. Each kind
//! has its own list, so a new device layout is one more list and one more structure file, not
//! a change to every kernel. `common.wgsl` declares the bindings every kind has (triangles,
//! their ids, the info uniform); each structure's file its nodes, and the space partitions'
//! `candidates.wgsl` their leaf references. The tests compare every kernel's group-0
//! variables, as naga reads them, with these lists.

use crate::shaders::{Family, GpuLayout};

/// One binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    /// Its number in `@binding(n)`.
    pub binding: u32,
    /// The WGSL variable bound there.
    pub name: &'static str,
    /// A uniform buffer (else a read-only storage buffer).
    pub uniform: bool,
}

const fn storage(binding: u32, name: &'static str) -> Binding {
    Binding { binding, name, uniform: false }
}

const TRIANGLES: Binding = storage(0, "triangles");
const IDS: Binding = storage(1, "ids");
const REFS: Binding = storage(3, "refs");
const INFO: Binding = Binding { binding: 4, name: "info", uniform: true };

/// Group 0 of the kernels of `kind` with its nodes in `layout` (a BVH's; the other kinds have
/// one layout), in the order [`crate::structure::GpuStructure`] holds the buffers. Empty for
/// brute force, which has no kernels.
pub fn group0(kind: Family, layout: GpuLayout) -> &'static [Binding] {
    match (kind, layout) {
        (Family::Bvh, GpuLayout::Bvh2) => const { &[TRIANGLES, IDS, storage(2, "nodes"), INFO] },
        (Family::Bvh, GpuLayout::Bvh2x) => const { &[TRIANGLES, IDS, storage(2, "two_box_nodes"), INFO] },
        (Family::Bvh, GpuLayout::Cwbvh) => const { &[TRIANGLES, IDS, storage(2, "cw_nodes"), INFO] },
        (Family::KdTree, _) => const { &[TRIANGLES, IDS, storage(2, "kd_nodes"), REFS, INFO] },
        (Family::Grid, _) => const { &[TRIANGLES, IDS, storage(2, "cell_start"), REFS, INFO] },
        (Family::Octree, _) => const { &[TRIANGLES, IDS, storage(2, "oct_nodes"), REFS, INFO] },
        (Family::Brute, _) => &[],
    }
}

/// The layout a kind's kernels are keyed by: a BVH's own, [`GpuLayout::Bvh2`] for the kinds
/// that have only one.
pub fn layout_of(kind: Family, layout: GpuLayout) -> GpuLayout {
    if kind == Family::Bvh { layout } else { GpuLayout::Bvh2 }
}
