//! Triangle meshes: loading (glTF, PLY, OBJ), validation, and procedural test scenes.
//!
//! A [`Mesh`] keeps every face as loaded, in file order, so that primitive indices match other
//! tools (see `docs/workloads.md`); faces that are degenerate or non-finite are listed as dropped and
//! never reach a structure.

mod gltf;
mod guard;
mod obj;
mod ply;
pub mod scenes;

use std::path::Path;

use glam::Vec3;
use rayon::prelude::*;

use crate::geometry::{Aabb, Triangle};
pub use guard::caught_panics;

/// A load failure: the file and what is wrong with it, printed as `path: message`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct MeshError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl MeshError {
    /// An error about `path`.
    pub fn new(path: &Path, message: impl Into<String>) -> Self {
        Self { path: path.display().to_string(), message: message.into() }
    }
}

/// Mesh file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// glTF 2.0, `.gltf` or `.glb`.
    Gltf,
    /// Stanford PLY.
    Ply,
    /// Wavefront OBJ.
    Obj,
}

impl Format {
    /// The format a file name's extension says.
    pub fn from_path(path: &Path) -> Result<Self, MeshError> {
        let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("gltf" | "glb") => Ok(Self::Gltf),
            Some("ply") => Ok(Self::Ply),
            Some("obj") => Ok(Self::Obj),
            _ => Err(MeshError::new(path, "unknown mesh format (expected .gltf, .glb, .ply or .obj)")),
        }
    }
}

/// A triangle mesh as loaded, with the faces a structure may use.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// File name or scene name.
    pub name: String,
    /// Vertex positions (after node transforms, for glTF).
    pub positions: Vec<Vec3>,
    /// Every face as loaded, in order; a face's position here is its primitive index.
    pub faces: Vec<[u32; 3]>,
    /// Indices into `faces` of the usable ones (finite, non-zero area).
    pub kept: Vec<u32>,
    /// Faces dropped for zero area.
    pub dropped_degenerate: usize,
    /// Faces dropped for a NaN or infinite coordinate.
    pub dropped_non_finite: usize,
    /// Records that are not faces (OBJ polylines `l` and points `p`, PLY faces of fewer than
    /// three vertices), skipped and counted.
    pub skipped_elements: usize,
}

impl Mesh {
    /// A mesh from positions and faces. Indices must be in range (loaders check and report
    /// them with the file name); degenerate and non-finite faces are found and counted here.
    pub fn new(name: impl Into<String>, positions: Vec<Vec3>, faces: Vec<[u32; 3]>) -> Self {
        let mut mesh = Self { name: name.into(), positions, faces, ..Default::default() };
        for (i, f) in mesh.faces.iter().enumerate() {
            let tri = mesh.triangle_of(*f);
            if !(tri.v0.is_finite() && tri.v1.is_finite() && tri.v2.is_finite()) {
                mesh.dropped_non_finite += 1;
            } else if tri.area() == 0.0 {
                mesh.dropped_degenerate += 1;
            } else {
                mesh.kept.push(i as u32);
            }
        }
        mesh
    }

    /// A mesh from a list of triangles (three fresh vertices each).
    pub fn from_triangles(name: impl Into<String>, tris: &[Triangle]) -> Self {
        let positions = tris.iter().flat_map(|t| [t.v0, t.v1, t.v2]).collect();
        let faces = (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
        Self::new(name, positions, faces)
    }

    /// Load a `.gltf`, `.glb`, `.ply` or `.obj` file, chosen by extension.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, MeshError> {
        let path = path.as_ref();
        let format = Format::from_path(path)?;
        let bytes = std::fs::read(path).map_err(|e| MeshError::new(path, format!("cannot read: {e}")))?;
        Self::load_bytes(path, &bytes, format)
    }

    /// Load a mesh held in memory. `path` names it in errors and, for `.gltf`, is where
    /// external buffers are looked up.
    pub fn load_bytes(path: &Path, bytes: &[u8], format: Format) -> Result<Self, MeshError> {
        let mut mesh = match format {
            Format::Gltf => gltf::load(path, bytes),
            Format::Ply => ply::load(path, bytes),
            Format::Obj => obj::load(path, bytes),
        }?;
        mesh.name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
        Ok(mesh)
    }

    fn triangle_of(&self, [a, b, c]: [u32; 3]) -> Triangle {
        let p = |i: u32| self.positions[i as usize];
        Triangle::new(p(a), p(b), p(c))
    }

    /// The usable triangles and their primitive indices (positions in [`Self::faces`]).
    pub fn triangles(&self) -> (Vec<Triangle>, Vec<u32>) {
        let tris = self.kept.par_iter().with_min_len(4096).map(|&i| self.triangle_of(self.faces[i as usize])).collect();
        (tris, self.kept.clone())
    }

    /// Every face as a triangle, dropped ones included (index = primitive index).
    pub fn all_triangles(&self) -> Vec<Triangle> {
        self.faces.iter().map(|&f| self.triangle_of(f)).collect()
    }

    /// Box of the finite vertices of all faces, dropped ones included: the box `docs/workloads.md`
    /// derives the standard camera and ray sets from.
    pub fn vertex_bounds(&self) -> Aabb {
        let points = self.faces.iter().flatten().map(|&i| self.positions[i as usize]);
        Aabb::from_points(points.filter(|p| p.is_finite()))
    }

    /// Faces dropped for any reason.
    pub fn dropped(&self) -> usize {
        self.dropped_degenerate + self.dropped_non_finite
    }
}

/// Check that every index of `faces` is below `vertex_count`; the error names `what` (a mesh or
/// element) and the first bad face.
pub(crate) fn check_indices(path: &Path, what: &str, faces: &[[u32; 3]], vertex_count: usize) -> Result<(), MeshError> {
    for (i, f) in faces.iter().enumerate() {
        if let Some(&bad) = f.iter().find(|&&v| v as usize >= vertex_count) {
            return Err(MeshError::new(
                path,
                format!("{what}: face {i} uses vertex index {bad}, but there are only {vertex_count} vertices"),
            ));
        }
    }
    Ok(())
}

/// Fan-triangulate a polygon `v0 v1 … vk` into `(v0, vi, vi+1)`.
pub(crate) fn fan(polygon: &[u32], out: &mut Vec<[u32; 3]>) {
    for i in 1..polygon.len().saturating_sub(1) {
        out.push([polygon[0], polygon[i], polygon[i + 1]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn degenerate_and_non_finite_faces_are_counted_not_kept() {
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y, 2.0 * Vec3::X, Vec3::new(f32::NAN, 0.0, 0.0)];
        let faces = vec![[0, 1, 2], [0, 1, 3], [0, 1, 4], [2, 1, 0]];
        let m = Mesh::new("t", positions, faces);
        assert_eq!(m.kept, vec![0, 3]);
        assert_eq!((m.dropped_degenerate, m.dropped_non_finite), (1, 1));
        let (tris, ids) = m.triangles();
        assert_eq!((tris.len(), ids), (2, vec![0, 3]));
        assert_eq!(m.vertex_bounds(), Aabb::new(Vec3::ZERO, Vec3::new(2.0, 1.0, 0.0)));
    }

    #[test]
    fn fan_triangulation() {
        let mut out = Vec::new();
        fan(&[0, 1, 2, 3, 4], &mut out);
        assert_eq!(out, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
        fan(&[0, 1], &mut out);
        assert_eq!(out.len(), 3);
    }
}
