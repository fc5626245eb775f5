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
        _ if !Path::new(name).exists() => Err(no_such(name)),
        _ => Mesh::load(name).map_err(|e| e.to_string()),
    }
}

/// `Err` (the message [`load`] would give) when `name` is neither a built-in model nor an
/// existing path: checked before a window opens, which then loads the file in the background.
pub fn check_exists(name: &str) -> Result<(), String> {
    let built_in = matches!(name, "bunny" | "teapot") || name.starts_with("sphere:");
    if built_in || Path::new(name).exists() { Ok(()) } else { Err(no_such(name)) }
}

/// The models named without a path.
const BUILT_IN: [&str; 3] = ["bunny", "teapot", "sphere:N"];

/// "No such file", with the built-in names and the nearest of them when it is a likely typo.
fn no_such(name: &str) -> String {
    let near = BUILT_IN.iter().map(|b| (edit_distance(name, b.trim_end_matches(":N")), b)).min();
    let hint = match near {
        Some((d, b)) if d <= 2 => format!("; did you mean '{}'?", b.trim_end_matches(":N")),
        _ => String::new(),
    };
    format!("{name}: no such file (built-in models: {}){hint}", BUILT_IN.join(", "))
}

/// Levenshtein distance, for typo hints on short names.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (diagonal + (ca != cb) as usize).min(row[j] + 1).min(row[j + 1] + 1);
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}
