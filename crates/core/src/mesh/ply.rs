//! Stanford PLY (ASCII, binary little- and big-endian) through `ply-rs-bw`; polygon faces are
//! fan-triangulated.

use std::path::Path;

use glam::Vec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{Encoding, Header, Property, PropertyAccess, PropertyAccessResult, PropertyType, ScalarType};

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

/// A face's vertex list as read, or why it cannot be one.
#[derive(Default)]
struct Face(Option<Result<Vec<u32>, String>>);

/// The vertex list of a list property: indices must not be negative.
fn indices(p: &Property) -> Result<Vec<u32>, String> {
    fn signed<T: Copy + Into<i64>>(v: &[T]) -> Result<Vec<u32>, String> {
        let neg = v.iter().map(|&x| x.into()).find(|&x: &i64| x < 0);
        neg.map_or_else(
            || Ok(v.iter().map(|&x| x.into() as u32).collect()),
            |x| Err(format!("negative vertex index {x}")),
        )
    }
    match p {
        Property::ListChar(v) => signed(v),
        Property::ListShort(v) => signed(v),
        Property::ListInt(v) => signed(v),
        _ => p.to_u32_list().ok_or_else(|| "vertex_indices is not a list of integers".to_string()),
    }
}

impl PropertyAccess for Face {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, p: Property) -> PropertyAccessResult {
        if name != "vertex_indices" && name != "vertex_index" {
            return PropertyAccessResult::Ignored;
        }
        self.0 = Some(indices(&p));
        PropertyAccessResult::Set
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
    super::guard::guarded(path, "PLY", || load_inner(path, bytes))
}

fn load_inner(path: &Path, bytes: &[u8]) -> Result<Mesh, MeshError> {
    let err = |m: String| MeshError::new(path, m);
    let mut reader = Reader::new(bytes);
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| err(format!("invalid PLY header: {}", one_line(&e))))?;
    if let Some(v) = header.elements.get("vertex") {
        for axis in ["x", "y", "z"] {
            if !v.properties.contains_key(axis) {
                return Err(err(format!("the 'vertex' element has no '{axis}' property")));
            }
        }
    }

    check_counts(&header, reader.get_ref().len()).map_err(err)?;

    let mut vertices: Option<Vec<Vertex>> = None;
    let mut polygons: Option<Vec<Face>> = None;
    for element in header.elements.values() {
        let what = |e| err(format!("element '{}': {}", element.name, one_line(&e)));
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
    let rest = reader.get_ref();
    let blank = header.encoding == Encoding::Ascii && rest.iter().all(u8::is_ascii_whitespace);
    if !(rest.is_empty() || blank) {
        let counts: Vec<String> = header.elements.values().map(|e| format!("{} {}", e.count, e.name)).collect();
        return Err(err(format!(
            "{} bytes after the last element (the header declares {}: are the counts right?)",
            rest.len(),
            counts.join(", ")
        )));
    }
    let vertices = vertices.ok_or_else(|| err("no 'vertex' element".into()))?;
    let polygons = polygons.unwrap_or_default();
    let positions: Vec<Vec3> = vertices.iter().map(|v| Vec3::from_array(v.0)).collect();
    let mut faces = Vec::with_capacity(polygons.len());
    let mut short = 0;
    for (i, face) in polygons.iter().enumerate() {
        let list = face.0.as_ref().ok_or_else(|| err(format!("face {i} has no vertex_indices list")))?;
        let list = list.as_ref().map_err(|why| err(format!("face {i}: {why}")))?;
        if let Some(bad) = list.iter().find(|&&v| v as usize >= positions.len()) {
            let n = positions.len();
            return Err(err(format!("face {i} uses vertex index {bad}, but there are only {n} vertices")));
        }
        short += (list.len() < 3) as usize;
        fan(list, &mut faces);
    }
    let mut mesh = Mesh::new("", positions, faces);
    mesh.skipped_elements = short;
    Ok(mesh)
}

/// Every element's record count must fit in the bytes after the header (each record takes at
/// least a line in ASCII, its scalars and list counts in binary): a header declaring 4 billion
/// records of no properties would otherwise have the parser collect them without reading a
/// byte, until memory runs out.
fn check_counts(header: &Header, remaining: usize) -> Result<(), String> {
    let size = |t: &ScalarType| match t {
        ScalarType::Char | ScalarType::UChar => 1,
        ScalarType::Short | ScalarType::UShort => 2,
        ScalarType::Int | ScalarType::UInt | ScalarType::Float => 4,
        ScalarType::Double => 8,
    };
    for e in header.elements.values() {
        let least: usize = match header.encoding {
            Encoding::Ascii => 1,
            _ => e
                .properties
                .values()
                .map(|p| match &p.data_type {
                    PropertyType::Scalar(t) => size(t),
                    PropertyType::List(count, _) => size(count),
                })
                .sum(),
        };
        if e.count > 0 && e.properties.is_empty() {
            return Err(format!("the header declares {} '{}' records with no properties", e.count, e.name));
        }
        if e.count.saturating_mul(least) > remaining {
            return Err(format!(
                "the header declares {} '{}' records, which cannot fit in the {remaining} bytes after it",
                e.count, e.name
            ));
        }
    }
    Ok(())
}

/// The parser's error in one line: its first line, the record it could not read, and the
/// innermost cause; ASCII `nan`/`inf` (which the PLY grammar does not allow) named as such.
fn one_line(e: &impl std::fmt::Display) -> String {
    let text = e.to_string();
    let mut lines = text.lines().map(str::trim);
    let first = lines.next().unwrap_or_default().trim_end_matches('.').to_string();
    let mut record = None;
    let mut cause = None;
    for l in lines {
        if let Some(r) = l.strip_prefix("String: '") {
            record = Some(r.trim_end_matches('\'').trim().to_string());
        } else if let Some(c) = l.strip_prefix("Error: ") {
            cause = Some(c.trim_end_matches('.').to_string());
        }
    }
    let non_finite = record.as_deref().and_then(|r| {
        r.split_whitespace().find(|w| w.parse::<f64>().is_ok_and(|x| !x.is_finite())).map(str::to_string)
    });
    match (&record, non_finite) {
        (Some(_), Some(word)) => {
            format!("{first}: '{word}' is not a PLY number (ASCII PLY allows finite numbers only)")
        }
        (Some(r), None) => format!("{first}: cannot read '{r}'"),
        (None, _) => cause.map_or(first.clone(), |c| format!("{first} ({c})")),
    }
}
