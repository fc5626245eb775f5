//! The work loop: the leaf-or-split decision, serial subtrees, parallel joins and how their
//! nodes come together in depth-first order.

use super::primref::{NodeBounds, PrimRef};
use super::{BuildParams, Builder, SAH_DEPTH_LIMIT, Split, binned, median, sweep};
use crate::accel::bvh::BvhNode;

/// Where a subtree goes: its first primitive slot and its depth.
#[derive(Clone, Copy)]
pub(super) struct Job<'a> {
    pub params: &'a BuildParams,
    pub first: usize,
    pub depth: usize,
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
pub(super) fn build_serial(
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
pub(super) enum Part {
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
    pub(super) fn flatten(self) -> Vec<BvhNode> {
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
pub(super) fn build_part(job: &Job, refs: &mut [PrimRef], bounds: NodeBounds) -> Part {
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

/// The split of a node, or `None` where it becomes a leaf.
///
/// Compiled twice, for the x86-64 baseline and with AVX2, and chosen at run time (as Embree
/// does); the strategies inline into both. The arithmetic is the same either way (Rust never
/// contracts into FMA), so the tree is too: AVX2's three-operand forms and blends only make
/// the build faster.
fn choose_split(job: &Job, refs: &mut [PrimRef], bounds: &NodeBounds, scratch: &mut binned::Scratch) -> Option<Split> {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2, checked just now.
        return unsafe { choose_split_avx2(job, refs, bounds, scratch) };
    }
    decide(job, refs, bounds, scratch)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn choose_split_avx2(
    job: &Job,
    refs: &mut [PrimRef],
    bounds: &NodeBounds,
    scratch: &mut binned::Scratch,
) -> Option<Split> {
    decide(job, refs, bounds, scratch)
}

/// The strategy proposes a split, the surface area heuristic decides against the leaf's cost.
#[inline(always)]
fn decide(job: &Job, refs: &mut [PrimRef], bounds: &NodeBounds, scratch: &mut binned::Scratch) -> Option<Split> {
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
    let blocks = |k: usize| params.leaf_tests(k) as f32;
    let leaf_cost = params.c_isect * blocks(n);
    let area = bounds.boxes.area();
    let split_cost = if area > 0.0 {
        params.c_trav
            + params.c_isect * (split.left.boxes.area() * blocks(mid) + split.right.boxes.area() * blocks(n - mid))
                / area
    } else {
        params.c_trav + leaf_cost // points only: splitting never pays
    };
    if n <= params.max_leaf_size && split_cost >= leaf_cost {
        return None;
    }
    Some(split)
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use glam::Vec3;
    use rand::{Rng, SeedableRng};

    use super::*;
    use crate::geometry::Aabb;

    /// Both compiled instances of the decision give the same split and the same order, so
    /// the tree never depends on the CPU that built it.
    #[test]
    fn avx2_instance_decides_as_the_baseline() {
        if !std::is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 on this CPU: only the baseline instance can run");
            return;
        }
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for n in [2, 3, 5, 17, 40, 300, 1000] {
            let boxes: Vec<Aabb> = (0..n)
                .map(|_| {
                    let lo = Vec3::new(rng.random(), rng.random(), rng.random()) * 10.0;
                    Aabb::new(lo, lo + Vec3::new(rng.random(), rng.random(), rng.random()))
                })
                .collect();
            let refs: Vec<PrimRef> = boxes.iter().enumerate().map(|(i, b)| PrimRef::new(b, i as u32)).collect();
            let bounds = NodeBounds::of(&refs);
            for builder in Builder::ALL {
                for all_axes in [true, false] {
                    let params = BuildParams { builder, all_axes, ..BuildParams::default() };
                    let job = Job { params: &params, first: 0, depth: 0 };
                    let (mut a, mut b) = (refs.clone(), refs.clone());
                    let base = decide(&job, &mut a, &bounds, &mut binned::Scratch::new());
                    // SAFETY: AVX2 is present, checked above.
                    let avx2 = unsafe { choose_split_avx2(&job, &mut b, &bounds, &mut binned::Scratch::new()) };
                    let key = |s: Option<Split>| s.map(|s| (s.mid, s.left, s.right));
                    assert_eq!(key(base), key(avx2), "{builder:?}, n = {n}, all_axes = {all_axes}");
                    assert_eq!(a, b, "{builder:?}, n = {n}");
                }
            }
        }
    }
}
