use rayon::prelude::*;

use super::{BuildParams, Bvh, Bvh4, build};
use crate::Primitive;

/// A BVH together with its primitives in leaf order: what queries run on.
///
/// The accel owns its copy of the primitives (reordered once at build time, so leaves read
/// contiguous memory); `ids` maps each back to its index in the mesh as loaded.
#[derive(Clone, Debug)]
pub struct BvhAccel<P> {
    pub(super) bvh: Bvh,
    pub(super) prims: Vec<P>,
    pub(super) ids: Vec<u32>,
    /// When set, ray queries traverse this four-wide collapse of `bvh` instead.
    pub(super) wide: Option<Bvh4>,
}

impl<P: Primitive> BvhAccel<P> {
    /// Build over `prims`, reported with the ids `ids` (same length).
    pub fn build(prims: &[P], ids: &[u32], params: &BuildParams) -> Self {
        assert_eq!(prims.len(), ids.len(), "one id per primitive");
        let start = std::time::Instant::now();
        let bvh = build::build_with(prims.len(), |i| prims[i].bounds(), params);
        let order = bvh.prim_order.par_iter().with_min_len(4096);
        let (prims, ids) = order.map(|&i| (prims[i as usize], ids[i as usize])).unzip();
        let mut bvh = bvh;
        // The whole build, boxes to reordered primitives, is what statistics report.
        bvh.build_time = start.elapsed();
        Self { bvh, prims, ids, wide: None }
    }

    /// Traverse rays on the four-wide layout ([`Bvh4`]) collapsed from the tree: same answers,
    /// fewer memory fetches per ray. Counters then count wide nodes and four boxes per node.
    pub fn with_wide_layout(mut self) -> Self {
        self.wide = Some(Bvh4::collapse(&self.bvh));
        self
    }

    /// The four-wide layout, when [`Self::with_wide_layout`] made one.
    pub fn wide(&self) -> Option<&Bvh4> {
        self.wide.as_ref()
    }

    /// The hierarchy.
    pub fn bvh(&self) -> &Bvh {
        &self.bvh
    }

    /// Primitives in leaf order (leaf `index .. index + count` ranges point here).
    pub fn primitives(&self) -> &[P] {
        &self.prims
    }

    /// Mesh ids of [`Self::primitives`].
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }
}
