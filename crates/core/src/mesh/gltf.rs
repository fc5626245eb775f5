//! glTF 2.0 (`.gltf` with external or embedded buffers, `.glb`) through the `gltf` crate.

use std::path::Path;

use glam::{Mat4, Vec3};
use gltf::mesh::Mode;

use super::{Mesh, MeshError, check_indices};

/// The GLB container's framing (glTF 2.0 §4.4): the header's length is the file's, and each
/// chunk fits in what remains, so that a cut or padded file says where it is wrong.
fn check_glb(bytes: &[u8]) -> Result<(), String> {
    let word = |at: usize| bytes.get(at..at + 4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize);
    let (Some(version), Some(length)) = (word(4), word(8)) else {
        return Err(format!("the 12-byte header is cut off ({} bytes)", bytes.len()));
    };
    if version != 2 {
        return Err(format!("container version {version} (expected 2)"));
    }
    if length != bytes.len() {
        return Err(format!("the header says the file is {length} bytes, but it is {} bytes", bytes.len()));
    }
    let mut at = 12;
    let mut chunk = 0;
    while at < bytes.len() {
        let (Some(len), Some(kind)) = (word(at), word(at + 4)) else {
            return Err(format!("chunk {chunk}'s 8-byte header at byte {at} is cut off"));
        };
        let name = match kind {
            0x4E4F534A => "JSON",
            0x004E4942 => "BIN",
            _ => "unknown",
        };
        let left = bytes.len() - at - 8;
        if len > left {
            return Err(format!("chunk {chunk} ({name}) at byte {at} declares {len} bytes, but only {left} follow"));
        }
        at += 8 + len;
        chunk += 1;
    }
    if chunk == 0 {
        return Err("no JSON chunk".into());
    }
    Ok(())
}

/// All meshes of the default scene (else the first scene; else every mesh untransformed), with
/// node transforms applied, in document order of the scene's node traversal.
pub(super) fn load(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    // The gltf crate can panic on some malformed inputs (arithmetic on header lengths); a panic
    // here becomes an error naming the file, never a crash.
    super::guard::guarded(path, "glTF", || load_inner(path, bytes))
}

fn load_inner(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let err = |m: String| MeshError::new(path, m);
    if bytes.starts_with(b"glTF") {
        check_glb(bytes).map_err(|m| err(format!("invalid GLB: {m}")))?;
    }
    let invalid = |e: gltf::Error| err(format!("invalid glTF: {e}"));
    let gltf::Gltf { document, blob } = gltf::Gltf::from_slice_without_validation(bytes).map_err(invalid)?;
    // gltf-json's validation indexes the accessor list with POSITION unchecked (a panic on a
    // file naming a missing accessor): checked here first.
    let json = document.into_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            let position = prim.attributes.get(&gltf::json::validation::Checked::Valid(gltf::Semantic::Positions));
            if let Some(a) = position.filter(|a| a.value() >= json.accessors.len()) {
                return Err(err(format!(
                    "mesh {m} primitive {p}: POSITION names accessor {}, but there are {} accessors",
                    a.value(),
                    json.accessors.len()
                )));
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(invalid)?;
    check_buffer_uris(path, &document)?;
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
            // glTF node hierarchies are trees: a node reached twice is a cycle (which would
            // never end) or a node with two parents (which could multiply without bound).
            let mut reached = vec![false; document.nodes().len()];
            while let Some((node, parent)) = stack.pop() {
                if std::mem::replace(&mut reached[node.index()], true) {
                    return Err(err(format!(
                        "node {} is reached twice in scene {}: the node hierarchy has a cycle or a node with two parents (glTF requires a tree)",
                        node.index(),
                        scene.index()
                    )));
                }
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
    let position = prim.get(&gltf::Semantic::Positions).ok_or_else(|| err("has no POSITION attribute".into()))?;
    use gltf::accessor::{DataType, Dimensions};
    if position.dimensions() != Dimensions::Vec3 || position.data_type() != DataType::F32 {
        return Err(err(format!(
            "POSITION accessor {} is {:?} of {:?}; glTF positions are VEC3 of FLOAT",
            position.index(),
            position.dimensions(),
            position.data_type()
        )));
    }
    check_accessor(&position, buffers).map_err(|m| err(format!("POSITION {m}")))?;
    if let Some(ix) = prim.indices() {
        let int = matches!(ix.data_type(), DataType::U8 | DataType::U16 | DataType::U32);
        if ix.dimensions() != Dimensions::Scalar || !int {
            return Err(err(format!(
                "index accessor {} is {:?} of {:?}; glTF indices are SCALAR unsigned integers",
                ix.index(),
                ix.dimensions(),
                ix.data_type()
            )));
        }
        check_accessor(&ix, buffers).map_err(|m| err(format!("indices {m}")))?;
    }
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

/// Refuse buffer URIs that leave the model's folder (an absolute path, `..`, another scheme):
/// a model must not make the tool read files elsewhere (`/etc/passwd` as vertex data).
/// Embedded `data:` URIs and files beside the model (or below it) are fine.
fn check_buffer_uris(path: &Path, document: &gltf::Document) -> Result<(), MeshError> {
    for buffer in document.buffers() {
        let gltf::buffer::Source::Uri(uri) = buffer.source() else { continue };
        if uri.starts_with("data:") {
            continue;
        }
        let p = Path::new(uri);
        let outside = p.is_absolute()
            || uri.contains(':')
            || uri.starts_with('/')
            || uri.starts_with('\\')
            || p.components().any(|c| matches!(c, std::path::Component::ParentDir))
            || uri.contains("%2e%2e")
            || uri.contains("%2E%2E");
        if outside {
            return Err(MeshError::new(
                path,
                format!(
                    "buffer {}: the URI '{uri}' points outside the model's folder; copy the file beside the model",
                    buffer.index()
                ),
            ));
        }
    }
    Ok(())
}

/// Check that an accessor's elements lie inside its buffer view and the view inside its
/// buffer, so that reading it cannot run past the data (the gltf crate would stop early and
/// the loader would report a wrong cause).
fn check_accessor(a: &gltf::Accessor, buffers: &[gltf::buffer::Data]) -> Result<(), String> {
    let view =
        a.view().ok_or_else(|| format!("accessor {} has no buffer view (sparse accessors are not read)", a.index()))?;
    let elem = a.size();
    let stride = view.stride().unwrap_or(elem);
    let need = match a.count() {
        // The spec's minimum; the gltf crate's reader would underflow on 0.
        0 => return Err(format!("accessor {} has count 0 (glTF requires at least 1)", a.index())),
        n => a.offset() + (n - 1) * stride + elem,
    };
    if stride < elem || need > view.length() {
        return Err(format!(
            "accessor {} needs {need} bytes of buffer view {} ({} bytes long, stride {stride})",
            a.index(),
            view.index(),
            view.length()
        ));
    }
    let have = buffers.get(view.buffer().index()).map_or(0, |b| b.0.len());
    if view.offset() + view.length() > have {
        return Err(format!(
            "buffer view {} ends at byte {} of buffer {}, which holds {have}",
            view.index(),
            view.offset() + view.length(),
            view.buffer().index()
        ));
    }
    Ok(())
}
