//! Where a structure over each kind of primitive is built and becomes a trait object: here,
//! once, for the concrete primitive types.
//!
//! Generic code is compiled again in every crate that instantiates it, and a trait object's
//! vtable instantiates every query of its type where the coercion is written. Built from generic
//! code in the GPU crate and the viewer, each structure's builders and all nine of its queries
//! were compiled three times (a megabyte of machine code in the binary, seconds of every cold
//! build). The implementations below are for concrete types, so they are compiled in this crate
//! only, and other crates call them.

use super::{BuildOptions, Kind, StructureOf, make};
use crate::Primitive;
use crate::accel::brute::BruteForce;
use crate::accel::{Accel, AsShape, Inspect};
use crate::geometry::{Triangle, WatertightTriangle};
use crate::shape::Shape;

/// A primitive type whose structures this crate builds and erases to trait objects
/// (triangles under either test, and the lecture scenes' mixed shapes).
pub trait Erase: Primitive + AsShape + Sized {
    /// The structure of `kind` over `prims` (`None` for brute force).
    fn make(prims: &[Self], ids: &[u32], kind: Kind, options: &BuildOptions) -> Option<StructureOf<Self>>;
    /// Brute force over `prims`.
    fn brute(prims: &[Self], ids: &[u32]) -> Box<dyn Accel>;
    /// The structure as a boxed query interface.
    fn boxed(s: StructureOf<Self>) -> Box<dyn Accel>;
    /// The structure behind the query interface.
    fn accel(s: &StructureOf<Self>) -> &dyn Accel;
    /// The structure's answers about what a recording names.
    fn inspect(s: &StructureOf<Self>) -> &dyn Inspect;
}

macro_rules! erase_here {
    ($($p:ty),*) => {$(
        impl Erase for $p {
            #[inline(never)]
            fn make(prims: &[Self], ids: &[u32], kind: Kind, options: &BuildOptions) -> Option<StructureOf<Self>> {
                make(prims, ids, kind, options)
            }
            #[inline(never)]
            fn brute(prims: &[Self], ids: &[u32]) -> Box<dyn Accel> {
                Box::new(BruteForce::new(prims.to_vec(), ids.to_vec()))
            }
            #[inline(never)]
            fn boxed(s: StructureOf<Self>) -> Box<dyn Accel> {
                match s {
                    StructureOf::Bvh(s) => Box::new(s),
                    StructureOf::KdTree(s) => Box::new(s),
                    StructureOf::Grid(s) => Box::new(s),
                    StructureOf::Octree(s) => Box::new(s),
                }
            }
            #[inline(never)]
            fn accel(s: &StructureOf<Self>) -> &dyn Accel {
                match s {
                    StructureOf::Bvh(s) => s,
                    StructureOf::KdTree(s) => s,
                    StructureOf::Grid(s) => s,
                    StructureOf::Octree(s) => s,
                }
            }
            #[inline(never)]
            fn inspect(s: &StructureOf<Self>) -> &dyn Inspect {
                match s {
                    StructureOf::Bvh(s) => s,
                    StructureOf::KdTree(s) => s,
                    StructureOf::Grid(s) => s,
                    StructureOf::Octree(s) => s,
                }
            }
        }
    )*};
}

erase_here!(Triangle, WatertightTriangle, Shape);
