//! Build any structure by its [`Kind`], so the CLI, viewer and tests share one table.

mod erase;
mod kind;
mod options;

pub use erase::Erase;
pub use kind::{Family, Kind};
pub use options::{BuildOptions, MAX_GRID_DENSITY, OptionError, TriangleTest};

use crate::accel::bvh::{BuildParams, Bvh, BvhAccel, Layout};
use crate::accel::grid::Grid;
use crate::accel::kdtree::{KdParams, KdTree};
use crate::accel::octree::Octree;
use crate::accel::{Accel, Framed, Inspect};
use crate::geometry::{Aabb, LANES, Triangle, UnitFrame, WatertightTriangle};
use crate::mesh::Mesh;
use crate::{Pack, Primitive};

/// Why a structure was not built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// An option out of range (see [`BuildOptions::validate`]).
    #[error("--{option}: {0}", option = .0.option())]
    Options(#[from] OptionError),
    /// Brute force asked for where a structure is needed (the GPU, the inspectors).
    #[error("brute force has no structure to flatten or inspect: choose one of {}", structure_names())]
    NoStructure,
}

fn structure_names() -> String {
    Kind::STRUCTURES.map(Kind::name).join(", ")
}

/// Build a structure of `kind` over the mesh's usable triangles.
pub fn build(mesh: &Mesh, kind: Kind, options: &BuildOptions) -> Result<Box<dyn Accel>, BuildError> {
    let (tris, ids) = mesh.triangles();
    match options.triangle_test {
        TriangleTest::MollerTrumbore => build_over(&tris, &ids, kind, options),
        TriangleTest::Watertight => build_over(&watertight(&tris), &ids, kind, options),
    }
}

/// Build a structure of `kind` over any primitives (`ids[i]` reported for `prims[i]`):
/// triangles of either test, or the mixed [`crate::shape::Shape`]s of a lecture scene.
///
/// The structure is built in the [`UnitFrame`] of the primitives' bounds and answers in world
/// units ([`Framed`]), so that answers do not depend on the unit the mesh was modelled in.
pub fn build_over<P: Erase>(
    prims: &[P],
    ids: &[u32],
    kind: Kind,
    options: &BuildOptions,
) -> Result<Box<dyn Accel>, BuildError> {
    options.validate()?;
    let frame = frame_of(prims);
    // Meshes within 2^±24 of unit size trace exactly unframed (no product of their coordinates
    // leaves f32's normal range), and the frame's per-ray step costs measurable speed.
    if frame.exponent.abs() <= 24 {
        return Ok(build_unframed(prims, ids, kind, options));
    }
    let local: Vec<P> = prims.iter().map(|p| p.in_frame(&frame)).collect();
    Ok(Box::new(Framed::new(build_unframed(&local, ids, kind, options), frame)))
}

fn build_unframed<P: Erase>(prims: &[P], ids: &[u32], kind: Kind, options: &BuildOptions) -> Box<dyn Accel> {
    match P::make(prims, ids, kind, options) {
        Some(s) => P::boxed(s),
        None => P::brute(prims, ids),
    }
}

/// A structure kept as its concrete type: what the GPU crate flattens (over triangles) and the
/// viewer inspects (node boxes, cells, split planes), over any primitive.
#[derive(Clone, Debug)]
pub enum StructureOf<P: Primitive> {
    /// One of the BVH builders.
    Bvh(BvhAccel<P>),
    /// A k-d tree.
    KdTree(KdTree<P>),
    /// A uniform grid.
    Grid(Grid<P>),
    /// An octree.
    Octree(Octree<P>),
}

/// A structure over a mesh's triangles with the triangle test its queries use: what the GPU
/// crate flattens (its kernels run either test) and the viewer inspects.
#[derive(Clone, Debug)]
pub enum Structure {
    /// Tested with Möller–Trumbore.
    MollerTrumbore(StructureOf<Triangle>),
    /// Tested with the watertight test (the default).
    Watertight(StructureOf<WatertightTriangle>),
}

impl Structure {
    /// Build a structure of `kind` (not brute force) over the mesh's usable triangles, with
    /// the options' triangle test.
    pub fn build(mesh: &Mesh, kind: Kind, options: &BuildOptions) -> Result<Self, BuildError> {
        let (tris, ids) = mesh.triangles();
        Self::build_over(&tris, &ids, kind, options)
    }

    /// [`Self::build`] over the mesh's triangles in the [`UnitFrame`] of their bounds, which is
    /// returned with it: for callers that scale queries themselves (the GPU crate), so that
    /// answers do not depend on the mesh's unit.
    pub fn build_in_frame(mesh: &Mesh, kind: Kind, options: &BuildOptions) -> Result<(Self, UnitFrame), BuildError> {
        let (tris, ids) = mesh.triangles();
        let frame = frame_of(&tris);
        let local: Vec<Triangle> = tris.iter().map(|t| t.in_frame(&frame)).collect();
        Ok((Self::build_over(&local, &ids, kind, options)?, frame))
    }

    fn build_over(tris: &[Triangle], ids: &[u32], kind: Kind, options: &BuildOptions) -> Result<Self, BuildError> {
        Ok(match options.triangle_test {
            TriangleTest::MollerTrumbore => {
                Structure::MollerTrumbore(StructureOf::build_over(tris, ids, kind, options)?)
            }
            TriangleTest::Watertight => {
                Structure::Watertight(StructureOf::build_over(&watertight(tris), ids, kind, options)?)
            }
        })
    }

    /// The triangle test its queries use.
    pub fn test(&self) -> TriangleTest {
        match self {
            Structure::MollerTrumbore(_) => TriangleTest::MollerTrumbore,
            Structure::Watertight(_) => TriangleTest::Watertight,
        }
    }

    /// The structure behind the common query interface.
    pub fn accel(&self) -> &dyn Accel {
        match self {
            Structure::MollerTrumbore(s) => s.accel(),
            Structure::Watertight(s) => s.accel(),
        }
    }

    /// The structure's answers about the nodes and primitives a recording names.
    pub fn inspect(&self) -> &dyn Inspect {
        match self {
            Structure::MollerTrumbore(s) => s.inspect(),
            Structure::Watertight(s) => s.inspect(),
        }
    }

    /// The hierarchy, when it is a BVH.
    pub fn bvh(&self) -> Option<&Bvh> {
        match self {
            Structure::MollerTrumbore(s) => s.bvh(),
            Structure::Watertight(s) => s.bvh(),
        }
    }
}

/// The frame of the primitives' bounds.
fn frame_of<P: Primitive>(prims: &[P]) -> UnitFrame {
    UnitFrame::for_bounds(&prims.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bounds())))
}

impl<P: Erase> StructureOf<P> {
    /// Build a structure of `kind` (not brute force) over `prims`, reporting `ids[i]` for
    /// `prims[i]`.
    pub fn build_over(prims: &[P], ids: &[u32], kind: Kind, options: &BuildOptions) -> Result<Self, BuildError> {
        options.validate()?;
        P::make(prims, ids, kind, options).ok_or(BuildError::NoStructure)
    }

    /// The hierarchy, when it is a BVH.
    pub fn bvh(&self) -> Option<&Bvh> {
        match self {
            StructureOf::Bvh(s) => Some(s.bvh()),
            _ => None,
        }
    }

    /// The structure's answers about the nodes and primitives a recording names.
    pub fn inspect(&self) -> &dyn Inspect {
        P::inspect(self)
    }

    /// The structure behind the common query interface.
    pub fn accel(&self) -> &dyn Accel {
        P::accel(self)
    }
}

/// The one table from kind to builder; `None` for brute force. Instantiated only by
/// [`Erase`]'s implementations.
fn make<P: Primitive>(prims: &[P], ids: &[u32], kind: Kind, options: &BuildOptions) -> Option<StructureOf<P>> {
    if let Some(builder) = kind.builder() {
        // Leaves the wide layouts pack are costed per four-lane test.
        let packed = options.layout != Layout::Bvh2 && <P::Pack as Pack<P>>::PACKED;
        let leaf_lanes = if packed { LANES } else { 1 };
        let bvh = BvhAccel::build(prims, ids, &BuildParams { builder, leaf_lanes, ..options.bvh });
        return Some(StructureOf::Bvh(bvh.with_layout(options.layout)));
    }
    if let Some(split) = kind.kd_split() {
        return Some(StructureOf::KdTree(KdTree::build(prims, ids, &KdParams { split, ..options.kd })));
    }
    match kind {
        Kind::Grid => Some(StructureOf::Grid(Grid::build(prims, ids, &options.grid))),
        Kind::Octree => Some(StructureOf::Octree(Octree::build(prims, ids, &options.octree))),
        _ => None,
    }
}

fn watertight(tris: &[Triangle]) -> Vec<WatertightTriangle> {
    tris.iter().copied().map(WatertightTriangle).collect()
}
