//! Wavefront OBJ through `tobj`: every object and group, polygons fan-triangulated.

use std::path::Path;

use glam::Vec3;

use super::{Mesh, MeshError, check_indices};

pub(super) fn load(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (text, skipped) = normalized(bytes);
    let mut reader = &text[..];
    // Materials are not needed; an empty material set keeps a missing .mtl from failing the load.
    let (models, _) = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        tobj::load_obj_buf(&mut reader, &options, |_| Ok(Default::default()))
    }))
    .map_err(|_| MeshError::new(path, "malformed OBJ (the parser failed on it)"))?
    .map_err(|e| MeshError::new(path, format!("invalid OBJ: {e}")))?;

    let mut positions = Vec::new();
    let mut faces = Vec::new();
    for model in models {
        let m = &model.mesh;
        if !m.positions.len().is_multiple_of(3) {
            return Err(MeshError::new(path, format!("object '{}': truncated vertex list", model.name)));
        }
        let local: Vec<Vec3> = m.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        let tris: Vec<[u32; 3]> = m.indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        check_indices(path, &format!("object '{}'", model.name), &tris, local.len())?;
        let base = positions.len() as u32;
        positions.extend(local);
        faces.extend(tris.into_iter().map(|f| f.map(|i| i + base)));
    }
    let mut mesh = Mesh::new("", positions, faces);
    mesh.skipped_elements = skipped;
    Ok(mesh)
}

/// The file as tobj should read it: without a UTF-8 byte-order mark (which would hide the first
/// record), with `\n` line ends (old Mac files end lines with `\r` alone, which tobj reads as
/// one long line), and without polyline (`l`) and point (`p`) records, which are not surfaces
/// (tobj would make triangles of them). Returns the text and the records skipped.
fn normalized(bytes: &[u8]) -> (Vec<u8>, usize) {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut out = Vec::with_capacity(bytes.len() + 1);
    let mut skipped = 0;
    for line in bytes.split(|&b| b == b'\n' || b == b'\r') {
        let record = line.trim_ascii_start();
        let keyword = record.split(|b| b.is_ascii_whitespace()).next().unwrap_or_default();
        if keyword == b"l" || keyword == b"p" {
            skipped += 1;
            continue;
        }
        out.extend_from_slice(line);
        out.push(b'\n');
    }
    (out, skipped)
}
