//! Each CPU structure flattened into the group-0 buffers its kind's kernels bind
//! ([`crate::bindings::group0`]): triangles (in the order the structure indexes them), their
//! mesh ids, nodes (or grid cell offsets), leaf references for the space partitions, and a
//! [`StructureInfo`] uniform. A BVH's nodes go up in the device layout asked for
//! ([`GpuLayout`]).

use rayscope_core::Primitive;
use std::borrow::Cow;

use rayscope_core::accel::bvh::{CwBvh, TwoBoxBvh};
use rayscope_core::geometry::{Aabb, Triangle};
use rayscope_core::select::{Structure, StructureOf};

use crate::buffers::{storage, uniform};
use crate::context::{GpuContext, GpuError};
use crate::layout::{BvhNode, GpuTriangle, KdNode, OctNode, StructureInfo};
use crate::shaders::{Family, GpuLayout};

/// A structure's buffers on the device.
pub struct GpuStructure {
    /// Which traversal kernel reads it.
    pub kind: Family,
    /// How its nodes lie in device memory (always [`GpuLayout::Bvh2`] but for a BVH).
    pub layout: GpuLayout,
    /// Group 0's buffers, in the order of [`crate::bindings::group0`] for `kind` and `layout`.
    pub buffers: Vec<wgpu::Buffer>,
    /// Bytes uploaded.
    pub bytes: u64,
}

fn info(bounds: Aabb, node_count: usize) -> StructureInfo {
    let (lo, hi) = if bounds.is_empty() { ([0.0; 3], [0.0; 3]) } else { (bounds.min.into(), bounds.max.into()) };
    StructureInfo { lo, hi, node_count: node_count as u32, ..Default::default() }
}

impl GpuStructure {
    /// Flatten and upload `s`. Buffers over the device's per-buffer limit are refused with a
    /// message naming the buffer, its size and the limit.
    /// A BVH goes up in `layout`; the other structures have one layout.
    pub fn upload(ctx: &GpuContext, s: &Structure, layout: GpuLayout) -> Result<Self, GpuError> {
        match s {
            Structure::MollerTrumbore(s) => Self::upload_of(ctx, s, layout),
            Structure::Watertight(s) => Self::upload_of(ctx, s, layout),
        }
    }

    /// The buffers are the same for either triangle test: the kernel decides.
    fn upload_of<P: Primitive + Into<Triangle>>(
        ctx: &GpuContext,
        s: &StructureOf<P>,
        layout: GpuLayout,
    ) -> Result<Self, GpuError> {
        let mut used = GpuLayout::Bvh2;
        let tris = |prims: &[P]| prims.iter().map(|&p| GpuTriangle::from(&p.into())).collect::<Vec<_>>();
        let mut triangles = None;
        let (kind, triangles, ids, nodes, refs, info) = match s {
            StructureOf::Bvh(b) => {
                let binary = &b.bvh().nodes;
                let bounds = binary.first().map_or(Aabb::EMPTY, |n| n.bounds());
                let mut i = info(bounds, binary.len());
                let mut ids = Cow::Borrowed(b.ids());
                let nodes = match layout {
                    GpuLayout::Bvh2 => storage(ctx, "BVH nodes", binary, BvhNode::default())?,
                    GpuLayout::Cwbvh => {
                        let bounds: Vec<_> = b.primitives().iter().map(Primitive::bounds).collect();
                        let tree = CwBvh::new(b.bvh(), &bounds).map_err(|e| GpuError::Limit(e.to_string()))?;
                        // Triangles in the order the leaves index them.
                        let prims = b.primitives();
                        triangles =
                            Some(tree.order.iter().map(|&k| GpuTriangle::from(&prims[k as usize].into())).collect());
                        ids = Cow::Owned(tree.order.iter().map(|&k| b.ids()[k as usize]).collect());
                        i = info(tree.bounds, tree.nodes.len());
                        storage(ctx, "compressed BVH nodes", &tree.nodes, Default::default())?
                    }
                    GpuLayout::Bvh2x => {
                        let tree = TwoBoxBvh::new(b.bvh()).map_err(|e| GpuError::Limit(e.to_string()))?;
                        (i.root, i.count_bits) = (tree.root, tree.count_bits);
                        storage(ctx, "two-box BVH nodes", &tree.nodes, Default::default())?
                    }
                };
                used = layout;
                (Family::Bvh, triangles.take().unwrap_or_else(|| tris(b.primitives())), ids, nodes, None, i)
            }
            StructureOf::KdTree(k) => {
                let nodes = storage(ctx, "k-d tree nodes", k.nodes(), KdNode::default())?;
                (
                    Family::KdTree,
                    tris(k.primitives()),
                    k.ids().into(),
                    nodes,
                    Some(k.refs()),
                    info(k.bounds(), k.nodes().len()),
                )
            }
            StructureOf::Grid(g) => {
                let nodes = storage(ctx, "grid cell offsets", g.cell_start(), 0u32)?;
                let mut i = info(g.bounds(), g.cell_count());
                i.res = g.resolution().to_array();
                i.cell_size = g.cell_size().to_array();
                i.inv_cell_size = g.inv_cell_size().to_array();
                (Family::Grid, tris(g.primitives()), g.ids().into(), nodes, Some(g.cell_refs()), i)
            }
            StructureOf::Octree(o) => {
                let bounds = o.nodes().first().map_or(Aabb::EMPTY, |n| n.bounds());
                let nodes = storage(ctx, "octree nodes", o.nodes(), OctNode::default())?;
                (
                    Family::Octree,
                    tris(o.primitives()),
                    o.ids().into(),
                    nodes,
                    Some(o.refs()),
                    info(bounds, o.nodes().len()),
                )
            }
        };
        let mut buffers = vec![
            storage(ctx, "triangles", &triangles, GpuTriangle::default())?,
            storage(ctx, "primitive ids", &ids, 0u32)?,
            nodes,
        ];
        if let Some(refs) = refs {
            buffers.push(storage(ctx, "leaf references", refs, 0u32)?);
        }
        buffers.push(uniform(ctx, "structure info", &info));
        debug_assert_eq!(buffers.len(), crate::bindings::group0(kind, used).len(), "{kind:?} {used:?}");
        let bytes = buffers.iter().map(|b| b.size()).sum();
        Ok(Self { kind, layout: used, buffers, bytes })
    }
}
