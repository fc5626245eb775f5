//! Where meshes come from: a file, or a model bundled into the binary.

use std::path::Path;

use rayscope_core::mesh::{Format, Mesh};

const BUNNY: &[u8] = include_bytes!("../../../assets/models/bunny.ply");
const TEAPOT: &[u8] = include_bytes!("../../../assets/models/teapot.ply");

/// Load `name`: `bunny` and `teapot` are the bundled models (when no such file exists), anything
/// else is a path.
pub fn load(name: &str) -> Result<Mesh, String> {
    let bundled = match name {
        "bunny" => Some(("bunny.ply", BUNNY)),
        "teapot" => Some(("teapot.ply", TEAPOT)),
        _ => None,
    };
    match bundled {
        Some((file, bytes)) if !Path::new(name).exists() => {
            Mesh::load_bytes(Path::new(file), bytes, Format::Ply).map_err(|e| e.to_string())
        }
        _ => Mesh::load(name).map_err(|e| e.to_string()),
    }
}
