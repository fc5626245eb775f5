use super::{Bvh, BvhNode};
use crate::accel::AccelStats;

impl Bvh {
    /// Statistics of the tree; `prim_size` is the byte size of one stored primitive.
    pub fn stats(&self, prim_count: usize, prim_size: usize) -> AccelStats {
        let mut s = AccelStats {
            accel: self.params.builder.label().into(),
            primitives: prim_count,
            nodes: self.nodes.len(),
            memory_bytes: self.nodes.len() * size_of::<BvhNode>() + prim_count * (prim_size + 4),
            build_ms: self.build_time.as_secs_f64() * 1e3,
            sah_cost: Some(self.sah_cost()),
            layout: "bvh2".into(),
            ..Default::default()
        };
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, depth)) = stack.pop().filter(|_| !self.nodes.is_empty()) {
            let node = &self.nodes[i];
            s.depth = s.depth.max(depth);
            if node.is_leaf() {
                s.primitive_references += node.count as usize;
                s.add_leaf(node.count as usize);
            } else {
                stack.push((i + 1, depth + 1));
                stack.push((node.index as usize, depth + 1));
            }
        }
        s
    }

    /// SAH cost of the whole tree (MacDonald & Booth 1990; Goldsmith & Salmon 1987):
    /// `Σ_interior C_trav·A(n)/A(root) + Σ_leaves C_isect·N(l)·A(l)/A(root)`, the expected cost of
    /// a random ray that hits the root box, with `N(l)` counted in leaf tests (see
    /// [`super::BuildParams::leaf_lanes`]). Zero for an empty tree.
    pub fn sah_cost(&self) -> f64 {
        let Some(root) = self.nodes.first() else {
            return 0.0;
        };
        if root.bounds().surface_area() <= 0.0 {
            return self.params.c_isect as f64 * self.params.leaf_tests(self.prim_order.len()) as f64;
        }
        self.sah_terms().iter().sum()
    }

    /// Each node's term of [`Self::sah_cost`] (`C_trav·A(n)/A(root)` or
    /// `C_isect·N(l)·A(l)/A(root)`); all zero when the root box has no area.
    pub fn sah_terms(&self) -> Vec<f64> {
        let Some(root) = self.nodes.first() else {
            return Vec::new();
        };
        let root_area = root.bounds().surface_area() as f64;
        let (c_trav, c_isect) = (self.params.c_trav as f64, self.params.c_isect as f64);
        self.nodes
            .iter()
            .map(|n| {
                if root_area <= 0.0 {
                    return 0.0;
                }
                let area = n.bounds().surface_area() as f64 / root_area;
                let tests = self.params.leaf_tests(n.count as usize) as f64;
                if n.is_leaf() { c_isect * tests * area } else { c_trav * area }
            })
            .collect()
    }
}
