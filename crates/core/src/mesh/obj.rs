//! Wavefront OBJ through `tobj`: every object and group, polygons fan-triangulated.

use std::path::Path;

use glam::Vec3;

use super::{Mesh, MeshError, check_indices};

pub(super) fn load(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (text, skipped) = normalized(bytes);
    let mut reader = &text[..];
    // Materials are not needed; an empty material set keeps a missing .mtl from failing the load.
    let (models, _) = super::guard::guarded(path, "OBJ", || {
        tobj::load_obj_buf(&mut reader, &options, |_| Ok(Default::default())).map_err(|e| {
            let place = locate(&text, &e).map_or(String::new(), |(n, line)| format!("line {n} '{line}': "));
            MeshError::new(path, format!("invalid OBJ: {place}{e}"))
        })
    })?;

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
/// one long line), without polyline (`l`) and point (`p`) records, which are not surfaces
/// (tobj would make triangles of them), and with positions only: normals and texture
/// coordinates (`vn`, `vt`, and the `/vt/vn` of face corners) are not used here, and tobj's
/// handling of their indices overflows on hostile files. Returns the text and the records
/// skipped.
fn normalized(bytes: &[u8]) -> (Vec<u8>, usize) {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let mut out = Vec::with_capacity(bytes.len() + 1);
    let mut skipped = 0;
    let mut rest = bytes;
    while !rest.is_empty() {
        let end = rest.iter().position(|&b| b == b'\n' || b == b'\r').unwrap_or(rest.len());
        let (line, after) = rest.split_at(end);
        // One line end: `\r\n`, `\n` or `\r`.
        rest = after.strip_prefix(b"\r\n").or_else(|| after.get(1..)).unwrap_or_default();
        let mut fields = line.split(|b| b.is_ascii_whitespace()).filter(|f| !f.is_empty());
        match fields.next().unwrap_or_default() {
            // Left as blank lines, so that line numbers stay the file's.
            b"l" | b"p" => skipped += 1,
            b"vn" | b"vt" => {}
            b"f" => {
                out.push(b'f');
                for corner in fields {
                    out.push(b' ');
                    out.extend(corner.split(|&b| b == b'/').next().unwrap_or_default());
                }
            }
            _ => out.extend_from_slice(line),
        }
        out.push(b'\n');
    }
    (out, skipped)
}

/// The first record of `text` (as [`normalized`] gave it to tobj, line for line the file's)
/// that would raise `e`: tobj reports what is wrong but not where.
fn locate(text: &[u8], e: &tobj::LoadError) -> Option<(usize, String)> {
    use tobj::LoadError as E;
    let text = String::from_utf8_lossy(text);
    let mut vertices = 0i64;
    let numbers = |fields: &[&str], n: usize| fields.len() >= n && fields[..n].iter().all(|f| f.parse::<f32>().is_ok());
    for (i, line) in text.lines().enumerate() {
        let fields: Vec<&str> = line.split_whitespace().collect();
        let Some((&keyword, rest)) = fields.split_first() else { continue };
        let index = |token: &str| token.split('/').next().and_then(|v| v.parse::<i64>().ok());
        let bad = match (keyword, e) {
            ("v", _) => {
                vertices += 1;
                matches!(e, E::PositionParseError) && !numbers(rest, 3)
            }
            ("vn", E::NormalParseError) => !numbers(rest, 3),
            ("vt", E::TexcoordParseError) => !numbers(rest, 1),
            ("f", E::FaceParseError | E::InvalidPolygon) => rest.len() < 3 || rest.iter().any(|t| index(t).is_none()),
            ("f", E::FaceVertexOutOfBounds) => {
                rest.iter().filter_map(|t| index(t)).any(|v| v == 0 || v > vertices || -v > vertices)
            }
            _ => false,
        };
        if bad {
            return Some((i + 1, line.trim().chars().take(60).collect()));
        }
    }
    None
}
