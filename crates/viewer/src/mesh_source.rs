//! Where meshes come from: a file, or a model bundled into the binary.

use std::path::Path;

use rayscope_core::mesh::{Format, Mesh};

const BUNNY: &[u8] = include_bytes!("../../../assets/models/bunny.ply");
const TEAPOT: &[u8] = include_bytes!("../../../assets/models/teapot.ply");

/// Load `name`: `bunny` and `teapot` are the bundled models and `sphere:N` a tessellated unit
/// sphere of about N triangles (when no such file exists; for scale tests); anything else is a
/// path.
pub fn load(name: &str) -> Result<Mesh, String> {
    if let Some(n) = name.strip_prefix("sphere:").filter(|_| !Path::new(name).exists()) {
        let n: u64 = n.parse().map_err(|_| format!("{name}: expected sphere:N, N a triangle count"))?;
        if !(8..=50_000_000).contains(&n) {
            return Err(format!("{name}: the triangle count must be between 8 and 50,000,000"));
        }
        // 2·stacks·slices triangles (less the poles' degenerate ones), slices = 2·stacks.
        let stacks = ((n as f64 / 4.0).sqrt().round() as u32).max(2);
        return Ok(rayscope_core::mesh::scenes::sphere(stacks, 2 * stacks, 1.0, 0.0, 1));
    }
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
