//! Loaders on the shipped models and on malformed files: correct counts for good files, an
//! error naming the file for bad ones, never a panic.

use std::path::{Path, PathBuf};

use glam::Vec3;
use rayscope_core::mesh::Mesh;

fn model(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../assets/models").join(name)
}

fn scratch(name: &str, bytes: &[u8]) -> PathBuf {
    // In the target folder's scratch space (removed by `cargo clean`), not the system's.
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("loaders-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    path
}

fn load_err(path: &Path) -> String {
    let e = Mesh::load(path).expect_err("malformed file must not load").to_string();
    assert!(e.contains(path.file_name().unwrap().to_str().unwrap()), "error does not name the file: {e}");
    e
}

#[test]
fn shipped_models_load_with_their_documented_counts() {
    for (file, tris, verts) in
        [("teapot.ply", 992, 792), ("teapot.glb", 992, 792), ("bunny.ply", 3674, 1839), ("bunny.glb", 3674, 1839)]
    {
        let m = Mesh::load(model(file)).unwrap();
        assert_eq!(m.faces.len(), tris, "{file}");
        assert_eq!(m.positions.len(), verts, "{file}");
        assert!(m.kept.len() + m.dropped() == tris);
    }
    // The PLY and glTF copies hold the same triangles in the same order.
    for name in ["teapot", "bunny"] {
        let a = Mesh::load(model(&format!("{name}.ply"))).unwrap().all_triangles();
        let b = Mesh::load(model(&format!("{name}.glb"))).unwrap().all_triangles();
        for (x, y) in a.iter().zip(&b) {
            assert!((x.v0 - y.v0).length() + (x.v1 - y.v1).length() + (x.v2 - y.v2).length() < 1e-4, "{name}");
        }
    }
}

const ASCII_QUAD: &str = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

#[test]
fn ply_polygons_are_fan_triangulated() {
    let m = Mesh::load(scratch("quad.ply", ASCII_QUAD.as_bytes())).unwrap();
    assert_eq!(m.faces, vec![[0, 1, 2], [0, 2, 3]]);
}

fn binary_ply(big_endian: bool) -> Vec<u8> {
    let format = if big_endian { "binary_big_endian" } else { "binary_little_endian" };
    let mut b = format!(
        "ply\nformat {format} 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n\
         element face 1\nproperty list uchar uint vertex_indices\nend_header\n"
    )
    .into_bytes();
    let f = |v: f32| {
        if big_endian { v.to_be_bytes() } else { v.to_le_bytes() }
    };
    let u = |v: u32| {
        if big_endian { v.to_be_bytes() } else { v.to_le_bytes() }
    };
    for v in [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0, 0.0] {
        b.extend(f(v));
    }
    b.push(3);
    for i in [0, 1, 2] {
        b.extend(u(i));
    }
    b
}

#[test]
fn binary_ply_in_both_endiannesses() {
    for big in [false, true] {
        let m = Mesh::load(scratch(&format!("tri-{big}.ply"), &binary_ply(big))).unwrap();
        assert_eq!(m.positions, vec![Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)]);
        assert_eq!(m.faces, vec![[0, 1, 2]]);
    }
}

#[test]
fn malformed_ply_files_are_errors_that_name_the_file() {
    let full = binary_ply(false);
    load_err(&scratch("truncated.ply", &full[..full.len() - 5]));
    let wrong_count = ASCII_QUAD.replace("element vertex 4", "element vertex 9");
    load_err(&scratch("wrong-count.ply", wrong_count.as_bytes()));
    let bad_index = ASCII_QUAD.replace("4 0 1 2 3", "4 0 1 2 99");
    let e = load_err(&scratch("bad-index.ply", bad_index.as_bytes()));
    assert!(e.contains("99"), "{e}");
    load_err(&scratch("garbage.ply", b"\x00\xff not a ply file at all \x13\x37"));
    load_err(&scratch("empty.ply", b""));
    load_err(&scratch("no-vertices.ply", b"ply\nformat ascii 1.0\nend_header\n"));
}

#[test]
fn obj_loads_and_rejects_bad_indices() {
    let m = Mesh::load(scratch("quad.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")).unwrap();
    assert_eq!(m.faces.len(), 2);
    load_err(&scratch("bad-index.obj", b"v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n"));
    load_err(&scratch("garbage.obj", b"v 0 0 zero\nf a b c\n"));
}

/// A glTF document with one embedded buffer (three vertices, optional indices).
fn gltf_doc(mode: u32, indices: &[u16], translation: [f32; 3]) -> String {
    let mut buf = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        buf.extend(v.to_le_bytes());
    }
    for &i in indices {
        buf.extend(i.to_le_bytes());
    }
    let uri = format!("data:application/octet-stream;base64,{}", base64::encode(&buf));
    let index_part = if indices.is_empty() { String::new() } else { ", \"indices\": 1".into() };
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0]}}],
        "nodes": [{{"mesh": 0, "translation": [{}, {}, {}]}}],
        "meshes": [{{"name": "m", "primitives": [{{"attributes": {{"POSITION": 0}}, "mode": {mode}{index_part}}}]}}],
        "buffers": [{{"byteLength": {}, "uri": "{uri}"}}],
        "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": {}}}],
        "accessors": [
          {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]}},
          {{"bufferView": 1, "componentType": 5123, "count": {}, "type": "SCALAR"}}]}}"#,
        translation[0],
        translation[1],
        translation[2],
        buf.len(),
        (2 * indices.len()).max(2),
        indices.len().max(1)
    )
}

#[test]
fn gltf_node_transforms_apply_and_bad_files_are_errors() {
    let m = Mesh::load(scratch("moved.gltf", gltf_doc(4, &[0, 1, 2], [5.0, 0.0, 0.0]).as_bytes())).unwrap();
    assert_eq!(m.faces.len(), 1);
    assert_eq!(m.positions[1], Vec3::new(6.0, 0.0, 0.0));
    let e = load_err(&scratch("lines.gltf", gltf_doc(1, &[0, 1], [0.0; 3]).as_bytes()));
    assert!(e.contains("not triangles"), "{e}");
    let e = load_err(&scratch("bad-index.gltf", gltf_doc(4, &[0, 1, 9], [0.0; 3]).as_bytes()));
    assert!(e.contains("vertex index 9") && e.contains("mesh 'm'"), "{e}");
    load_err(&scratch("garbage.glb", b"glTF\x02\x00\x00\x00\x05\x00\x00\x00garbage"));
    load_err(&scratch("garbage.gltf", b"{ not json"));
    let glb = std::fs::read(model("teapot.glb")).unwrap();
    load_err(&scratch("truncated.glb", &glb[..glb.len() / 2]));
}

#[test]
fn unknown_extensions_and_missing_files_are_errors() {
    load_err(&scratch("mesh.stl", b"solid"));
    let e = Mesh::load("/definitely/not/here.ply").unwrap_err().to_string();
    assert!(e.contains("not/here.ply"));
}

/// `gltf_doc` with one piece of its text replaced (the test fails if the piece is missing).
fn gltf_edited(from: &str, to: &str) -> String {
    let doc = gltf_doc(4, &[0, 1, 2], [0.0; 3]);
    assert!(doc.contains(from), "{from} not in {doc}");
    doc.replace(from, to)
}

#[test]
fn gltf_cycles_bad_accessors_and_outside_uris_are_one_line_errors() {
    let nodes = r#""nodes": [{"mesh": 0, "translation": [0, 0, 0]}]"#;
    for (name, to, roots) in [
        ("cycle", r#""nodes": [{"mesh": 0, "children": [1]}, {"children": [0]}]"#, "[0]"),
        ("self-child", r#""nodes": [{"mesh": 0, "children": [0]}]"#, "[0]"),
        ("two-parents", r#""nodes": [{"children": [2]}, {"children": [2]}, {"mesh": 0}]"#, "[0, 1]"),
    ] {
        let scene = format!(r#""scenes": [{{"nodes": {roots}}}]"#);
        let doc = gltf_edited(nodes, to).replace(r#""scenes": [{"nodes": [0]}]"#, &scene);
        let e = load_err(&scratch(&format!("{name}.gltf"), doc.as_bytes()));
        assert!(e.contains("is reached twice") && e.contains(&format!("{name}.gltf")), "{name}: {e}");
    }
    let vec3 = r#""count": 3, "type": "VEC3""#;
    let e = load_err(&scratch("vec2.gltf", gltf_edited(vec3, r#""count": 3, "type": "VEC2""#).as_bytes()));
    assert!(e.contains("POSITION accessor 0 is Vec2") && e.contains("VEC3 of FLOAT"), "{e}");
    let e = load_err(&scratch("overrun.gltf", gltf_edited(vec3, r#""count": 4, "type": "VEC3""#).as_bytes()));
    assert!(e.contains("accessor 0 needs 48 bytes of buffer view 0 (36 bytes long"), "{e}");
    let e = load_err(&scratch(
        "float-index.gltf",
        gltf_edited(r#""componentType": 5123"#, r#""componentType": 5126"#).as_bytes(),
    ));
    assert!(e.contains("index accessor 1 is Scalar of F32"), "{e}");
    let doc = gltf_doc(4, &[0, 1, 2], [0.0; 3]);
    let start = doc.find(r#""uri": ""#).unwrap() + 8;
    let end = start + doc[start..].find('"').unwrap();
    for uri in ["../outside.bin", "/etc/passwd", "file:///etc/passwd", "a/../../b.bin"] {
        let e = load_err(&scratch("outside.gltf", format!("{}{uri}{}", &doc[..start], &doc[end..]).as_bytes()));
        assert!(e.contains(&format!("the URI '{uri}' points outside the model's folder")), "{uri}: {e}");
    }
}

#[test]
fn obj_byte_order_marks_old_mac_line_ends_and_polylines_load_right() {
    let plain = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\n";
    let reference = Mesh::load(scratch("plain.obj", plain.as_bytes())).unwrap();
    assert_eq!(reference.faces, vec![[0, 1, 2]]);
    assert_eq!(reference.positions[1], Vec3::new(1.0, 0.0, 0.0));
    let bom = format!("\u{feff}{plain}");
    let cr = plain.replace('\n', "\r");
    let crlf = plain.replace('\n', "\r\n");
    for (name, text) in [("bom.obj", bom.as_str()), ("cr.obj", &cr), ("crlf.obj", &crlf)] {
        let m = Mesh::load(scratch(name, text.as_bytes())).unwrap();
        assert_eq!(m.positions, reference.positions, "{name}");
        assert_eq!(m.faces, reference.faces, "{name}");
    }
    // Polylines and points are not surfaces: skipped and counted, not made into triangles.
    let lines = format!("{plain}l 1 2 3 4\np 4\nl 2 3\n");
    let m = Mesh::load(scratch("lines.obj", lines.as_bytes())).unwrap();
    assert_eq!((m.faces.len(), m.skipped_elements), (1, 3));
}

/// Issue 13's PLY and GLB cases: each is a correct load or a one-line error saying where.
#[test]
fn ply_and_glb_files_that_disagree_with_their_headers_are_one_line_errors() {
    let one_line = |path: &Path, part: &str| {
        let e = load_err(path);
        assert!(!e.contains('\n') && e.contains(part), "{}: {e}", path.display());
    };
    // More faces than the header declares, and bytes after the last element.
    let extra_face = format!("{ASCII_QUAD}3 0 1 2\n");
    one_line(
        &scratch("extra-face.ply", extra_face.as_bytes()),
        "after the last element (the header declares 4 vertex, 1 face",
    );
    let mut trailing = binary_ply(false);
    trailing.extend(b"junk");
    one_line(&scratch("trailing.ply", &trailing), "4 bytes after the last element");
    // Trailing blank lines in ASCII are fine.
    assert!(Mesh::load(scratch("blank-end.ply", format!("{ASCII_QUAD}\n\n").as_bytes())).is_ok());
    // A vertex without z, a negative index, an ASCII nan, a malformed header line.
    let no_z = ASCII_QUAD.replace("property float z\n", "").replace(" 0\n", "\n");
    one_line(&scratch("no-z.ply", no_z.as_bytes()), "no 'z' property");
    let negative = ASCII_QUAD.replace("4 0 1 2 3", "4 0 1 -2 3");
    one_line(&scratch("negative.ply", negative.as_bytes()), "face 0: negative vertex index -2");
    let nan = ASCII_QUAD.replace("1 1 0\n", "1 nan 0\n");
    one_line(&scratch("nan.ply", nan.as_bytes()), "'nan' is not a PLY number");
    let header = ASCII_QUAD.replace("element vertex 4", "element vertex 4 4");
    one_line(&scratch("header.ply", header.as_bytes()), "cannot read 'element vertex 4 4'");
    let full = binary_ply(false);
    one_line(&scratch("cut.ply", &full[..full.len() - 5]), "end of file");

    // Record counts that cannot fit in the file (found by the fuzzer: 4 billion faces of no
    // properties in binary were collected without reading a byte, until memory ran out).
    let mut empty_faces = binary_ply(false);
    let at = empty_faces.windows(10).position(|w| w == b"element fa").unwrap();
    let header_end = empty_faces.windows(11).position(|w| w == b"end_header\n").unwrap();
    empty_faces.splice(at..header_end, b"element face 4294967295\n".iter().copied());
    one_line(&scratch("empty-faces.ply", &empty_faces), "4294967295 'face' records with no properties");
    let many = ASCII_QUAD.replace("element face 1", "element face 100000");
    one_line(&scratch("many.ply", many.as_bytes()), "100000 'face' records, which cannot fit in the");

    // Faces of 0, 1 and 2 vertices load as nothing and are counted.
    let short =
        ASCII_QUAD.replace("element face 1", "element face 4").replace("4 0 1 2 3\n", "4 0 1 2 3\n0\n1 0\n2 0 1\n");
    let m = Mesh::load(scratch("short.ply", short.as_bytes())).unwrap();
    assert_eq!((m.faces.len(), m.skipped_elements), (2, 3));

    // GLB: a header length other than the file's, a chunk running past the end, a cut header.
    let glb = std::fs::read(model("bunny.glb")).unwrap();
    let mut longer = glb.clone();
    longer.extend([0; 4]);
    one_line(
        &scratch("longer.glb", &longer),
        &format!("the header says the file is {} bytes, but it is {}", glb.len(), glb.len() + 4),
    );
    let mut cut = glb[..glb.len() - 100].to_vec();
    let n = cut.len() as u32;
    cut[8..12].copy_from_slice(&n.to_le_bytes());
    one_line(&scratch("cut.glb", &cut), "(BIN) at byte");
    one_line(&scratch("tiny.glb", &glb[..10]), "12-byte header is cut off");
}

/// OBJ errors say which line (tobj says only what): CRLF and skipped polylines keep the count.
#[test]
fn obj_errors_name_the_line() {
    for (name, text, part) in [
        ("bad-face.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "line 4 'f 1 2 x': face parse error"),
        (
            "far-index.obj",
            "v 0 0 0\r\nl 1 2\r\nv 1 0 0\r\nv 0 1 0\r\nf 1 2 9\r\n",
            "line 5 'f 1 2 9': face vertex index",
        ),
        ("bad-vertex.obj", "# made by hand\nv 0 0 zz\n", "line 2 'v 0 0 zz': position parse error"),
    ] {
        let e = load_err(&scratch(name, text.as_bytes()));
        assert!(e.contains(part) && !e.contains('\n'), "{e}");
    }
}

#[path = "fuzz.rs"]
mod fuzz;

#[global_allocator]
static ALLOCATOR: fuzz::Counting = fuzz::Counting;

/// A short fuzz run of every loader and record reader (the long runs' figures are in the
/// README): no panic, no wrong outcome, no execution over a second or 256 MiB.
#[test]
fn a_short_fuzz_run_finds_nothing() {
    let dir = fuzz::scratch_dir();
    for (i, target) in fuzz::targets().iter().enumerate() {
        let r = fuzz::run(target, 100_000, 7 + i as u64, &dir);
        assert_eq!((r.panics, r.wrong), (0, 0), "{}: {:?}", r.name, r.first_failure);
        assert!(r.slowest.as_secs_f64() < 1.0 && r.peak_bytes < 256 << 20, "{r:?}");
        assert!(r.loaded > 0 && r.refused > 0, "{}: the mutations reach both outcomes: {r:?}", r.name);
    }
    assert!(fuzz::peak_is_measured(), "the counting allocator is installed");
    std::fs::remove_dir_all(&dir).ok();
}
