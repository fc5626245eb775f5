use super::{Bvh, BvhAccel};
use crate::Primitive;
use crate::geometry::Aabb;

impl Bvh {
    /// Recompute every box bottom-up for primitives that moved (same topology).
    /// `prim_bounds[k]` is the box of the k-th primitive in leaf order.
    ///
    /// Children always follow their parent in depth-first order, so one reverse sweep sees each
    /// node after both its children.
    pub fn refit(&mut self, prim_bounds: &[Aabb]) {
        for i in (0..self.nodes.len()).rev() {
            let node = self.nodes[i];
            let bounds = if node.is_leaf() {
                let first = node.index as usize;
                prim_bounds[first..first + node.count as usize].iter().fold(Aabb::EMPTY, |b, &p| b.union(p))
            } else {
                self.nodes[i + 1].bounds().union(self.nodes[node.index as usize].bounds())
            };
            self.nodes[i].set_bounds(bounds);
        }
    }
}

impl<P: Primitive> BvhAccel<P> {
    /// Replace the primitives with their moved versions (`moved` in the order given to
    /// [`BvhAccel::build`]) and refit the boxes. The tree keeps its topology, so its quality
    /// degrades with large motions; rebuild then.
    pub fn refit(&mut self, moved: &[P]) {
        assert_eq!(moved.len(), self.prims.len(), "refit needs the same primitives");
        for (slot, &src) in self.prims.iter_mut().zip(&self.bvh.prim_order) {
            *slot = moved[src as usize];
        }
        let bounds: Vec<Aabb> = self.prims.iter().map(P::bounds).collect();
        self.bvh.refit(&bounds);
    }
}
