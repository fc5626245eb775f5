//! The binned SAH cost of every candidate plane of one node (the bucket plot of Wald 2007,
//! "On fast Construction of SAH-based Bounding Volume Hierarchies", Fig. 2), computed plainly
//! from primitive boxes, and the decision the builder takes from it.
//!
//! A reference, not the builder: it evaluates every one of the B − 1 planes per axis, empty
//! buckets included, in f64, but with the builder's bucket count and axes, so its cheapest
//! plane is the builder's (tests check the partition on small and large nodes).

use crate::geometry::Aabb;

use super::BuildParams;

/// The binned SAH cost of every bucket boundary of one node, per axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BucketSweep {
    /// Buckets per axis ([`BuildParams::bins_for`] the node's size, as the builder uses).
    pub bins: usize,
    /// The primitives' centre bounds (buckets divide it).
    pub centers: Aabb,
    /// `counts[axis][k]`: primitives whose centre falls in bucket `k`.
    pub counts: [Vec<u32>; 3],
    /// `costs[axis][k]`: SAH cost of the plane between buckets `k` and `k + 1` (position
    /// `centers.min + (k + 1)/bins · extent`); `None` where one side would be empty or the axis
    /// has no extent.
    pub costs: [Vec<Option<f64>>; 3],
    /// The axes the builder tries: all three, or only that of the largest centre extent.
    pub axes: Vec<usize>,
    /// The cheapest plane over [`Self::axes`]: (axis, boundary k, cost); the first minimum in
    /// axis order, then from the upper end of the axis (the builder's order).
    pub best: Option<(usize, usize, f64)>,
    /// Cost of a leaf: `N · C_isect`.
    pub leaf_cost: f64,
    /// Primitives in the node.
    pub n: usize,
}

/// What the builder does with a node, by the sweep and the build settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decision {
    /// Split at the cheapest plane: (axis, boundary k, cost).
    Split(usize, usize, f64),
    /// Kept as a leaf: `N · C_isect` is no more than the best split's cost, and N is within the
    /// largest leaf size.
    Leaf,
    /// No plane separates the centres (all equal on the axes tried). With `leaf`, N fits in a
    /// leaf and it stays one; otherwise the builder falls back to the object median.
    Degenerate {
        /// Kept as a leaf (else split in equal halves).
        leaf: bool,
    },
    /// Forced split: the best plane costs more than a leaf, but N exceeds the largest leaf.
    Forced(usize, usize, f64),
    /// One primitive: always a leaf.
    Single,
}

impl BucketSweep {
    /// Sweep the primitive boxes of one node with the builder's settings.
    pub fn of(boxes: &[Aabb], params: &BuildParams) -> Self {
        let n = boxes.len();
        let bins = params.bins_for(n);
        let centers = boxes.iter().fold(Aabb::EMPTY, |a, b| a.grow(b.centroid()));
        let node_area = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b)).surface_area().max(f32::MIN_POSITIVE) as f64;
        let axes = if params.all_axes { vec![0, 1, 2] } else { vec![centers.largest_axis()] };
        let mut sweep =
            Self { bins, centers, leaf_cost: n as f64 * params.c_isect as f64, axes, n, ..Default::default() };
        for axis in 0..3 {
            let extent = centers.max[axis] - centers.min[axis];
            let mut count = vec![0u32; bins];
            let mut bounds = vec![Aabb::EMPTY; bins];
            if n == 0 || extent <= 0.0 {
                count[0] = n as u32;
                sweep.counts[axis] = count;
                sweep.costs[axis] = vec![None; bins - 1];
                continue;
            }
            let scale = bins as f32 * (1.0 - 1e-6) / extent;
            for b in boxes {
                let k = (((b.centroid()[axis] - centers.min[axis]) * scale) as usize).min(bins - 1);
                count[k] += 1;
                bounds[k] = bounds[k].union(*b);
            }
            sweep.costs[axis] = (1..bins)
                .map(|k| {
                    let (nl, nr) = (count[..k].iter().sum::<u32>(), count[k..].iter().sum::<u32>());
                    let area = |r: &[Aabb]| r.iter().fold(Aabb::EMPTY, |a, b| a.union(*b)).surface_area() as f64;
                    (nl > 0 && nr > 0).then(|| {
                        params.c_trav as f64
                            + (area(&bounds[..k]) * nl as f64 + area(&bounds[k..]) * nr as f64) / node_area
                                * params.c_isect as f64
                    })
                })
                .collect();
            sweep.counts[axis] = count;
        }
        for &axis in &sweep.axes {
            for k in (0..bins - 1).rev() {
                if let Some(c) = sweep.costs[axis][k]
                    && sweep.best.is_none_or(|(.., best)| c < best)
                {
                    sweep.best = Some((axis, k, c));
                }
            }
        }
        sweep
    }

    /// The plane's position along its axis.
    pub fn position(&self, axis: usize, k: usize) -> f32 {
        let (lo, hi) = (self.centers.min[axis], self.centers.max[axis]);
        lo + (k + 1) as f32 / self.bins as f32 * (hi - lo)
    }

    /// What the binned builder does with this node (below its depth guard, where every node
    /// is split at the object median instead).
    pub fn decision(&self, params: &BuildParams) -> Decision {
        if self.n <= 1 {
            return Decision::Single;
        }
        let fits = self.n <= params.max_leaf_size;
        match self.best {
            None => Decision::Degenerate { leaf: fits },
            Some((axis, k, cost)) if cost >= self.leaf_cost => {
                if fits {
                    Decision::Leaf
                } else {
                    Decision::Forced(axis, k, cost)
                }
            }
            Some((axis, k, cost)) => Decision::Split(axis, k, cost),
        }
    }

    /// The decision in one sentence, with its numbers.
    pub fn explain(&self, params: &BuildParams) -> String {
        let axis = |a: usize| ["x", "y", "z"][a];
        let max_leaf = params.max_leaf_size;
        match self.decision(params) {
            Decision::Single => "one primitive: always a leaf".into(),
            Decision::Leaf => format!(
                "kept as a leaf: N·C_isect = {:.3} ≤ best split {:.3} (and N = {} ≤ max leaf {max_leaf})",
                self.leaf_cost,
                self.best.map_or(f64::NAN, |b| b.2),
                self.n
            ),
            Decision::Degenerate { leaf: true } => format!(
                "no plane separates the centres (all equal on the axes tried): kept as a leaf (N = {} ≤ max leaf {max_leaf})",
                self.n
            ),
            Decision::Degenerate { leaf: false } => format!(
                "no plane separates the centres (all equal on the axes tried): N = {} > max leaf {max_leaf}, so split at the object median (equal counts)",
                self.n
            ),
            Decision::Forced(a, k, c) => format!(
                "split at {} = {:.4} although it costs {c:.3} ≥ leaf {:.3}: N = {} > max leaf {max_leaf}",
                axis(a),
                self.position(a, k),
                self.leaf_cost,
                self.n
            ),
            Decision::Split(a, k, c) => format!(
                "split at {} = {:.4} (boundary {} of {} buckets): cost {c:.3} < leaf {:.3}",
                axis(a),
                self.position(a, k),
                k + 1,
                self.bins,
                self.leaf_cost
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::BvhAccel;
    use crate::accel::bvh::inspect::Topology;
    use crate::mesh::{Mesh, scenes};

    /// Build `mesh` and check that the sweep of its root predicts the root the builder made:
    /// a leaf, or a first child holding exactly the primitives below the predicted plane.
    fn check_root(mesh: &Mesh, params: &BuildParams) {
        let (tris, ids) = mesh.triangles();
        let bvh = BvhAccel::build(&tris, &ids, params);
        let nodes = &bvh.bvh().nodes;
        let topo = Topology::of(nodes);
        let boxes: Vec<Aabb> = tris.iter().map(|t| t.bounds()).collect();
        let sweep = BucketSweep::of(&boxes, params);
        let n = tris.len() as u32;
        let first_child = Topology::children(nodes, 0).map(|[a, _]| topo.count[a]);
        let expected = match sweep.decision(params) {
            Decision::Single | Decision::Leaf | Decision::Degenerate { leaf: true } => None,
            Decision::Degenerate { leaf: false } => Some(n / 2),
            Decision::Split(axis, k, _) | Decision::Forced(axis, k, _) => Some(sweep.counts[axis][..=k].iter().sum()),
        };
        assert_eq!(first_child, expected, "n = {n}: {}", sweep.explain(params));
    }

    #[test]
    fn the_sweep_predicts_the_builders_root_on_small_nodes() {
        // Small roots are where a bucket count of min(B, n) instead of the builder's
        // min(B, n/2) chose other planes.
        let params = BuildParams { parallel: false, ..BuildParams::default() };
        for seed in 0..160u64 {
            check_root(&scenes::soup(12 + (seed as usize % 19), 10.0, seed), &params);
        }
    }

    #[test]
    fn the_sweep_predicts_the_builders_root_on_large_nodes_and_one_axis() {
        for all_axes in [true, false] {
            for bins in [2, 8, 16, 64] {
                let params = BuildParams { bins, all_axes, parallel: false, ..BuildParams::default() };
                check_root(&scenes::soup(2000, 10.0, 9), &params);
                check_root(&scenes::soup(300, 10.0, 3), &params);
            }
        }
    }

    #[test]
    fn degenerate_nodes_and_leaves_say_why() {
        let params = BuildParams { parallel: false, ..BuildParams::default() };
        for n in [5, 40] {
            let mesh = scenes::all_centroids_equal(n, 1);
            check_root(&mesh, &params);
            let (tris, _) = mesh.triangles();
            let boxes: Vec<Aabb> = tris.iter().map(|t| t.bounds()).collect();
            let sweep = BucketSweep::of(&boxes, &params);
            assert_eq!(sweep.decision(&params), Decision::Degenerate { leaf: n <= 8 });
            assert!(sweep.explain(&params).contains("no plane separates"));
        }
        let one = scenes::single_triangle();
        check_root(&one, &params);
    }
}
