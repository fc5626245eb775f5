use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::geometry::Aabb;

/// One node of the flat BVH2: 32 bytes, after pbrt-v4's `LinearBVHNode`.
///
/// `count == 0` marks an interior node: its first child is the next node (depth-first order)
/// and `index` is the second child. `count > 0` marks a leaf holding the primitives
/// `index .. index + count` in leaf order. The same bytes are uploaded to the GPU.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    /// Box minimum corner.
    pub min: [f32; 3],
    /// Second child (interior) or first primitive (leaf).
    pub index: u32,
    /// Box maximum corner.
    pub max: [f32; 3],
    /// Primitive count; 0 for interior nodes.
    pub count: u32,
}

const _: () = assert!(size_of::<BvhNode>() == 32 && align_of::<BvhNode>() == 4);

impl BvhNode {
    /// A leaf over `count` primitives starting at `first`.
    pub fn leaf(bounds: Aabb, first: u32, count: u32) -> Self {
        debug_assert!(count > 0);
        Self { min: bounds.min.to_array(), index: first, max: bounds.max.to_array(), count }
    }

    /// An interior node whose second child is `second`.
    pub fn interior(bounds: Aabb, second: u32) -> Self {
        Self { min: bounds.min.to_array(), index: second, max: bounds.max.to_array(), count: 0 }
    }

    /// True for leaves.
    #[inline(always)]
    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }

    /// The node's box.
    #[inline(always)]
    pub fn bounds(&self) -> Aabb {
        Aabb::new(Vec3::from_array(self.min), Vec3::from_array(self.max))
    }

    /// Set the node's box.
    pub fn set_bounds(&mut self, b: Aabb) {
        self.min = b.min.to_array();
        self.max = b.max.to_array();
    }
}
