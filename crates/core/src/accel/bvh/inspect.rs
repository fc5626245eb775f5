//! Looking inside a built BVH: the topology a viewer walks (parents, depths, subtree ranges),
//! the SAH terms of a node's split, and the binned SAH cost of every candidate plane of a node
//! (the bucket plot of Wald 2007, Fig. 2), computed plainly from primitive boxes.
//!
//! The sweep here is a reference, not the builder: it evaluates every one of the B − 1 planes
//! per axis, empty buckets included, in f64. A test checks that its cheapest plane gives the
//! partition the builder (`build/binned.rs`) chose.

use crate::geometry::Aabb;

use super::{BuildParams, Bvh, BvhNode};

/// Parent, depth and subtree extent of every node of a flat BVH2.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Topology {
    /// Parent of each node (`u32::MAX` for the root).
    pub parent: Vec<u32>,
    /// Depth of each node (root 0).
    pub depth: Vec<u32>,
    /// First primitive (in leaf order) under each node.
    pub first: Vec<u32>,
    /// Number of primitives under each node.
    pub count: Vec<u32>,
}

impl Topology {
    /// Of nodes in depth-first order (children after their parent: `i + 1` and `index`).
    pub fn of(nodes: &[BvhNode]) -> Self {
        let n = nodes.len();
        let mut t = Self { parent: vec![u32::MAX; n], depth: vec![0; n], first: vec![0; n], count: vec![0; n] };
        for (i, node) in nodes.iter().enumerate() {
            if !node.is_leaf() {
                for child in [i + 1, node.index as usize] {
                    t.parent[child] = i as u32;
                    t.depth[child] = t.depth[i] + 1;
                }
            }
        }
        // Children come after parents, so a reverse sweep sees them first.
        for (i, node) in nodes.iter().enumerate().rev() {
            (t.first[i], t.count[i]) = if node.is_leaf() {
                (node.index, node.count)
            } else {
                let (l, r) = (i + 1, node.index as usize);
                (t.first[l].min(t.first[r]), t.count[l] + t.count[r])
            };
        }
        t
    }

    /// The children of an inner node, `None` for a leaf.
    pub fn children(nodes: &[BvhNode], i: usize) -> Option<[usize; 2]> {
        (!nodes[i].is_leaf()).then(|| [i + 1, nodes[i].index as usize])
    }
}

/// The tree's SAH cost split by depth: `out[d]` sums the terms of the nodes at depth `d`
/// (their sum is [`Bvh::sah_cost`]): where in the tree the expected cost of a ray is spent.
pub fn sah_cost_by_depth(bvh: &Bvh, topo: &Topology) -> Vec<f64> {
    let mut out = vec![0.0; topo.depth.iter().max().map_or(0, |&d| d as usize + 1)];
    for (term, &d) in bvh.sah_terms().iter().zip(&topo.depth) {
        out[d as usize] += term;
    }
    out
}

/// The SAH cost of a split as the surface area heuristic writes it:
/// `C_trav + S_A/S_N · N_A · C_isect + S_B/S_N · N_B · C_isect`, next to the cost of a leaf.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SahTerms {
    /// Surface area of the node's box.
    pub s_n: f64,
    /// Surface area of the first child's box.
    pub s_a: f64,
    /// Surface area of the second child's box.
    pub s_b: f64,
    /// Primitives in the first child.
    pub n_a: u32,
    /// Primitives in the second child.
    pub n_b: u32,
    /// Cost of a traversal step.
    pub c_trav: f64,
    /// Cost of a primitive test.
    pub c_isect: f64,
}

impl SahTerms {
    /// The split's cost.
    pub fn cost(&self) -> f64 {
        let s = self.s_n.max(f64::MIN_POSITIVE);
        self.c_trav + (self.s_a / s) * self.n_a as f64 * self.c_isect + (self.s_b / s) * self.n_b as f64 * self.c_isect
    }

    /// The cost of making the node a leaf instead: `N · C_isect`.
    pub fn leaf_cost(&self) -> f64 {
        (self.n_a + self.n_b) as f64 * self.c_isect
    }

    /// The terms of inner node `i` of a built tree.
    pub fn of_node(nodes: &[BvhNode], topo: &Topology, i: usize, params: &BuildParams) -> Option<Self> {
        let [a, b] = Topology::children(nodes, i)?;
        let area = |k: usize| nodes[k].bounds().surface_area() as f64;
        Some(Self {
            s_n: area(i),
            s_a: area(a),
            s_b: area(b),
            n_a: topo.count[a],
            n_b: topo.count[b],
            c_trav: params.c_trav as f64,
            c_isect: params.c_isect as f64,
        })
    }
}

/// The binned SAH cost of every bucket boundary of one node, per axis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BucketSweep {
    /// Buckets per axis.
    pub bins: usize,
    /// The primitives' centre bounds (buckets divide it).
    pub centers: Aabb,
    /// `costs[axis][k]`: SAH cost of the plane between buckets `k` and `k + 1` (position
    /// `centers.min + (k + 1)/bins · extent`); `None` where one side would be empty or the axis
    /// has no extent.
    pub costs: [Vec<Option<f64>>; 3],
    /// The cheapest plane: (axis, boundary k, cost); the first minimum in axis order, then
    /// from the upper end of the axis (the builder's order).
    pub best: Option<(usize, usize, f64)>,
    /// Cost of a leaf: `N · C_isect`.
    pub leaf_cost: f64,
}

impl BucketSweep {
    /// Sweep the primitive boxes of one node with the builder's settings (bucket count limited
    /// to the node size as the builder does).
    pub fn of(boxes: &[Aabb], params: &BuildParams) -> Self {
        let n = boxes.len();
        let bins = params.bins.min(n.max(4)).max(2);
        let centers = boxes.iter().fold(Aabb::EMPTY, |a, b| a.grow(b.centroid()));
        let node_area = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b)).surface_area().max(f32::MIN_POSITIVE) as f64;
        let mut sweep = Self { bins, centers, leaf_cost: n as f64 * params.c_isect as f64, ..Default::default() };
        for axis in 0..3 {
            let extent = centers.max[axis] - centers.min[axis];
            if n == 0 || extent <= 0.0 {
                sweep.costs[axis] = vec![None; bins - 1];
                continue;
            }
            let scale = bins as f32 * (1.0 - 1e-6) / extent;
            let mut count = vec![0u32; bins];
            let mut bounds = vec![Aabb::EMPTY; bins];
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::BvhAccel;
    use crate::mesh::scenes;

    #[test]
    fn topology_counts_every_primitive_once() {
        let mesh = scenes::soup(500, 10.0, 4);
        let (tris, ids) = mesh.triangles();
        let bvh = BvhAccel::build(&tris, &ids, &BuildParams::default());
        let t = Topology::of(&bvh.bvh().nodes);
        assert_eq!(t.count[0] as usize, tris.len());
        assert_eq!(t.parent[0], u32::MAX);
        for (i, node) in bvh.bvh().nodes.iter().enumerate().skip(1) {
            let p = t.parent[i] as usize;
            assert_eq!(t.depth[i], t.depth[p] + 1);
            assert!(Topology::children(&bvh.bvh().nodes, p).unwrap().contains(&i));
            assert!(node.bounds().union(bvh.bvh().nodes[p].bounds()) == bvh.bvh().nodes[p].bounds());
        }
    }

    #[test]
    fn the_sweeps_cheapest_plane_is_the_builders_root_split() {
        let mesh = scenes::soup(2000, 10.0, 9);
        let (tris, ids) = mesh.triangles();
        let params = BuildParams { bins: 16, all_axes: true, parallel: false, ..BuildParams::default() };
        let bvh = BvhAccel::build(&tris, &ids, &params);
        let nodes = &bvh.bvh().nodes;
        let topo = Topology::of(nodes);
        let boxes: Vec<Aabb> = tris.iter().map(|t| t.bounds()).collect();
        let sweep = BucketSweep::of(&boxes, &params);
        let (axis, k, cost) = sweep.best.unwrap();
        let plane = sweep.position(axis, k);
        // The builder's left child holds exactly the primitives whose centre is below the plane.
        let below = boxes.iter().filter(|b| b.centroid()[axis] < plane).count() as u32;
        let [a, _] = Topology::children(nodes, 0).unwrap();
        assert_eq!(topo.count[a], below, "axis {axis} plane {plane}");
        let terms = SahTerms::of_node(nodes, &topo, 0, &params).unwrap();
        assert!((terms.cost() - cost).abs() < 1e-3 * cost, "{} vs {cost}", terms.cost());
        assert!(terms.cost() < terms.leaf_cost());
        let by_depth = sah_cost_by_depth(bvh.bvh(), &topo);
        let total = bvh.bvh().sah_cost();
        assert!((by_depth.iter().sum::<f64>() - total).abs() < 1e-9 * total);
        assert_eq!(by_depth.len() as u32, topo.depth.iter().max().unwrap() + 1);
    }
}
