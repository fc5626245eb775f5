//! Uniform grid: the box of the mesh cut into equal cells, each listing the primitives that
//! really cross it (triangle–box test), walked cell by cell along a ray with the 3D DDA of
//! Amanatides & Woo, "A Fast Voxel Traversal Algorithm for Ray Tracing" (Eurographics 1987).
//!
//! Layout (`Grid` here: compact cell offsets + primitive index lists), build (`build.rs`), the
//! walk (`walk.rs`, public because the viewer draws it), ray queries (`traverse.rs`) and the
//! closest-point search by expanding shells (`closest.rs`) live apart.

mod build;
mod closest;
mod traverse;
mod walk;

use std::time::Duration;

use glam::{UVec3, Vec3};

use crate::geometry::Aabb;

pub use walk::{CellVisit, GridWalk};

/// How fine the grid is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridParams {
    /// Cells per primitive (λ): about `λ · N` cells in all, shaped to the box (the heuristic
    /// of Cleary & Wyvill 1988, as summarised by Pharr et al.). Typical values are 1 to 4.
    pub density: f32,
    /// Explicit cells per axis, overriding `density`.
    pub resolution: Option<[u32; 3]>,
}

impl Default for GridParams {
    fn default() -> Self {
        Self { density: 2.0, resolution: None }
    }
}

/// Most cells a grid may have (cell offsets alone take 4 bytes each: 64 MiB).
pub const MAX_CELLS: u64 = 1 << 24;

/// A grid lists at most `REFS_PER_PRIMITIVE · N + REF_SLACK` primitive references: a
/// resolution whose primitives' boxes would cover more cells than that (an upper bound on the
/// references) is coarsened until they fit, so build time and memory stay O(N) on any input
/// (thousands of identical or coplanar triangles, a resolution of 10^8 cells along one axis).
pub const REFS_PER_PRIMITIVE: u64 = 32;
/// See [`REFS_PER_PRIMITIVE`].
pub const REF_SLACK: u64 = 1 << 20;

/// A built uniform grid over primitives `P`.
#[derive(Clone, Debug)]
pub struct Grid<P> {
    bounds: Aabb,
    res: UVec3,
    cell_size: Vec3,
    /// `1 / cell_size`, 0 on a flat axis (one cell, zero thickness).
    inv_cell_size: Vec3,
    /// Cell `c` holds `cell_prims[cell_start[c] .. cell_start[c + 1]]`.
    cell_start: Vec<u32>,
    cell_prims: Vec<u32>,
    prims: Vec<P>,
    ids: Vec<u32>,
    build_time: Duration,
    /// The resolution asked for, when the reference budget made the grid coarser.
    coarsened_from: Option<UVec3>,
}

impl<P> Grid<P> {
    /// Cells per axis.
    pub fn resolution(&self) -> UVec3 {
        self.res
    }

    /// The grid's box (the primitives' bounds).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Width of a cell on each axis.
    pub fn cell_size(&self) -> Vec3 {
        self.cell_size
    }

    /// `1 / cell_size`, 0 on a flat axis.
    pub fn inv_cell_size(&self) -> Vec3 {
        self.inv_cell_size
    }

    /// Cell `c` (linear index) holds `cell_refs()[cell_start()[c] .. cell_start()[c + 1]]`.
    pub fn cell_start(&self) -> &[u32] {
        &self.cell_start
    }

    /// Every cell's primitive indices (into [`Self::primitives`]), cell after cell.
    pub fn cell_refs(&self) -> &[u32] {
        &self.cell_prims
    }

    /// The primitives, in build-input order.
    pub fn primitives(&self) -> &[P] {
        &self.prims
    }

    /// Mesh ids of [`Self::primitives`].
    pub fn ids(&self) -> &[u32] {
        &self.ids
    }

    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cell_start.len().saturating_sub(1)
    }

    /// Linear index of a cell.
    pub fn cell_index(&self, c: UVec3) -> usize {
        ((c.z * self.res.y + c.y) * self.res.x + c.x) as usize
    }

    /// Box of a cell.
    pub fn cell_box(&self, c: UVec3) -> Aabb {
        let lo = self.bounds.min + c.as_vec3() * self.cell_size;
        let hi = if c.cmpeq(self.res - 1).all() { self.bounds.max } else { lo + self.cell_size };
        Aabb::new(lo, hi.min(self.bounds.max))
    }

    /// Indices (into the grid's primitive list, i.e. the build input) of a cell's primitives.
    pub fn cell_primitives(&self, c: UVec3) -> &[u32] {
        let i = self.cell_index(c);
        &self.cell_prims[self.cell_start[i] as usize..self.cell_start[i + 1] as usize]
    }

    /// The cell holding `p`, clamped to the grid.
    pub fn cell_of(&self, p: Vec3) -> UVec3 {
        let f = ((p - self.bounds.min) * self.inv_cell_size).floor();
        let max = (self.res - 1).as_vec3();
        f.clamp(Vec3::ZERO, max).as_uvec3()
    }
}
