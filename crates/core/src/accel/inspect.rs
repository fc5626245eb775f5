//! What a recorded step refers to, asked of the structure: the box of node N, the triangle
//! in slot S, the split plane of a k-d node. Each structure answers for its own layouts, so a
//! viewer draws any recording without knowing which structure made it.

use super::NodeRef;
use super::grid::Grid;
use super::kdtree::KdTree;
use super::octree::Octree;
use crate::Primitive;
use crate::geometry::{Aabb, Triangle, WatertightTriangle};
use crate::shape::Shape;
use glam::UVec3;

/// What a node is, for drawing and explaining it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NodeKind {
    /// An inner node with this many children.
    Inner(u32),
    /// A k-d inner node: its plane `axis = position`.
    Split(usize, f32),
    /// A leaf (or grid cell) of this many primitive references.
    Leaf(u32),
    /// An unused slot of a wide node.
    Empty,
}

/// Answers about the nodes and primitives a recording names.
pub trait Inspect {
    /// The node's box: a BVH or octree node's bounds, a k-d node's region, a wide slot's
    /// stored box, a grid cell. `None` for a node this structure does not have.
    fn node_box(&self, node: NodeRef) -> Option<Aabb>;
    /// What the node is.
    fn node_kind(&self, node: NodeRef) -> Option<NodeKind>;
    /// The primitive in `slot` of the structure's primitive array, as a shape, and its id.
    fn slot_shape(&self, slot: u32) -> Option<(Shape, u32)>;
    /// The triangle in `slot` and its mesh id; `None` when that primitive is no triangle.
    fn slot_triangle(&self, slot: u32) -> Option<(Triangle, u32)> {
        match self.slot_shape(slot)? {
            (Shape::Triangle(t), id) => Some((t, id)),
            _ => None,
        }
    }
    /// The node's children: a BVH's two (or a wide slot's), a k-d node's below and above, an
    /// octree node's eight; none for leaves and grid cells.
    fn children(&self, node: NodeRef) -> Vec<NodeRef>;
    /// The primitive slots a leaf or a grid cell lists; none for inner nodes.
    fn leaf_slots(&self, node: NodeRef) -> Vec<u32>;
    /// The nodes level by level from the root (a BVH's binary tree, whatever the traversal
    /// layout; a grid's non-empty cells as one level): what an overlay draws by depth.
    fn levels(&self) -> Vec<Vec<NodeRef>>;
}

/// Levels of a tree whose children `children(i)` lists, from node 0.
pub(crate) fn levels_of(
    root_exists: bool,
    children: impl Fn(u32) -> Vec<u32>,
    wrap: fn(u32) -> NodeRef,
) -> Vec<Vec<NodeRef>> {
    let mut out = Vec::new();
    let mut level = if root_exists { vec![0u32] } else { Vec::new() };
    while !level.is_empty() {
        out.push(level.iter().map(|&i| wrap(i)).collect());
        level = level.iter().flat_map(|&i| children(i)).collect();
    }
    out
}

/// A primitive a recording can show: every kind of primitive is one of the lecture's shapes.
pub trait AsShape {
    /// The primitive as a [`Shape`].
    fn as_shape(&self) -> Shape;
}

impl AsShape for Triangle {
    fn as_shape(&self) -> Shape {
        Shape::Triangle(*self)
    }
}

impl AsShape for WatertightTriangle {
    fn as_shape(&self) -> Shape {
        Shape::Triangle(self.0)
    }
}

impl AsShape for Shape {
    fn as_shape(&self) -> Shape {
        *self
    }
}

pub(crate) fn slot<P: AsShape>(prims: &[P], ids: &[u32], s: u32) -> Option<(Shape, u32)> {
    Some((prims.get(s as usize)?.as_shape(), *ids.get(s as usize)?))
}

impl<P: Primitive + AsShape> Inspect for KdTree<P> {
    fn node_box(&self, node: NodeRef) -> Option<Aabb> {
        let NodeRef::Kd(i) = node else { return None };
        self.node_region(i as usize)
    }
    fn node_kind(&self, node: NodeRef) -> Option<NodeKind> {
        let NodeRef::Kd(i) = node else { return None };
        let n = self.nodes().get(i as usize)?;
        Some(if n.is_leaf() { NodeKind::Leaf(n.count() as u32) } else { NodeKind::Split(n.axis(), n.split()) })
    }
    fn slot_shape(&self, s: u32) -> Option<(Shape, u32)> {
        slot(self.primitives(), self.ids(), s)
    }
    fn children(&self, node: NodeRef) -> Vec<NodeRef> {
        let NodeRef::Kd(i) = node else { return Vec::new() };
        match self.nodes().get(i as usize) {
            Some(n) if !n.is_leaf() => vec![NodeRef::Kd(i + 1), NodeRef::Kd(n.above() as u32)],
            _ => Vec::new(),
        }
    }
    fn leaf_slots(&self, node: NodeRef) -> Vec<u32> {
        let NodeRef::Kd(i) = node else { return Vec::new() };
        match self.nodes().get(i as usize) {
            Some(n) if n.is_leaf() => self.refs()[n.data as usize..n.data as usize + n.count()].to_vec(),
            _ => Vec::new(),
        }
    }
    fn levels(&self) -> Vec<Vec<NodeRef>> {
        let nodes = self.nodes();
        let children = |i: u32| {
            let n = &nodes[i as usize];
            if n.is_leaf() { Vec::new() } else { vec![i + 1, n.above() as u32] }
        };
        levels_of(!nodes.is_empty(), children, NodeRef::Kd)
    }
}

impl<P: Primitive + AsShape> Inspect for Octree<P> {
    fn node_box(&self, node: NodeRef) -> Option<Aabb> {
        let NodeRef::Octree(i) = node else { return None };
        self.nodes().get(i as usize).map(|n| n.bounds())
    }
    fn node_kind(&self, node: NodeRef) -> Option<NodeKind> {
        let NodeRef::Octree(i) = node else { return None };
        let n = self.nodes().get(i as usize)?;
        Some(if n.is_leaf() { NodeKind::Leaf(n.count) } else { NodeKind::Inner(8) })
    }
    fn slot_shape(&self, s: u32) -> Option<(Shape, u32)> {
        slot(self.primitives(), self.ids(), s)
    }
    fn children(&self, node: NodeRef) -> Vec<NodeRef> {
        let NodeRef::Octree(i) = node else { return Vec::new() };
        match self.nodes().get(i as usize) {
            Some(n) if !n.is_leaf() => (n.index..n.index + 8).map(NodeRef::Octree).collect(),
            _ => Vec::new(),
        }
    }
    fn leaf_slots(&self, node: NodeRef) -> Vec<u32> {
        let NodeRef::Octree(i) = node else { return Vec::new() };
        self.nodes().get(i as usize).map_or(Vec::new(), |n| self.leaf_primitives(n).to_vec())
    }
    fn levels(&self) -> Vec<Vec<NodeRef>> {
        let nodes = self.nodes();
        let children = |i: u32| {
            let n = &nodes[i as usize];
            if n.is_leaf() { Vec::new() } else { (n.index..n.index + 8).collect() }
        };
        levels_of(!nodes.is_empty(), children, NodeRef::Octree)
    }
}

impl<P: Primitive + AsShape> Inspect for Grid<P> {
    fn node_box(&self, node: NodeRef) -> Option<Aabb> {
        let NodeRef::Cell(c) = node else { return None };
        let c = UVec3::from(c);
        c.cmplt(self.resolution()).all().then(|| self.cell_box(c))
    }
    fn node_kind(&self, node: NodeRef) -> Option<NodeKind> {
        let NodeRef::Cell(c) = node else { return None };
        let c = UVec3::from(c);
        c.cmplt(self.resolution()).all().then(|| NodeKind::Leaf(self.cell_primitives(c).len() as u32))
    }
    fn slot_shape(&self, s: u32) -> Option<(Shape, u32)> {
        slot(self.primitives(), self.ids(), s)
    }
    fn children(&self, _: NodeRef) -> Vec<NodeRef> {
        Vec::new()
    }
    fn leaf_slots(&self, node: NodeRef) -> Vec<u32> {
        let NodeRef::Cell(c) = node else { return Vec::new() };
        let c = UVec3::from(c);
        if c.cmplt(self.resolution()).all() { self.cell_primitives(c).to_vec() } else { Vec::new() }
    }
    fn levels(&self) -> Vec<Vec<NodeRef>> {
        let r = self.resolution();
        let mut cells = Vec::new();
        for z in 0..r.z {
            for y in 0..r.y {
                for x in 0..r.x {
                    if !self.cell_primitives(UVec3::new(x, y, z)).is_empty() {
                        cells.push(NodeRef::Cell([x, y, z]));
                    }
                }
            }
        }
        if cells.is_empty() { Vec::new() } else { vec![cells] }
    }
}

#[cfg(test)]
mod tests {
    use crate::accel::NodeRef;
    use crate::accel::bvh::Layout;
    use crate::mesh::scenes;
    use crate::select::{BuildOptions, Kind, Structure};

    #[test]
    fn levels_hold_every_node_once_with_a_box() {
        let mesh = scenes::soup(300, 0.4, 8);
        for name in Kind::STRUCTURES {
            for layout in Layout::ALL {
                let wide = layout != Layout::Bvh2;
                let s = Structure::build(&mesh, name, &BuildOptions { layout, ..BuildOptions::default() }).unwrap();
                let levels = s.inspect().levels();
                let all: Vec<_> = levels.iter().flatten().collect();
                let unique: std::collections::HashSet<_> = all.iter().collect();
                assert_eq!(all.len(), unique.len(), "{name}");
                let stats = s.accel().stats();
                let expected = if name == Kind::Grid { stats.leaves } else { stats.nodes };
                assert_eq!(all.len(), expected, "{name}: one entry per node (grid: per non-empty cell)");
                assert!(all.iter().all(|n| s.inspect().node_box(**n).is_some()), "{name}");
                if name != Kind::Grid {
                    assert_eq!(levels.len(), stats.depth + 1, "{name}: one level per depth");
                }
                // Children lead from one level to the next; leaves list every primitive (BVH:
                // exactly once; space partitions: at least once).
                let inspect = s.inspect();
                for pair in levels.windows(2) {
                    let mut below: Vec<_> = pair[0].iter().flat_map(|&n| inspect.children(n)).collect();
                    let mut next = pair[1].clone();
                    below.sort_by_key(|n| format!("{n}"));
                    next.sort_by_key(|n| format!("{n}"));
                    assert_eq!(below, next, "{name}");
                }
                let mut listed = vec![0u32; mesh.kept.len()];
                for &n in &all {
                    let slots = inspect.leaf_slots(*n);
                    assert!(slots.is_empty() || inspect.children(*n).is_empty(), "{name}: {n} is inner and a leaf");
                    slots.iter().for_each(|&k| listed[k as usize] += 1);
                }
                assert!(listed.iter().all(|&c| c >= 1), "{name}: every primitive in a leaf");
                if name.is_bvh() {
                    assert!(listed.iter().all(|&c| c == 1), "{name}");
                }
                if wide && name.is_bvh() {
                    // The wide layout's own tree, from its root slots down.
                    let (mut stack, mut seen) = (vec![NodeRef::WideRoot], vec![0u32; mesh.kept.len()]);
                    while let Some(n) = stack.pop() {
                        inspect.leaf_slots(n).iter().for_each(|&k| seen[k as usize] += 1);
                        stack.extend(inspect.children(n));
                    }
                    assert!(seen.iter().all(|&c| c == 1), "{name} {layout:?}: wide leaves hold every primitive once");
                }
            }
        }
    }
}
