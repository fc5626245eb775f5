//! Looking inside a built k-d tree: the SAH terms of a node's split with the empty-space
//! bonus (Wald & Havran 2006, eq. 2 with the bonus λ of §4.3), from the tree as built: areas
//! of the regions, and the primitives listed in each side's leaves.

use std::collections::HashSet;

use super::KdTree;
use crate::geometry::Aabb;

/// The SAH terms of one k-d split:
/// `λ · (K_T + K_I · (S_B/S_N · N_B + S_A/S_N · N_A))`, λ the empty bonus when a side is
/// empty (else 1), against a leaf's `K_I · N`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdTerms {
    /// Split axis.
    pub axis: usize,
    /// Split position.
    pub pos: f32,
    /// Surface area of the node's region.
    pub s_n: f64,
    /// Of the region below the plane.
    pub s_below: f64,
    /// Of the region above.
    pub s_above: f64,
    /// Primitives in the node's leaves (each once).
    pub n: usize,
    /// In the leaves below the plane.
    pub n_below: usize,
    /// In the leaves above.
    pub n_above: usize,
    /// K_T.
    pub c_trav: f64,
    /// K_I.
    pub c_isect: f64,
    /// The factor applied: the empty bonus when a side holds nothing, else 1.
    pub bonus: f64,
}

impl KdTerms {
    /// The split's cost.
    pub fn cost(&self) -> f64 {
        let s = self.s_n.max(f64::MIN_POSITIVE);
        self.bonus
            * (self.c_trav
                + self.c_isect * (self.s_below / s * self.n_below as f64 + self.s_above / s * self.n_above as f64))
    }

    /// Cost of a leaf instead: `K_I · N`.
    pub fn leaf_cost(&self) -> f64 {
        self.c_isect * self.n as f64
    }

    /// Primitives listed on both sides (straddling the plane).
    pub fn straddling(&self) -> usize {
        (self.n_below + self.n_above).saturating_sub(self.n)
    }
}

impl<P> KdTree<P> {
    /// The primitives listed in the leaves under node `i`, each once.
    pub fn subtree_primitives(&self, i: usize) -> HashSet<u32> {
        let mut out = HashSet::new();
        let mut stack = vec![i];
        while let Some(k) = stack.pop() {
            let node = &self.nodes[k];
            if node.is_leaf() {
                out.extend(self.leaf_primitives(node).iter().copied());
            } else {
                stack.extend([k + 1, node.above()]);
            }
        }
        out
    }

    /// The terms of inner node `i` (`None` for a leaf or no such node).
    pub fn node_terms(&self, i: usize) -> Option<KdTerms> {
        let node = self.nodes.get(i).filter(|n| !n.is_leaf())?;
        let region = self.node_region(i)?;
        let (axis, pos) = (node.axis(), node.split());
        let (mut below, mut above): (Aabb, Aabb) = (region, region);
        below.max[axis] = pos;
        above.min[axis] = pos;
        let (below_set, above_set) = (self.subtree_primitives(i + 1), self.subtree_primitives(node.above()));
        let (n_below, n_above) = (below_set.len(), above_set.len());
        let p = &self.params;
        Some(KdTerms {
            axis,
            pos,
            s_n: region.surface_area() as f64,
            s_below: below.surface_area() as f64,
            s_above: above.surface_area() as f64,
            n: below_set.union(&above_set).count(),
            n_below,
            n_above,
            c_trav: p.c_trav as f64,
            c_isect: p.c_isect as f64,
            bonus: if n_below == 0 || n_above == 0 { p.empty_bonus as f64 } else { 1.0 },
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::accel::kdtree::{KdParams, KdTree};
    use crate::mesh::scenes;

    #[test]
    fn sah_splits_beat_a_leaf_and_empty_sides_get_the_bonus() {
        let mesh = scenes::soup(400, 0.3, 4);
        let (tris, ids) = mesh.triangles();
        let kd = KdTree::build(&tris, &ids, &KdParams::default());
        let (mut bonus, mut straddling) = (0, 0);
        for i in 0..kd.nodes().len() {
            let Some(t) = kd.node_terms(i) else { continue };
            straddling += t.straddling();
            assert!(t.n_below <= t.n && t.n_above <= t.n && t.n_below.max(t.n_above) <= t.n);
            assert!(t.s_below + t.s_above > t.s_n * 0.999, "two regions cover the node");
            if t.n_below == 0 || t.n_above == 0 {
                bonus += 1;
                assert_eq!(t.bonus, KdParams::default().empty_bonus as f64);
            }
            // The builder split only where the SAH said it pays (counts from leaves may list a
            // straddler the builder's clipping dropped, so allow a little).
            assert!(t.cost() <= t.leaf_cost() * 1.05 + t.c_trav, "node {i}: {} vs {}", t.cost(), t.leaf_cost());
        }
        assert!(bonus > 0, "some split cuts off empty space");
        assert!(straddling > 0, "some triangles are listed on both sides of a plane");
    }
}
