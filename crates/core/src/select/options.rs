use crate::accel::bvh::{BuildParams, Layout, MAX_BINS, MAX_LEAF, PACKED_C_TRAV};
use crate::accel::grid::GridParams;
use crate::accel::kdtree::KdParams;
use crate::accel::octree::OctreeParams;

/// Which triangle test the structure uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TriangleTest {
    /// Möller–Trumbore 1997: the textbook test. Rounds each triangle on its own, so a ray
    /// through an edge two triangles share can miss both (kept for teaching and comparison).
    MollerTrumbore,
    /// Woop, Benthin & Wald 2013: no ray passes between triangles that share an edge. The
    /// default, on the CPU and the GPU.
    #[default]
    Watertight,
}

impl TriangleTest {
    /// Both tests, default first.
    pub const ALL: [TriangleTest; 2] = [TriangleTest::Watertight, TriangleTest::MollerTrumbore];

    /// The name the CLI and the reports use (`--triangle mt|watertight`).
    pub fn name(self) -> &'static str {
        match self {
            TriangleTest::MollerTrumbore => "mt",
            TriangleTest::Watertight => "watertight",
        }
    }

    /// What users call it, for messages and the viewer.
    pub fn label(self) -> &'static str {
        match self {
            TriangleTest::MollerTrumbore => "Möller–Trumbore",
            TriangleTest::Watertight => "watertight (Woop et al.)",
        }
    }
}

/// Options for [`super::build`] beyond the structure's kind; [`BuildOptions::validate`] says
/// whether the builders take them (the CLI and the viewer both ask it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BuildOptions {
    /// BVH settings (the builder field is overridden by the kind).
    pub bvh: BuildParams,
    /// Triangle test.
    pub triangle_test: TriangleTest,
    /// Uniform grid settings.
    pub grid: GridParams,
    /// Octree settings.
    pub octree: OctreeParams,
    /// k-d tree settings (the split field is overridden by the kind).
    pub kd: KdParams,
    /// The layout BVH rays traverse on the CPU (binary, four- or eight-wide).
    pub layout: Layout,
}

impl Default for BuildOptions {
    /// The eight-wide layout with the watertight test, and the SAH constants tuned for it.
    fn default() -> Self {
        let (layout, triangle_test) = (Layout::default(), TriangleTest::default());
        Self {
            bvh: BuildParams { c_trav: Self::default_c_trav(layout), ..BuildParams::default() },
            triangle_test,
            grid: GridParams::default(),
            octree: OctreeParams::default(),
            kd: KdParams::default(),
            layout,
        }
    }
}

impl BuildOptions {
    /// These options on `layout`, with that layout's default SAH cost of a node visit.
    pub fn with_layout(self, layout: Layout) -> Self {
        let c_trav = Self::default_c_trav(layout);
        Self { layout, bvh: BuildParams { c_trav, ..self.bvh }, ..self }
    }

    /// The BVH's default SAH cost of a node visit: [`PACKED_C_TRAV`] where the wide layouts
    /// test leaves four triangles at a time (either triangle test), else 1.
    pub fn default_c_trav(layout: Layout) -> f32 {
        if layout != Layout::Bvh2 { PACKED_C_TRAV } else { 1.0 }
    }
}

use crate::accel::kdtree::MAX_DEPTH as KD_MAX_DEPTH;
use crate::accel::octree::MAX_DEPTH as OCTREE_MAX_DEPTH;

/// Largest uniform-grid density (cells per primitive).
pub const MAX_GRID_DENSITY: f32 = 64.0;

/// A build option out of its range. [`OptionError::option`] names it as the CLI spells it
/// (`bins` for `--bins`), so that each front end can say it in its own words.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptionError {
    /// Binned SAH buckets.
    #[error("must be between 2 and {MAX_BINS}, got {0}")]
    Bins(usize),
    /// BVH leaf size.
    #[error("must be between 1 and {MAX_LEAF}, got {0}")]
    MaxLeaf(usize),
    /// A cost of the SAH (`option`): traversal ≥ 0, intersection > 0, both finite.
    #[error("traversal cost must be >= 0 and intersection cost > 0 (both finite), got {0} and {1}")]
    Costs(&'static str, f32, f32),
    /// Grid density.
    #[error("must be in (0, {MAX_GRID_DENSITY}], got {0}")]
    GridDensity(f32),
    /// Grid resolution.
    #[error("every axis needs at least 1 cell, got {0:?}")]
    GridResolution([u32; 3]),
    /// k-d depth.
    #[error("must be at most {KD_MAX_DEPTH}, got {0}")]
    KdDepth(usize),
    /// Octree depth.
    #[error("must be at most {OCTREE_MAX_DEPTH}, got {0}")]
    OctreeDepth(usize),
    /// Octree leaf size.
    #[error("must be at least 1")]
    OctreeLeaf,
}

impl OptionError {
    /// The option's CLI name, without dashes.
    pub fn option(&self) -> &'static str {
        match self {
            OptionError::Bins(_) => "bins",
            OptionError::MaxLeaf(_) => "max-leaf",
            OptionError::Costs(which, ..) => which,
            OptionError::GridDensity(_) => "grid-density",
            OptionError::GridResolution(_) => "grid-res",
            OptionError::KdDepth(_) => "kd-depth",
            OptionError::OctreeDepth(_) => "octree-depth",
            OptionError::OctreeLeaf => "octree-leaf",
        }
    }
}

fn costs(which: &'static str, trav: f32, isect: f32) -> Result<(), OptionError> {
    let ok = trav >= 0.0 && isect > 0.0 && trav.is_finite() && isect.is_finite();
    if ok { Ok(()) } else { Err(OptionError::Costs(which, trav, isect)) }
}

impl BuildOptions {
    /// `Ok` when every builder takes these options as they are (none is clamped or asserted).
    pub fn validate(&self) -> Result<(), OptionError> {
        let b = &self.bvh;
        if !(2..=MAX_BINS).contains(&b.bins) {
            return Err(OptionError::Bins(b.bins));
        }
        if !(1..=MAX_LEAF).contains(&b.max_leaf_size) {
            return Err(OptionError::MaxLeaf(b.max_leaf_size));
        }
        costs("c-trav/c-isect", b.c_trav, b.c_isect)?;
        costs("kd-c-trav/kd-c-isect", self.kd.c_trav, self.kd.c_isect)?;
        let density = self.grid.density;
        if !(density > 0.0 && density <= MAX_GRID_DENSITY) {
            return Err(OptionError::GridDensity(density));
        }
        if let Some(r) = self.grid.resolution.filter(|r| r.contains(&0)) {
            return Err(OptionError::GridResolution(r));
        }
        if let Some(d) = self.kd.max_depth.filter(|&d| d > KD_MAX_DEPTH) {
            return Err(OptionError::KdDepth(d));
        }
        if let Some(d) = self.octree.max_depth.filter(|&d| d > OCTREE_MAX_DEPTH) {
            return Err(OptionError::OctreeDepth(d));
        }
        if self.octree.leaf_size == 0 {
            return Err(OptionError::OctreeLeaf);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_each_range_is_enforced() {
        assert_eq!(BuildOptions::default().validate(), Ok(()));
        let mut o = BuildOptions::default();
        o.bvh.bins = 100;
        assert_eq!(o.validate().unwrap_err().option(), "bins");
        let mut o = BuildOptions::default();
        o.kd.c_isect = f32::NAN;
        assert_eq!(o.validate().unwrap_err().option(), "kd-c-trav/kd-c-isect");
        let mut o = BuildOptions::default();
        o.grid.density = 0.0;
        assert!(o.validate().unwrap_err().to_string().contains("(0, 64]"));
        let mut o = BuildOptions::default();
        o.octree.max_depth = Some(17);
        assert_eq!(o.validate(), Err(OptionError::OctreeDepth(17)));
        for leaf in [0, MAX_LEAF + 1] {
            let mut o = BuildOptions::default();
            o.bvh.max_leaf_size = leaf;
            assert_eq!(o.validate(), Err(OptionError::MaxLeaf(leaf)));
        }
        let mut o = BuildOptions::default();
        o.bvh.max_leaf_size = MAX_LEAF;
        assert_eq!(o.validate(), Ok(()));
    }
}
