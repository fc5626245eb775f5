//! glTF 2.0 (`.gltf` with external or embedded buffers, `.glb`) through the `gltf` crate.

use std::path::Path;

use glam::{Mat4, Vec3};
use gltf::mesh::Mode;

use super::{Mesh, MeshError, check_indices};

/// All meshes of the default scene (else the first scene; else every mesh untransformed), with
/// node transforms applied, in document order of the scene's node traversal.
pub(super) fn load(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    // The gltf crate can panic on some malformed inputs (arithmetic on header lengths); a panic
    // here becomes an error naming the file, never a crash.
    std::panic::catch_unwind(|| load_inner(path, bytes))
        .unwrap_or_else(|_| Err(MeshError::new(path, "malformed glTF (the parser failed on it)")))
}

fn load_inner(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let err = |m: String| MeshError::new(path, m);
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice(bytes).map_err(|e| err(format!("invalid glTF: {e}")))?;
    let buffers =
        gltf::import_buffers(&document, path.parent(), blob).map_err(|e| err(format!("cannot load buffers: {e}")))?;

    let mut positions = Vec::new();
    let mut faces = Vec::new();
    let mut add_mesh = |mesh: gltf::Mesh, transform: Mat4| -> Result<(), MeshError> {
        let mesh_name = mesh.name().map_or_else(|| format!("mesh {}", mesh.index()), |n| format!("mesh '{n}'"));
        for prim in mesh.primitives() {
            let what = format!("{mesh_name} primitive {}", prim.index());
            add_primitive(path, &what, &prim, &buffers, transform, &mut positions, &mut faces)?;
        }
        Ok(())
    };

    let scene = document.default_scene().or_else(|| document.scenes().next());
    match scene {
        Some(scene) => {
            let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
            stack.reverse();
            while let Some((node, parent)) = stack.pop() {
                let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
                if let Some(mesh) = node.mesh() {
                    add_mesh(mesh, world)?;
                }
                let children: Vec<_> = node.children().map(|c| (c, world)).collect();
                stack.extend(children.into_iter().rev());
            }
        }
        None => {
            for mesh in document.meshes() {
                add_mesh(mesh, Mat4::IDENTITY)?;
            }
        }
    }
    Ok(Mesh::new("", positions, faces))
}

fn add_primitive(
    path: &Path,
    what: &str,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    transform: Mat4,
    positions: &mut Vec<Vec3>,
    faces: &mut Vec<[u32; 3]>,
) -> Result<(), MeshError> {
    let err = |m: String| MeshError::new(path, format!("{what}: {m}"));
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let local: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| err("has no POSITION attribute".into()))?
        .map(|p| transform.transform_point3(Vec3::from_array(p)))
        .collect();
    let count = local.len();
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..count as u32).collect(),
    };
    let mut tris = Vec::with_capacity(indices.len() / 3);
    match prim.mode() {
        Mode::Triangles => {
            if !indices.len().is_multiple_of(3) {
                return Err(err(format!("{} indices is not a multiple of 3", indices.len())));
            }
            tris.extend(indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
        }
        Mode::TriangleStrip => {
            for i in 2..indices.len() {
                let (a, b, c) = (indices[i - 2], indices[i - 1], indices[i]);
                tris.push(if i % 2 == 0 { [a, b, c] } else { [b, a, c] });
            }
        }
        Mode::TriangleFan => super::fan(&indices, &mut tris),
        other => {
            return Err(err(format!("mode {other:?} is not triangles; only triangle primitives are supported")));
        }
    }
    check_indices(path, what, &tris, count)?;
    let base = positions.len() as u32;
    positions.extend(local);
    faces.extend(tris.into_iter().map(|f| f.map(|i| i + base)));
    Ok(())
}
