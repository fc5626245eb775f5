//! Build any structure by its `--accel` name, so the CLI, viewer and tests share one table.

use crate::Primitive;
use crate::accel::bvh::{BuildParams, Builder, BvhAccel};
use crate::accel::grid::{Grid, GridParams};
use crate::accel::kdtree::{KdParams, KdSplit, KdTree};
use crate::accel::octree::{Octree, OctreeParams};
use crate::accel::{Accel, AsShape, Framed, Inspect, brute::BruteForce};
use crate::geometry::{Aabb, Triangle, UnitFrame, WatertightTriangle};
use crate::mesh::Mesh;

/// Every `--accel` name that builds a real structure, in table order.
pub const ACCEL_NAMES: &[&str] =
    &["bvh-sah", "bvh-sweep", "bvh-median", "bvh-midpoint", "kd-sah", "kd-median", "grid", "octree"];

/// Which triangle test the structure uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TriangleTest {
    /// Möller–Trumbore: the fast default.
    #[default]
    MollerTrumbore,
    /// Woop, Benthin & Wald 2013: no cracks on shared edges.
    Watertight,
}

/// Options for [`build`] beyond the structure's name.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BuildOptions {
    /// BVH settings (the builder field is overridden by the name).
    pub bvh: BuildParams,
    /// Triangle test.
    pub triangle_test: TriangleTest,
    /// Uniform grid settings.
    pub grid: GridParams,
    /// Octree settings.
    pub octree: OctreeParams,
    /// k-d tree settings (the split field is overridden by the name).
    pub kd: KdParams,
    /// Traverse BVHs on the four-wide layout ([`crate::accel::bvh::Bvh4`]).
    pub wide: bool,
}

/// Build the structure called `name` (one of [`ACCEL_NAMES`] or `brute`) over the mesh's usable
/// triangles.
pub fn build(mesh: &Mesh, name: &str, options: &BuildOptions) -> Result<Box<dyn Accel>, String> {
    let (tris, ids) = mesh.triangles();
    match options.triangle_test {
        TriangleTest::MollerTrumbore => build_over(&tris, &ids, name, options),
        TriangleTest::Watertight => build_over(&watertight(&tris), &ids, name, options),
    }
}

/// Build the structure called `name` over any primitives (`ids[i]` reported for `prims[i]`):
/// triangles of either test, or the mixed [`crate::shape::Shape`]s of a lecture scene.
///
/// The structure is built in the [`UnitFrame`] of the primitives' bounds and answers in world
/// units ([`Framed`]), so that answers do not depend on the unit the mesh was modelled in.
pub fn build_over<P: Primitive>(
    prims: &[P],
    ids: &[u32],
    name: &str,
    options: &BuildOptions,
) -> Result<Box<dyn Accel>, String> {
    let frame = frame_of(prims);
    if frame.is_identity() {
        return build_unframed(prims, ids, name, options);
    }
    let local: Vec<P> = prims.iter().map(|p| p.in_frame(&frame)).collect();
    Ok(Box::new(Framed::new(build_unframed(&local, ids, name, options)?, frame)))
}

fn build_unframed<P: Primitive>(
    prims: &[P],
    ids: &[u32],
    name: &str,
    options: &BuildOptions,
) -> Result<Box<dyn Accel>, String> {
    let kd = |split| KdTree::build(prims, ids, &KdParams { split, ..options.kd });
    Ok(match name {
        "brute" => Box::new(BruteForce::new(prims.to_vec(), ids.to_vec())),
        "grid" => Box::new(Grid::build(prims, ids, &options.grid)),
        "kd-sah" => Box::new(kd(KdSplit::Sah)),
        "kd-median" => Box::new(kd(KdSplit::Median)),
        "octree" => Box::new(Octree::build(prims, ids, &options.octree)),
        _ => {
            let builder = Builder::from_label(name).ok_or_else(|| {
                format!("unknown structure '{name}' (expected one of: {}, brute)", ACCEL_NAMES.join(", "))
            })?;
            finish(BvhAccel::build(prims, ids, &BuildParams { builder, ..options.bvh }), options)
        }
    })
}

/// A structure kept as its concrete type: what the GPU crate flattens (over triangles) and the
/// viewer inspects (node boxes, cells, split planes), over any primitive.
#[derive(Clone, Debug)]
pub enum StructureOf<P> {
    /// One of the BVH builders.
    Bvh(BvhAccel<P>),
    /// A k-d tree.
    KdTree(KdTree<P>),
    /// A uniform grid.
    Grid(Grid<P>),
    /// An octree.
    Octree(Octree<P>),
}

/// A structure over Möller–Trumbore triangles: what the GPU crate flattens.
pub type Structure = StructureOf<Triangle>;

impl Structure {
    /// Build the structure called `name` (one of [`ACCEL_NAMES`]) over the mesh's usable
    /// triangles; `options.triangle_test` must be Möller–Trumbore.
    pub fn build(mesh: &Mesh, name: &str, options: &BuildOptions) -> Result<Self, String> {
        if options.triangle_test != TriangleTest::MollerTrumbore {
            return Err("this path uses the Möller–Trumbore triangle test; drop --watertight".into());
        }
        let (tris, ids) = mesh.triangles();
        Self::build_over(&tris, &ids, name, options)
    }

    /// [`Self::build`] over the mesh's triangles in the [`UnitFrame`] of their bounds, which is
    /// returned with it: for callers that scale queries themselves (the GPU crate), so that
    /// answers do not depend on the mesh's unit.
    pub fn build_in_frame(mesh: &Mesh, name: &str, options: &BuildOptions) -> Result<(Self, UnitFrame), String> {
        if options.triangle_test != TriangleTest::MollerTrumbore {
            return Err("this path uses the Möller–Trumbore triangle test; drop --watertight".into());
        }
        let (tris, ids) = mesh.triangles();
        let frame = frame_of(&tris);
        let local: Vec<Triangle> = tris.iter().map(|t| t.in_frame(&frame)).collect();
        Ok((Self::build_over(&local, &ids, name, options)?, frame))
    }
}

/// The frame of the primitives' bounds.
fn frame_of<P: Primitive>(prims: &[P]) -> UnitFrame {
    UnitFrame::for_bounds(&prims.iter().fold(Aabb::EMPTY, |b, p| b.union(p.bounds())))
}

impl<P: Primitive + AsShape> StructureOf<P> {
    /// Build the structure called `name` (one of [`ACCEL_NAMES`]) over `prims`, reporting
    /// `ids[i]` for `prims[i]`.
    pub fn build_over(prims: &[P], ids: &[u32], name: &str, options: &BuildOptions) -> Result<Self, String> {
        let kd = |split| KdTree::build(prims, ids, &KdParams { split, ..options.kd });
        Ok(match name {
            "grid" => StructureOf::Grid(Grid::build(prims, ids, &options.grid)),
            "octree" => StructureOf::Octree(Octree::build(prims, ids, &options.octree)),
            "kd-sah" => StructureOf::KdTree(kd(KdSplit::Sah)),
            "kd-median" => StructureOf::KdTree(kd(KdSplit::Median)),
            _ => {
                let builder = Builder::from_label(name).ok_or_else(|| {
                    format!("unknown structure '{name}' (expected one of: {})", ACCEL_NAMES.join(", "))
                })?;
                let bvh = BvhAccel::build(prims, ids, &BuildParams { builder, ..options.bvh });
                StructureOf::Bvh(if options.wide { bvh.with_wide_layout() } else { bvh })
            }
        })
    }

    /// The structure's answers about the nodes and primitives a recording names.
    pub fn inspect(&self) -> &dyn Inspect {
        match self {
            StructureOf::Bvh(s) => s,
            StructureOf::KdTree(s) => s,
            StructureOf::Grid(s) => s,
            StructureOf::Octree(s) => s,
        }
    }

    /// The structure behind the common query interface.
    pub fn accel(&self) -> &dyn Accel {
        match self {
            StructureOf::Bvh(s) => s,
            StructureOf::KdTree(s) => s,
            StructureOf::Grid(s) => s,
            StructureOf::Octree(s) => s,
        }
    }
}

fn finish<P: Primitive>(bvh: BvhAccel<P>, options: &BuildOptions) -> Box<dyn Accel> {
    Box::new(if options.wide { bvh.with_wide_layout() } else { bvh })
}

fn watertight(tris: &[Triangle]) -> Vec<WatertightTriangle> {
    tris.iter().copied().map(WatertightTriangle).collect()
}
