//! Top-down BVH construction: one work loop ([`build`]) and one split strategy per builder.
//!
//! The loop owns everything the strategies share: the leaf-or-split decision by the surface
//! area heuristic, the fallbacks for splits that fail, the depth guard, parallelism and the
//! final node layout. A strategy only reorders a node's [`PrimRef`]s and says where to cut.
//! Builders see primitive boxes only and split by box centres.

mod binned;
mod median;
mod primref;
mod sweep;

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::{Bvh, BvhNode, MAX_DEPTH};
use crate::geometry::Aabb;
use primref::{NodeBounds, PrimRef};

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
    /// Largest leaf: bigger nodes are split even when the SAH says a leaf is cheaper.
    pub max_leaf_size: usize,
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
            parallel: true,
        }
    }
}

impl BuildParams {
    /// Defaults with this builder.
    pub fn with_builder(builder: Builder) -> Self {
        Self { builder, ..Self::default() }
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
    assert!(boxes.len() < (1 << 31), "at most 2^31 - 1 primitives");
    assert!((2..=MAX_BINS).contains(&params.bins), "bins must be in 2..={MAX_BINS}");
    let start = Instant::now();
    let to_ref = |(i, b): (usize, &Aabb)| PrimRef::new(b, i as u32);
    let mut refs: Vec<PrimRef> = if params.parallel {
        boxes.par_iter().enumerate().with_min_len(4096).map(to_ref).collect()
    } else {
        boxes.iter().enumerate().map(to_ref).collect()
    };
    let mut nodes = Vec::new();
    if !refs.is_empty() {
        let job = Job { params, first: 0, depth: 0 };
        nodes = if params.parallel {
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

/// Where a subtree goes: its first primitive slot and its depth.
#[derive(Clone, Copy)]
struct Job<'a> {
    params: &'a BuildParams,
    first: usize,
    depth: usize,
}

impl Job<'_> {
    /// The jobs of the two children of a node split at `mid`.
    fn children(&self, mid: usize) -> (Self, Self) {
        let depth = self.depth + 1;
        (Self { depth, ..*self }, Self { first: self.first + mid, depth, ..*self })
    }
}

/// Build the subtree over `refs` on this thread, appending its nodes to `out` in depth-first
/// order. Second-child indices count from the start of `out`.
fn build_serial(
    job: &Job,
    refs: &mut [PrimRef],
    bounds: NodeBounds,
    out: &mut Vec<BvhNode>,
    scratch: &mut binned::Scratch,
) {
    let Some(split) = choose_split(job, refs, &bounds, scratch) else {
        out.push(BvhNode::leaf(bounds.boxes.to_aabb(), job.first as u32, refs.len() as u32));
        return;
    };
    let at = out.len();
    out.push(BvhNode::interior(bounds.boxes.to_aabb(), 0));
    let (left_job, right_job) = job.children(split.mid);
    let (left_refs, right_refs) = refs.split_at_mut(split.mid);
    build_serial(&left_job, left_refs, split.left, out, scratch);
    out[at].index = out.len() as u32;
    build_serial(&right_job, right_refs, split.right, out, scratch);
}

/// Nodes with more references than this build their two subtrees with `rayon::join`.
const PARALLEL_THRESHOLD: usize = 4096;

/// A subtree: built on one thread (nodes numbered from its root), or a root whose two subtrees
/// were built in parallel. Flattened once at the end, so parallel subtrees never share memory.
enum Part {
    Nodes(Vec<BvhNode>),
    Join { root: BvhNode, len: usize, children: Box<(Part, Part)> },
}

impl Part {
    fn len(&self) -> usize {
        match self {
            Part::Nodes(nodes) => nodes.len(),
            Part::Join { len, .. } => *len,
        }
    }

    /// All nodes in depth-first order, second children renumbered.
    fn flatten(self) -> Vec<BvhNode> {
        match self {
            Part::Nodes(nodes) => nodes,
            part => {
                let mut out = vec![BvhNode::default(); part.len()];
                part.write(&mut out, 0);
                out
            }
        }
    }

    /// Write into `out` (exactly `self.len()` nodes) as if it started at node `base`.
    fn write(self, out: &mut [BvhNode], base: u32) {
        match self {
            Part::Nodes(nodes) => {
                for (o, n) in out.iter_mut().zip(nodes) {
                    *o = if n.is_leaf() { n } else { BvhNode { index: n.index + base, ..n } };
                }
            }
            Part::Join { root, children, .. } => {
                let (left, right) = *children;
                let left_len = left.len();
                out[0] = BvhNode { index: base + 1 + left_len as u32, ..root };
                let (left_out, right_out) = out[1..].split_at_mut(left_len);
                rayon::join(|| left.write(left_out, base + 1), || right.write(right_out, base + 1 + left_len as u32));
            }
        }
    }
}

/// Build the subtree over `refs`, large nodes' children in parallel.
fn build_part(job: &Job, refs: &mut [PrimRef], bounds: NodeBounds) -> Part {
    let mut scratch = binned::Scratch::new();
    if refs.len() <= PARALLEL_THRESHOLD {
        let mut out = Vec::with_capacity(2 * refs.len() - 1);
        build_serial(job, refs, bounds, &mut out, &mut scratch);
        return Part::Nodes(out);
    }
    let Some(split) = choose_split(job, refs, &bounds, &mut scratch) else {
        return Part::Nodes(vec![BvhNode::leaf(bounds.boxes.to_aabb(), job.first as u32, refs.len() as u32)]);
    };
    let (left_job, right_job) = job.children(split.mid);
    let (left_refs, right_refs) = refs.split_at_mut(split.mid);
    let (left, right) = rayon::join(
        || build_part(&left_job, left_refs, split.left),
        || build_part(&right_job, right_refs, split.right),
    );
    let root = BvhNode::interior(bounds.boxes.to_aabb(), 0);
    Part::Join { root, len: 1 + left.len() + right.len(), children: Box::new((left, right)) }
}

/// The split of a node, or `None` where it becomes a leaf: the strategy proposes, the surface
/// area heuristic decides against the leaf's cost.
fn choose_split(job: &Job, refs: &mut [PrimRef], bounds: &NodeBounds, scratch: &mut binned::Scratch) -> Option<Split> {
    let n = refs.len();
    let params = job.params;
    if n == 1 {
        return None;
    }

    // Ask the strategy where to cut, unless the depth guard says object median.
    let proposed = if job.depth >= SAH_DEPTH_LIMIT {
        None
    } else {
        match params.builder {
            Builder::BinnedSah => binned::split(params, refs, bounds, scratch),
            Builder::SweepSah => sweep::split(refs),
            Builder::ObjectMedian => Some(median::object_median(refs, bounds)),
            Builder::SpatialMedian => median::spatial_median(refs, bounds),
        }
    };
    // Fallback: a strategy that cannot separate the references (all centres equal, a midpoint
    // with everything on one side) makes a leaf if the node is small enough, else equal counts.
    let split = match proposed {
        Some(s) if s.mid > 0 && s.mid < n => s,
        _ if n <= params.max_leaf_size => return None,
        _ => median::object_median(refs, bounds),
    };

    // Compare the split's SAH cost with the leaf's.
    let mid = split.mid;
    let leaf_cost = params.c_isect * n as f32;
    let area = bounds.boxes.area();
    let split_cost = if area > 0.0 {
        params.c_trav
            + params.c_isect * (split.left.boxes.area() * mid as f32 + split.right.boxes.area() * (n - mid) as f32)
                / area
    } else {
        params.c_trav + leaf_cost // points only: splitting never pays
    };
    if n <= params.max_leaf_size && split_cost >= leaf_cost {
        return None;
    }
    Some(split)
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
