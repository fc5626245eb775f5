//! Top-down BVH construction: one work loop ([`build`]) and one split strategy per builder.
//!
//! The loop owns everything the strategies share: the leaf-or-split decision by the surface
//! area heuristic, the fallbacks for splits that fail, the depth guard, parallelism and the
//! final node layout. A strategy only reorders a node's `PrimRef`s and says where to cut.
//! Builders see primitive boxes only and split by box centres.

mod binned;
mod median;
mod primref;
mod sweep;
mod work;

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::{Bvh, MAX_DEPTH};
use crate::geometry::Aabb;
use primref::{NodeBounds, PrimRef};
use work::{Job, build_part, build_serial};

/// The BVH builders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
pub enum Builder {
    /// Binned SAH over [`BuildParams::bins`] buckets per axis (Wald 2007).
    #[default]
    BinnedSah,
    /// SAH evaluated at every primitive boundary of sorted centres (MacDonald & Booth 1990).
    SweepSah,
    /// Equal counts: split at the median centre of the longest axis.
    ObjectMedian,
    /// Split at the midpoint of the centre extent of the longest axis.
    SpatialMedian,
}

impl Builder {
    /// Every builder, in the order tables list them.
    pub const ALL: [Builder; 4] =
        [Builder::BinnedSah, Builder::SweepSah, Builder::ObjectMedian, Builder::SpatialMedian];

    /// The `--accel` name.
    pub fn label(self) -> &'static str {
        match self {
            Builder::BinnedSah => "bvh-sah",
            Builder::SweepSah => "bvh-sweep",
            Builder::ObjectMedian => "bvh-median",
            Builder::SpatialMedian => "bvh-midpoint",
        }
    }

    /// The builder with this `--accel` name.
    pub fn from_label(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|b| b.label() == name)
    }
}

/// Most buckets per axis the binned builder takes.
pub const MAX_BINS: usize = 64;

/// Largest leaf any builder makes: the wide layouts keep a leaf's primitive count in one
/// byte of the node (see [`crate::accel::bvh::WideNode::count`]), so their nodes fill four
/// cache lines. A leaf of hundreds of primitives is a list, not a tree.
pub const MAX_LEAF: usize = 255;

/// Build settings shared by every builder.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BuildParams {
    /// Which split strategy.
    pub builder: Builder,
    /// Buckets per axis for [`Builder::BinnedSah`] (2..=[`MAX_BINS`]).
    pub bins: usize,
    /// SAH cost of visiting an interior node.
    pub c_trav: f32,
    /// SAH cost of one primitive test.
    pub c_isect: f32,
    /// Binned SAH: evaluate the buckets of all three axes rather than only the axis of largest
    /// centre extent (pbrt's and Wald's choice). Three times the binning work for a tree a
    /// few percent cheaper by the SAH.
    pub all_axes: bool,
    /// Largest leaf (1..=[`MAX_LEAF`]): bigger nodes are split even when the SAH says a leaf
    /// is cheaper.
    pub max_leaf_size: usize,
    /// Primitives one leaf test takes at once: 1, or 4 for the packed leaves of the wide
    /// layouts (see [`super::leaf_packs`]), where a leaf of 1 to 4 costs one test. The SAH
    /// then counts a leaf's cost in tests, not primitives, as Embree's builders do for their
    /// four-triangle leaves (Wald et al., "Embree", SIGGRAPH 2014), so leaves fill their packs.
    pub leaf_lanes: usize,
    /// Build subtrees in parallel on rayon's pool. The tree is identical either way.
    pub parallel: bool,
}

impl Default for BuildParams {
    fn default() -> Self {
        Self {
            builder: Builder::BinnedSah,
            bins: 16,
            c_trav: 1.0,
            c_isect: 1.0,
            all_axes: true,
            max_leaf_size: 8,
            leaf_lanes: 1,
            parallel: true,
        }
    }
}

/// SAH cost of a node visit for the wide layouts' packed leaves (with `c_isect` 1 per
/// four-lane test): one thread on `dragon_202k.ply`, same rays, bvh8, 1.0 gave 11.5 / 2.5 /
/// 3.7 Mrays/s (primary / diffuse / random) and 2.0 gave 14.4 / 3.0 / 4.9; 3 and 4 were
/// within noise of 2.
pub const PACKED_C_TRAV: f32 = 2.0;

impl BuildParams {
    /// Leaf tests a leaf of `n` primitives costs ([`Self::leaf_lanes`] at a time).
    pub fn leaf_tests(&self, n: usize) -> usize {
        n.div_ceil(self.leaf_lanes.max(1))
    }

    /// Defaults with this builder.
    pub fn with_builder(builder: Builder) -> Self {
        Self { builder, ..Self::default() }
    }

    /// Buckets the binned builder uses per axis for a node of `n` primitives. A node of n
    /// primitives fills at most n buckets, and near the leaves the per-bucket work outweighs
    /// the per-primitive work: below 2B primitives, n/2 buckets (at least 4). Measured on the
    /// dragon (202k triangles): 6% faster for a SAH cost 0.006% higher. The bucket plot uses
    /// this too, so that it shows the planes the builder chose from.
    pub fn bins_for(&self, n: usize) -> usize {
        self.bins.min((n / 2).max(4))
    }
}

/// Below this depth a strategy's split is used; at and beyond it every node is split at the
/// object median, which halves the count each level. So no tree exceeds
/// `SAH_DEPTH_LIMIT + log2(N) + 1 <= MAX_DEPTH` levels for N < 2^31, and traversal stacks of
/// [`MAX_DEPTH`] entries never overflow, whatever the input (spirals, nested shells).
pub const SAH_DEPTH_LIMIT: usize = 32;
const _: () = assert!(SAH_DEPTH_LIMIT + 31 < MAX_DEPTH);

/// A strategy's answer: primitives `..mid` go left, and the bounds of both sides.
pub(super) struct Split {
    mid: usize,
    left: NodeBounds,
    right: NodeBounds,
}

impl Split {
    /// A cut at `mid` whose bounds are measured from the references.
    fn measured(refs: &[PrimRef], mid: usize) -> Self {
        Self { mid, left: NodeBounds::of(&refs[..mid]), right: NodeBounds::of(&refs[mid..]) }
    }
}

/// Build a BVH over primitives given by their boxes (all finite).
pub fn build(boxes: &[Aabb], params: &BuildParams) -> Bvh {
    build_with(boxes.len(), |i| boxes[i], params)
}

/// Build a BVH over `n` primitives whose boxes (all finite) `bounds_of` gives by index:
/// measured straight into the builder's working set, with no array of boxes in between.
pub fn build_with(n: usize, bounds_of: impl Fn(usize) -> Aabb + Sync, params: &BuildParams) -> Bvh {
    assert!(n < (1 << 31), "at most 2^31 - 1 primitives");
    assert!((2..=MAX_BINS).contains(&params.bins), "bins must be in 2..={MAX_BINS}");
    assert!((1..=MAX_LEAF).contains(&params.max_leaf_size), "max leaf size must be in 1..={MAX_LEAF}");
    let start = Instant::now();
    let to_ref = |i: usize| PrimRef::new(&bounds_of(i), i as u32);
    let mut refs: Vec<PrimRef> = if params.parallel {
        (0..n).into_par_iter().with_min_len(4096).map(to_ref).collect()
    } else {
        (0..n).map(to_ref).collect()
    };
    let mut nodes = Vec::new();
    if !refs.is_empty() {
        let job = Job { params, first: 0, depth: 0 };
        // On a pool of one thread, parallel subtrees would only add the final copy.
        nodes = if params.parallel && rayon::current_num_threads() > 1 {
            let bounds = refs.par_chunks(4096).map(NodeBounds::of).reduce(|| NodeBounds::EMPTY, NodeBounds::union);
            build_part(&job, &mut refs, bounds).flatten()
        } else {
            let bounds = NodeBounds::of(&refs);
            // At most 2n - 1 nodes: reserved, not touched, so only the pages used are mapped.
            let mut out = Vec::with_capacity(2 * refs.len() - 1);
            build_serial(&job, &mut refs, bounds, &mut out, &mut binned::Scratch::new());
            out.shrink_to_fit();
            out
        };
    }
    let prim_order = refs.iter().map(PrimRef::id).collect();
    Bvh { nodes, prim_order, params: *params, build_time: start.elapsed() }
}

/// Reorder `refs` so those satisfying `pred` come first; returns how many do. Deterministic.
fn partition(refs: &mut [PrimRef], mut pred: impl FnMut(&PrimRef) -> bool) -> usize {
    let mut first_false = 0;
    for i in 0..refs.len() {
        if pred(&refs[i]) {
            refs.swap(i, first_false);
            first_false += 1;
        }
    }
    first_false
}

/// Total order on references by centre along `axis`, ties broken by id, so that sorts and
/// selections give the same tree on every run and thread count.
fn by_center(axis: usize) -> impl Fn(&PrimRef, &PrimRef) -> std::cmp::Ordering {
    move |a, b| a.center2()[axis].total_cmp(&b.center2()[axis]).then(a.id().cmp(&b.id()))
}
