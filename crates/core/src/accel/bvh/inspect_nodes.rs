//! What the inspectors ask of a BVH ([`Inspect`]), for the binary tree and for the wide layouts
//! rays traverse (their slots named by [`NodeRef::WideSlot`]).

use glam::Vec3;

use super::{BvhAccel, PackedWide};
use crate::Primitive;
use crate::accel::inspect::{levels_of, slot};
use crate::accel::{AsShape, Inspect, NodeKind, NodeRef};
use crate::geometry::Aabb;
use crate::shape::Shape;

/// One slot of a wide node, whatever the width.
struct WideSlotView {
    bounds: Aabb,
    used: bool,
    child: u32,
    count: u32,
}

/// A wide layout seen through its slots, so that one inspector serves four and eight lanes.
trait WideView {
    fn width(&self) -> usize;
    fn slot(&self, node: u32, lane: usize) -> Option<WideSlotView>;
    /// The used lanes of `node`, as references.
    fn lanes(&self, node: u32) -> Vec<NodeRef> {
        (0..self.width())
            .filter(|&k| self.slot(node, k).is_some_and(|s| s.used))
            .map(|lane| NodeRef::WideSlot { node, lane: lane as u8 })
            .collect()
    }
}

impl<const N: usize, K> WideView for PackedWide<N, K> {
    fn width(&self) -> usize {
        N
    }
    fn slot(&self, node: u32, k: usize) -> Option<WideSlotView> {
        let n = self.tree.nodes.get(node as usize)?;
        (k < N).then(|| WideSlotView {
            bounds: Aabb::new(Vec3::new(n.lo_x[k], n.lo_y[k], n.lo_z[k]), Vec3::new(n.hi_x[k], n.hi_y[k], n.hi_z[k])),
            used: n.used(k),
            // A leaf's first primitive, not its first pack.
            child: if n.count(k) > 0 && n.used(k) { self.leaf_first(n.child[k]) } else { n.child[k] },
            count: n.count(k),
        })
    }
}

impl<P: Primitive> BvhAccel<P> {
    fn wide_view(&self) -> Option<&dyn WideView> {
        match (self.wide4(), self.wide8()) {
            (Some(w), _) => Some(w),
            (_, Some(w)) => Some(w),
            _ => None,
        }
    }
}

impl<P: Primitive + AsShape> Inspect for BvhAccel<P> {
    fn node_box(&self, node: NodeRef) -> Option<Aabb> {
        match node {
            NodeRef::Bvh(i) => self.bvh().nodes.get(i as usize).map(|n| n.bounds()),
            NodeRef::WideRoot => self.bvh().nodes.first().map(|n| n.bounds()),
            NodeRef::WideSlot { node, lane } => {
                let s = self.wide_view()?.slot(node, lane as usize)?;
                s.used.then_some(s.bounds)
            }
            _ => None,
        }
    }
    fn node_kind(&self, node: NodeRef) -> Option<NodeKind> {
        match node {
            NodeRef::Bvh(i) => {
                let n = self.bvh().nodes.get(i as usize)?;
                Some(if n.is_leaf() { NodeKind::Leaf(n.count) } else { NodeKind::Inner(2) })
            }
            NodeRef::WideRoot => Some(NodeKind::Inner(self.wide_view()?.lanes(0).len() as u32)),
            NodeRef::WideSlot { node, lane } => {
                let w = self.wide_view()?;
                let s = w.slot(node, lane as usize)?;
                Some(if !s.used {
                    NodeKind::Empty
                } else if s.count > 0 {
                    NodeKind::Leaf(s.count)
                } else {
                    NodeKind::Inner(w.lanes(s.child).len() as u32)
                })
            }
            _ => None,
        }
    }
    fn slot_shape(&self, s: u32) -> Option<(Shape, u32)> {
        slot(self.primitives(), self.ids(), s)
    }
    fn children(&self, node: NodeRef) -> Vec<NodeRef> {
        match node {
            NodeRef::Bvh(i) => match self.bvh().nodes.get(i as usize) {
                Some(n) if !n.is_leaf() => vec![NodeRef::Bvh(i + 1), NodeRef::Bvh(n.index)],
                _ => Vec::new(),
            },
            NodeRef::WideRoot => self.wide_view().map_or(Vec::new(), |w| w.lanes(0)),
            NodeRef::WideSlot { node, lane } => {
                let Some(w) = self.wide_view() else { return Vec::new() };
                match w.slot(node, lane as usize) {
                    Some(s) if s.count == 0 && s.used => w.lanes(s.child),
                    _ => Vec::new(),
                }
            }
            _ => Vec::new(),
        }
    }
    fn leaf_slots(&self, node: NodeRef) -> Vec<u32> {
        match node {
            NodeRef::Bvh(i) => match self.bvh().nodes.get(i as usize) {
                Some(n) if n.is_leaf() => (n.index..n.index + n.count).collect(),
                _ => Vec::new(),
            },
            NodeRef::WideSlot { node, lane } => match self.wide_view().and_then(|w| w.slot(node, lane as usize)) {
                Some(s) => (s.child..s.child + s.count).collect(),
                None => Vec::new(),
            },
            _ => Vec::new(),
        }
    }
    fn levels(&self) -> Vec<Vec<NodeRef>> {
        let nodes = &self.bvh().nodes;
        let children = |i: u32| {
            let n = &nodes[i as usize];
            if n.is_leaf() { Vec::new() } else { vec![i + 1, n.index] }
        };
        levels_of(!nodes.is_empty(), children, NodeRef::Bvh)
    }
}
