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

/// What colours a node when an overlay asks "where is this BVH slow": each node's subtree
/// share of the SAH cost, and how much its two children overlap.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeMetrics {
    /// The SAH terms of the node's subtree (itself and everything below) as a fraction of the
    /// tree's total: the nodes of one depth split the cost below that depth between them.
    pub sah_share: Vec<f32>,
    /// For an inner node, the surface area of its children's box intersection over its own:
    /// 0 for disjoint children, 1 when one child's box covers the other's and fills the node.
    /// Rays in the overlap must visit both children. 0 for leaves.
    pub overlap: Vec<f32>,
}

impl NodeMetrics {
    /// Of a BVH in depth-first order.
    pub fn of(bvh: &Bvh) -> Self {
        let (nodes, terms) = (&bvh.nodes, bvh.sah_terms());
        let total: f64 = terms.iter().sum();
        let mut subtree = terms.clone();
        for i in (0..nodes.len()).rev() {
            if let Some([a, b]) = Topology::children(nodes, i) {
                subtree[i] += subtree[a] + subtree[b];
            }
        }
        let share = subtree.iter().map(|&s| if total > 0.0 { (s / total) as f32 } else { 0.0 }).collect();
        let overlap = (0..nodes.len())
            .map(|i| match Topology::children(nodes, i) {
                Some([a, b]) => {
                    let (x, y) = (nodes[a].bounds(), nodes[b].bounds());
                    let common = crate::geometry::Aabb::new(x.min.max(y.min), x.max.min(y.max));
                    let area = nodes[i].bounds().surface_area();
                    if common.is_empty() || area <= 0.0 { 0.0 } else { (common.surface_area() / area).min(1.0) }
                }
                None => 0.0,
            })
            .collect();
        Self { sah_share: share, overlap }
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

    #[test]
    fn subtree_shares_split_the_cost_and_overlap_tells_apart_clean_and_tangled_splits() {
        let build = |mesh: &crate::mesh::Mesh| {
            let (tris, ids) = mesh.triangles();
            BvhAccel::build(&tris, &ids, &BuildParams::default())
        };
        let bvh = build(&scenes::soup(800, 10.0, 5));
        let (nodes, m) = (&bvh.bvh().nodes, NodeMetrics::of(bvh.bvh()));
        let topo = Topology::of(nodes);
        assert!((m.sah_share[0] - 1.0).abs() < 1e-6, "the root's subtree is the whole cost");
        // A node's share is its own term plus its children's; one depth's shares sum to at most 1.
        let terms = bvh.bvh().sah_terms();
        let total: f64 = terms.iter().sum();
        for (i, term) in terms.iter().enumerate() {
            if let Some([a, b]) = Topology::children(nodes, i) {
                let own = (term / total) as f32;
                assert!((m.sah_share[i] - own - m.sah_share[a] - m.sah_share[b]).abs() < 1e-5);
            }
        }
        for d in 0..=*topo.depth.iter().max().unwrap() {
            let sum: f32 = (0..nodes.len()).filter(|&i| topo.depth[i] == d).map(|i| m.sah_share[i]).sum();
            assert!(sum <= 1.0 + 1e-5, "depth {d}: {sum}");
        }
        assert!(m.overlap.iter().all(|&o| (0.0..=1.0).contains(&o)));
        // Equal boxes: every split has children filling the same box. Two far clusters: the
        // root's children are disjoint.
        let tangled = build(&scenes::all_boxes_equal(200, 2));
        let t = NodeMetrics::of(tangled.bvh());
        assert!(t.overlap[0] > 0.9, "{}", t.overlap[0]);
        let mut two = scenes::soup(100, 1.0, 3);
        let far = scenes::soup(100, 1.0, 4);
        let base = two.positions.len() as u32;
        two.positions.extend(far.positions.iter().map(|p| *p + glam::Vec3::splat(50.0)));
        two.faces.extend(far.faces.iter().map(|f| f.map(|v| v + base)));
        two.kept = (0..two.faces.len() as u32).collect();
        assert_eq!(NodeMetrics::of(build(&two).bvh()).overlap[0], 0.0);
    }
}
