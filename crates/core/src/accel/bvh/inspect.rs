//! Looking inside a built BVH: the topology a viewer walks (parents, depths, subtree ranges),
//! the SAH terms of a node's split, and (in `buckets.rs`) the binned SAH cost of every
//! candidate plane of a node.

pub use super::buckets::{BucketSweep, Decision};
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::bvh::BvhAccel;
    use crate::geometry::Aabb;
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
