//! rayscope-core: geometry, meshes and CPU acceleration structures, with no GPU code.
//!
//! - [`geometry`]: rays, boxes, triangles (Möller–Trumbore and watertight), spheres, planes.
//! - [`mesh`]: loading glTF, PLY and OBJ into a [`mesh::Mesh`]; procedural test scenes.
//! - [`accel`]: the structures and the [`accel::Accel`] query trait.
//! - [`workload`]: the standard rays and points of `docs/workloads.md`, and their file formats.
//! - [`render`]: images without a GPU: camera, traced frames, shading, heatmaps with a legend.
//! - [`select`]: build any structure by its `--accel` name.
//! - [`output`]: output files written whole or not at all.

#![warn(missing_docs)]

pub mod accel;
pub mod geometry;
pub mod mesh;
pub mod output;
mod primitive;
pub mod render;
pub mod select;
pub mod shape;
pub mod shape_terms;
pub mod workload;

pub use primitive::{Pack, Primitive, Unpacked};
