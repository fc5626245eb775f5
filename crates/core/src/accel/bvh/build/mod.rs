//! Top-down BVH construction: one work loop ([`build`]) and one split strategy per builder.
//!
//! The loop owns everything the strategies share: node bounds, the leaf-or-split decision by the
//! surface area heuristic, the fallbacks for splits that fail, the depth guard, parallelism and
//! flattening. A strategy only reorders a node's primitive references and says where to cut.

mod binned;
mod median;
mod sweep;

use std::time::Instant;

use glam::Vec3;
use serde::Serialize;

use super::{Bvh, BvhNode, MAX_DEPTH};
use crate::geometry::Aabb;

/// The BVH builders.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize)]
pub enum Builder {
    /// Binned SAH over [`BuildParams::bins`] buckets per axis (Wald 2007).
    #[default]
    BinnedSah,
    /// SAH evaluated at every primitive boundary of sorted centroids (MacDonald & Booth 1990).
    SweepSah,
    /// Equal counts: split at the median centroid of the longest axis.
    ObjectMedian,
    /// Split at the midpoint of the centroid extent of the longest axis.
    SpatialMedian,
}

impl Builder {
    /// Every builder, in the order tables list them.
    pub const ALL: [Builder; 4] = [
        Builder::BinnedSah,
        Builder::SweepSah,
        Builder::ObjectMedian,
        Builder::SpatialMedian,
    ];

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

/// Build settings shared by every builder.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BuildParams {
    /// Which split strategy.
    pub builder: Builder,
    /// Buckets per axis for [`Builder::BinnedSah`] (2..=256).
    pub bins: usize,
    /// SAH cost of visiting an interior node.
    pub c_trav: f32,
    /// SAH cost of one primitive test.
    pub c_isect: f32,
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
            max_leaf_size: 8,
            parallel: true,
        }
    }
}

impl BuildParams {
    /// Defaults with this builder.
    pub fn with_builder(builder: Builder) -> Self {
        Self {
            builder,
            ..Self::default()
        }
    }
}

/// Below this depth a strategy's split is used; at and beyond it every node is split at the
/// object median, which halves the count each level. So no tree exceeds
/// `SAH_DEPTH_LIMIT + log2(N) + 1 <= MAX_DEPTH` levels for N < 2^31, and traversal stacks of
/// [`MAX_DEPTH`] entries never overflow, whatever the input (spirals, nested shells).
pub const SAH_DEPTH_LIMIT: usize = 32;
const _: () = assert!(SAH_DEPTH_LIMIT + 31 < MAX_DEPTH);

/// Nodes with more references than this build their two subtrees with `rayon::join`.
const PARALLEL_THRESHOLD: usize = 4096;

/// What a strategy sees: the inputs of the whole build.
pub(super) struct Input<'a> {
    pub boxes: &'a [Aabb],
    pub centroids: &'a [Vec3],
    pub params: &'a BuildParams,
}

/// A node of the build tree, before flattening.
enum BuildNode {
    Leaf {
        bounds: Aabb,
        first: usize,
        count: usize,
    },
    Interior {
        bounds: Aabb,
        children: Box<[BuildNode; 2]>,
    },
}

/// Build a BVH over primitives given by their boxes and centroids (same length, all finite).
pub fn build(boxes: &[Aabb], centroids: &[Vec3], params: &BuildParams) -> Bvh {
    assert_eq!(boxes.len(), centroids.len());
    assert!(boxes.len() < (1 << 31), "at most 2^31 - 1 primitives");
    assert!((2..=256).contains(&params.bins), "bins must be in 2..=256");
    let start = Instant::now();
    let input = Input {
        boxes,
        centroids,
        params,
    };
    let mut refs: Vec<u32> = (0..boxes.len() as u32).collect();
    let mut nodes = Vec::new();
    if !refs.is_empty() {
        let bounds = bounds_of(&input, &refs);
        let root = build_node(&input, &mut refs, 0, bounds, 0);
        nodes.reserve(2 * boxes.len());
        flatten(&root, &mut nodes);
    }
    Bvh {
        nodes,
        prim_order: refs,
        params: *params,
        build_time: start.elapsed(),
    }
}

fn build_node(
    input: &Input,
    refs: &mut [u32],
    first: usize,
    bounds: Aabb,
    depth: usize,
) -> BuildNode {
    let n = refs.len();
    let params = input.params;
    let leaf = BuildNode::Leaf {
        bounds,
        first,
        count: n,
    };
    if n <= 1 {
        return leaf;
    }
    let centroid_bounds = Aabb::from_points(refs.iter().map(|&r| input.centroids[r as usize]));

    // Ask the strategy where to cut, unless the depth guard says object median.
    let proposed = if depth >= SAH_DEPTH_LIMIT {
        None
    } else {
        match params.builder {
            Builder::BinnedSah => binned::split(input, refs, &centroid_bounds),
            Builder::SweepSah => sweep::split(input, refs),
            Builder::ObjectMedian => Some(median::object_median(input, refs, &centroid_bounds)),
            Builder::SpatialMedian => median::spatial_median(input, refs, &centroid_bounds),
        }
    };
    // Fallback: a strategy that cannot separate the references (all centroids equal, a midpoint
    // with everything on one side) makes a leaf if the node is small enough, else equal counts.
    let mid = match proposed {
        Some(mid) if mid > 0 && mid < n => mid,
        _ if n <= params.max_leaf_size => return leaf,
        _ => median::object_median(input, refs, &centroid_bounds),
    };

    // Compare the split's SAH cost with the leaf's.
    let (left_refs, right_refs) = refs.split_at_mut(mid);
    let left_bounds = bounds_of(input, left_refs);
    let right_bounds = bounds_of(input, right_refs);
    let leaf_cost = params.c_isect * n as f32;
    let area = bounds.surface_area();
    let split_cost = if area > 0.0 {
        params.c_trav
            + params.c_isect
                * (left_bounds.surface_area() * mid as f32
                    + right_bounds.surface_area() * (n - mid) as f32)
                / area
    } else {
        params.c_trav + leaf_cost // points only: splitting never pays
    };
    if n <= params.max_leaf_size && split_cost >= leaf_cost {
        return leaf;
    }

    let recurse = |r: &mut [u32], f, b| build_node(input, r, f, b, depth + 1);
    let (left, right) = if params.parallel && n > PARALLEL_THRESHOLD {
        rayon::join(
            || recurse(left_refs, first, left_bounds),
            || recurse(right_refs, first + mid, right_bounds),
        )
    } else {
        (
            recurse(left_refs, first, left_bounds),
            recurse(right_refs, first + mid, right_bounds),
        )
    };
    BuildNode::Interior {
        bounds,
        children: Box::new([left, right]),
    }
}

/// Write `node` and its subtree in depth-first order; returns its index.
fn flatten(node: &BuildNode, out: &mut Vec<BvhNode>) -> u32 {
    let index = out.len();
    out.push(BvhNode::default());
    out[index] = match node {
        BuildNode::Leaf {
            bounds,
            first,
            count,
        } => BvhNode::leaf(*bounds, *first as u32, *count as u32),
        BuildNode::Interior { bounds, children } => {
            flatten(&children[0], out);
            let second = flatten(&children[1], out);
            BvhNode::interior(*bounds, second)
        }
    };
    index as u32
}

fn bounds_of(input: &Input, refs: &[u32]) -> Aabb {
    refs.iter()
        .fold(Aabb::EMPTY, |b, &r| b.union(input.boxes[r as usize]))
}

/// Reorder `refs` so those satisfying `pred` come first; returns how many do. Deterministic.
fn partition(refs: &mut [u32], mut pred: impl FnMut(u32) -> bool) -> usize {
    let mut first_false = 0;
    for i in 0..refs.len() {
        if pred(refs[i]) {
            refs.swap(i, first_false);
            first_false += 1;
        }
    }
    first_false
}

/// Total order on references by centroid along `axis`, ties broken by index, so that sorts and
/// selections give the same tree on every run and thread count.
fn by_centroid<'a>(
    input: &'a Input<'a>,
    axis: usize,
) -> impl Fn(&u32, &u32) -> std::cmp::Ordering + 'a {
    move |&a, &b| {
        input.centroids[a as usize][axis]
            .total_cmp(&input.centroids[b as usize][axis])
            .then(a.cmp(&b))
    }
}
