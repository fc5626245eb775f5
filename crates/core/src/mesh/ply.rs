//! Stanford PLY (ASCII, binary little- and big-endian) through `ply-rs-bw`; polygon faces are
//! fan-triangulated.

use std::path::Path;

use glam::Vec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Property, PropertyAccess, PropertyAccessResult};

use super::{Mesh, MeshError, fan};

#[derive(Default)]
struct Vertex([f32; 3]);

impl PropertyAccess for Vertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        let axis = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return PropertyAccessResult::Ignored,
        };
        match p.to_f32_lossy() {
            Some(v) => {
                self.0[axis] = v;
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::UnsupportedType,
        }
    }
}

#[derive(Default)]
struct Face(Option<Vec<u32>>);

impl PropertyAccess for Face {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        match p.to_u32_list() {
            Some(list) => {
                self.0 = Some(list);
                PropertyAccessResult::Set
            }
            None => PropertyAccessResult::UnsupportedType,
        }
    }
}

/// Consumes elements other than vertices and faces.
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Skip
    }
}

pub(super) fn load(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    // Malformed input must become an error naming the file, even if the parser panics on it.
    std::panic::catch_unwind(|| load_inner(path, bytes))
        .unwrap_or_else(|_| Err(MeshError::new(path, "malformed PLY (the parser failed on it)")))
}

fn load_inner(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let err = |m: String| MeshError::new(path, m);
    let mut reader = Reader::new(bytes);
    let header = Parser::<Skip>::new().read_header(&mut reader).map_err(|e| err(format!("invalid PLY header: {e}")))?;

    let mut vertices: Option<Vec<Vertex>> = None;
    let mut polygons: Option<Vec<Face>> = None;
    for element in header.elements.values() {
        let what = |e| err(format!("element '{}': {e}", element.name));
        match element.name.as_str() {
            "vertex" => {
                vertices = Some(
                    Parser::<Vertex>::new().read_payload_for_element(&mut reader, element, &header).map_err(what)?,
                )
            }
            "face" => {
                polygons =
                    Some(Parser::<Face>::new().read_payload_for_element(&mut reader, element, &header).map_err(what)?)
            }
            _ => {
                Parser::<Skip>::new().read_payload_for_element(&mut reader, element, &header).map_err(what)?;
            }
        }
    }
    let vertices = vertices.ok_or_else(|| err("no 'vertex' element".into()))?;
    let polygons = polygons.unwrap_or_default();
    let positions: Vec<Vec3> = vertices.iter().map(|v| Vec3::from_array(v.0)).collect();
    let mut faces = Vec::with_capacity(polygons.len());
    for (i, face) in polygons.iter().enumerate() {
        let list = face.0.as_ref().ok_or_else(|| err(format!("face {i} has no vertex_indices list")))?;
        if let Some(bad) = list.iter().find(|&&v| v as usize >= positions.len()) {
            let n = positions.len();
            return Err(err(format!("face {i} uses vertex index {bad}, but there are only {n} vertices")));
        }
        fan(list, &mut faces);
    }
    Ok(Mesh::new("", positions, faces))
}
