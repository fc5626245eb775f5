use rayon::prelude::*;

use super::leaf_packs::PackedWide;
use super::{BuildParams, Bvh, Bvh4, Bvh8, build};
use crate::Primitive;

/// The memory layout BVH queries traverse on the CPU.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Layout {
    /// 32-byte binary nodes, depth first: what the builders make and the GPU flattens.
    Bvh2,
    /// The four-wide collapse ([`Bvh4`], 128-byte nodes).
    Bvh4,
    /// The eight-wide collapse ([`Bvh8`], 256-byte nodes, AVX2 where the CPU has it): the
    /// fastest on the CPU, so the default.
    #[default]
    Bvh8,
}

impl Layout {
    /// Every layout.
    pub const ALL: [Layout; 3] = [Layout::Bvh2, Layout::Bvh4, Layout::Bvh8];

    /// The name the CLI and the reports use.
    pub fn name(self) -> &'static str {
        match self {
            Layout::Bvh2 => "bvh2",
            Layout::Bvh4 => "bvh4",
            Layout::Bvh8 => "bvh8",
        }
    }
}

/// A wide layout collapsed from the tree, with its leaf packs, when the BVH traverses one
/// (CPU only: the GPU flattens the binary nodes and never pays for these).
#[derive(Clone, Debug)]
pub(super) enum Wide<K> {
    /// Rays traverse the binary tree.
    None,
    /// Rays traverse the four-wide collapse.
    Four(PackedWide<4, K>),
    /// Rays traverse the eight-wide collapse.
    Eight(PackedWide<8, K>),
}

/// A BVH together with its primitives in leaf order: what queries run on.
///
/// The accel owns its copy of the primitives (reordered once at build time, so leaves read
/// contiguous memory); `ids` maps each back to its index in the mesh as loaded.
#[derive(Clone, Debug)]
pub struct BvhAccel<P: Primitive> {
    pub(super) bvh: Bvh,
    pub(super) prims: Vec<P>,
    pub(super) ids: Vec<u32>,
    /// The wide collapse of `bvh` ray queries traverse instead, if any.
    pub(super) wide: Wide<P::Pack>,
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
        Self { bvh, prims, ids, wide: Wide::None }
    }

    /// Traverse rays on `layout`, collapsed from the tree: same answers, fewer memory fetches
    /// per ray. Counters then count wide nodes and a box per slot.
    pub fn with_layout(mut self, layout: Layout) -> Self {
        self.wide = match layout {
            Layout::Bvh2 => Wide::None,
            Layout::Bvh4 => Wide::Four(PackedWide::new(Bvh4::collapse(&self.bvh), &self.bvh, &self.prims)),
            Layout::Bvh8 => Wide::Eight(PackedWide::new(Bvh8::collapse(&self.bvh), &self.bvh, &self.prims)),
        };
        self
    }

    /// The layout rays traverse.
    pub fn layout(&self) -> Layout {
        match self.wide {
            Wide::None => Layout::Bvh2,
            Wide::Four(_) => Layout::Bvh4,
            Wide::Eight(_) => Layout::Bvh8,
        }
    }

    /// The four-wide layout and its leaf packs, when rays traverse it.
    pub fn wide4(&self) -> Option<&PackedWide<4, P::Pack>> {
        match &self.wide {
            Wide::Four(w) => Some(w),
            _ => None,
        }
    }

    /// The eight-wide layout and its leaf packs, when rays traverse it.
    pub fn wide8(&self) -> Option<&PackedWide<8, P::Pack>> {
        match &self.wide {
            Wide::Eight(w) => Some(w),
            _ => None,
        }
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
