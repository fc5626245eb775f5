//! A mutation fuzzer for the mesh loaders (glTF, GLB, PLY ASCII and binary, OBJ) and the ray and
//! point readers, on stable Rust (cargo-fuzz needs nightly; these machines have none).
//!
//! Each execution takes a seed file (the bundled models, small hand-written files in every
//! format, and the malformed cases of `loaders.rs`), applies one to four random mutations (bit
//! flips, interesting bytes and 32-bit words, deleted, duplicated or spliced ranges, truncation,
//! and for text formats replaced numbers and lines) and loads the result, which must be a mesh
//! whose indices are in range or an error naming the file. Counted: panics (those the loaders
//! turn into errors too, through `mesh::caught_panics`), the slowest execution and the largest
//! allocation peak above the baseline (through [`Counting`], the binary's global allocator).
//!
//! Used by `loaders.rs` (a short run in every test run) and `fuzz_main.rs` (the long runs whose
//! figures the README gives).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayscope_core::mesh::{Format, Mesh};
use rayscope_core::workload;

/// A global allocator that tracks, per thread, the bytes in use and their peak (the loaders
/// parse on the calling thread; other tests running beside the fuzzer do not count).
pub struct Counting;

thread_local! {
    static IN_USE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

fn count(delta: isize) {
    // `try_with`: the thread's counters may already be gone while it exits.
    let _ = IN_USE.try_with(|u| {
        let now = u.get() + delta;
        u.set(now);
        let _ = PEAK.try_with(|p| p.set(p.get().max(now)));
    });
}

// SAFETY: every call is forwarded to the system allocator unchanged; only counters are added.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            count(layout.size() as isize);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        count(-(layout.size() as isize));
    }
}

/// True when [`Counting`] is the global allocator (else every peak reads 0).
pub fn peak_is_measured() -> bool {
    let before = IN_USE.with(Cell::get);
    let v = std::hint::black_box(vec![0u8; 4096]);
    let measured = IN_USE.with(Cell::get) >= before + 4096;
    drop(v);
    measured
}

/// Start a new peak at the bytes now in use on this thread; returns them.
fn reset_peak() -> isize {
    let now = IN_USE.with(Cell::get);
    PEAK.with(|p| p.set(now));
    now
}

/// What one input goes to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reader {
    /// [`Mesh::load_bytes`] in this format, under this file name.
    Mesh(Format, &'static str),
    /// [`workload::rays_from_bytes`] (what `read_rays` does after reading the file).
    Rays,
    /// [`workload::points_from_bytes`].
    Points,
}

/// One fuzzed reader and its seeds.
pub struct Target {
    /// Name in reports.
    pub name: &'static str,
    /// The reader.
    pub reader: Reader,
    /// Seed inputs.
    pub seeds: Vec<Vec<u8>>,
    /// Whether text mutations (numbers, lines) apply.
    pub text: bool,
}

/// What a run found.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Target name.
    pub name: &'static str,
    /// Executions.
    pub execs: usize,
    /// Inputs that loaded.
    pub loaded: usize,
    /// Inputs refused with an error.
    pub refused: usize,
    /// Panics seen (caught or not).
    pub panics: usize,
    /// Errors that did not name the file, or meshes with out-of-range indices.
    pub wrong: usize,
    /// The slowest execution.
    pub slowest: Duration,
    /// The largest allocation peak of one execution above what was in use before it.
    pub peak_bytes: usize,
    /// The first failing input and what was wrong, to reproduce.
    pub first_failure: Option<(String, Vec<u8>)>,
}

static PANICS: AtomicUsize = AtomicUsize::new(0);
static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

thread_local! {
    static FUZZING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Count the panics of fuzzing threads instead of printing them (the loaders catch some: they
/// must still not happen); other threads' panics print as before.
fn install_panic_counter() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !FUZZING.with(|f| f.get()) {
                return previous(info);
            }
            PANICS.fetch_add(1, Ordering::Relaxed);
            if let Ok(mut last) = LAST_PANIC.lock() {
                *last = info.to_string();
            }
        }));
    });
}

const TETRA: [[f32; 3]; 5] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 1.0, 1.0]];
const FACES: [[u32; 3]; 5] = [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3], [1, 2, 4]];

fn ply_header(format: &str, extra: &str) -> String {
    format!(
        "ply\nformat {format} 1.0\ncomment seed\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n{extra}\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        TETRA.len(),
        FACES.len()
    )
}

fn ply_ascii() -> Vec<u8> {
    let mut s = ply_header("ascii", "");
    for v in TETRA {
        s += &format!("{} {} {}\n", v[0], v[1], v[2]);
    }
    for f in FACES {
        s += &format!("3 {} {} {}\n", f[0], f[1], f[2]);
    }
    s.into_bytes()
}

fn ply_binary(big: bool) -> Vec<u8> {
    let mut b = ply_header(if big { "binary_big_endian" } else { "binary_little_endian" }, "").into_bytes();
    let word = |x: [u8; 4]| if big { u32::from_le_bytes(x).to_be_bytes() } else { x };
    for v in TETRA.iter().flatten() {
        b.extend(word(v.to_le_bytes()));
    }
    for f in FACES {
        b.push(3);
        for i in f {
            b.extend(word(i.to_le_bytes()));
        }
    }
    b
}

fn obj() -> Vec<u8> {
    let mut s = String::from("# seed\no tetra\n");
    for v in TETRA {
        s += &format!("v {} {} {}\n", v[0], v[1], v[2]);
    }
    s += "vn 0 0 1\nvt 0.5 0.5\ng side\nl 1 2\n";
    for f in FACES {
        s += &format!("f {}/1/1 {}/1/1 {}/1/1\n", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    s += "f 1 2 3 4\nf -1 -2 -3\n";
    s.into_bytes()
}

/// A glTF document over `bin` (positions then u16 indices); `uri` is the buffer's source.
fn gltf_json(bin_len: usize, uri: Option<&str>) -> String {
    let uri = uri.map_or(String::new(), |u| format!(", \"uri\": \"{u}\""));
    let (pos, idx) = (TETRA.len() * 12, FACES.len() * 6);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"children":[1],"translation":[1,2,3]}},{{"mesh":0,"scale":[2,2,2]}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1,"mode":4}}]}}],
"buffers":[{{"byteLength":{bin_len}{uri}}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pos}}},{{"buffer":0,"byteOffset":{pos},"byteLength":{idx}}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[0,0,0],"max":[1,1,1]}},
{{"bufferView":1,"componentType":5123,"count":{},"type":"SCALAR"}}]}}"#,
        TETRA.len(),
        FACES.len() * 3
    )
}

fn gltf_bin() -> Vec<u8> {
    let mut b: Vec<u8> = TETRA.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    b.extend(FACES.iter().flatten().flat_map(|&i| (i as u16).to_le_bytes()));
    b
}

fn gltf_embedded() -> Vec<u8> {
    let bin = gltf_bin();
    let uri = format!("data:application/octet-stream;base64,{}", base64::encode(&bin));
    gltf_json(bin.len(), Some(&uri)).into_bytes()
}

fn glb() -> Vec<u8> {
    let mut bin = gltf_bin();
    let mut json = gltf_json(bin.len(), None).into_bytes();
    json.resize(json.len().next_multiple_of(4), b' ');
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut b = b"glTF".to_vec();
    for w in [2, total as u32, json.len() as u32, 0x4E4F534A] {
        b.extend(w.to_le_bytes());
    }
    b.extend(json);
    b.extend((bin.len() as u32).to_le_bytes());
    b.extend(0x004E4942u32.to_le_bytes());
    b.extend(bin);
    b
}

fn records(n: usize, per: usize) -> Vec<u8> {
    (0..n * per).flat_map(|i| (i as f32 * 0.25 - 1.0).to_le_bytes()).collect()
}

fn bundled(name: &str) -> Vec<u8> {
    std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/models").join(name)).unwrap()
}

/// Every target with its seeds: small files in each format, their malformed variants from the
/// loader tests, and the bundled models.
pub fn targets() -> Vec<Target> {
    let ascii = ply_ascii();
    let text = String::from_utf8(ascii.clone()).unwrap();
    let ply_ascii_seeds = vec![
        ascii.clone(),
        text.replace('\n', "\r\n").into_bytes(),
        text.replace("property float z\n", "property float z\nproperty uchar red\nproperty float nx\n")
            .replace("0 0 0\n", "0 0 0 255 0.5\n")
            .into_bytes(),
        text.replace("element face", "element edge 0\nproperty int a\nelement face").into_bytes(),
        text.replace("3 0 1 2\n", "4 0 1 2 3\n").into_bytes(),
        format!("{text}3 0 1 2\n").into_bytes(), // a face more than declared
        text.replace("3 1 2 4", "3 1 -2 4").into_bytes(), // negative index
        text.replace("0 1 0\n", "0 nan 0\n").into_bytes(), // nan
        text.replace("3 1 2 4\n", "2 1 2\n").into_bytes(), // a 2-vertex face
        text.replace("property float z\n", "").into_bytes(),
        bundled("teapot.ply")[..600].to_vec(),
    ];
    let obj_seed = obj();
    let obj_text = String::from_utf8(obj_seed.clone()).unwrap();
    vec![
        Target { name: "ply-ascii", reader: Reader::Mesh(Format::Ply, "fuzz.ply"), seeds: ply_ascii_seeds, text: true },
        Target {
            name: "ply-binary",
            reader: Reader::Mesh(Format::Ply, "fuzz.ply"),
            seeds: vec![ply_binary(false), ply_binary(true), bundled("teapot.ply"), bundled("bunny.ply")],
            text: false,
        },
        Target {
            name: "obj",
            reader: Reader::Mesh(Format::Obj, "fuzz.obj"),
            seeds: vec![
                obj_seed.clone(),
                [b"\xEF\xBB\xBF".as_slice(), &obj_seed].concat(),
                obj_text.replace('\n', "\r").into_bytes(),
                obj_text.replace('\n', "\r\n").into_bytes(),
            ],
            text: true,
        },
        Target {
            name: "gltf",
            reader: Reader::Mesh(Format::Gltf, "fuzz.gltf"),
            seeds: vec![
                gltf_embedded(),
                String::from_utf8(gltf_embedded())
                    .unwrap()
                    .replace("\"children\":[1]", "\"children\":[0]")
                    .into_bytes(),
                String::from_utf8(gltf_embedded()).unwrap().replace("\"VEC3\"", "\"VEC2\"").into_bytes(),
                gltf_json(80, Some("../../etc/passwd")).into_bytes(),
            ],
            text: true,
        },
        Target {
            name: "glb",
            reader: Reader::Mesh(Format::Gltf, "fuzz.glb"),
            seeds: vec![glb(), bundled("teapot.glb"), bundled("bunny.glb")],
            text: false,
        },
        Target { name: "rays", reader: Reader::Rays, seeds: vec![records(8, 6), records(1, 6)], text: false },
        Target { name: "points", reader: Reader::Points, seeds: vec![records(8, 3), records(1, 3)], text: false },
    ]
}

const INTERESTING_BYTES: [u8; 8] = [0, 1, 0x7f, 0x80, 0xff, b' ', b'\n', b'-'];
const INTERESTING_WORDS: [u32; 9] = [0, 1, 3, 0x7f, 0xffff, 0x7fff_ffff, 0x8000_0000, 0xffff_fffe, 0xffff_ffff];
const INTERESTING_NUMBERS: [&str; 14] = [
    "0",
    "-1",
    "nan",
    "inf",
    "-inf",
    "1e38",
    "-1e39",
    "1e-45",
    "4294967295",
    "4294967296",
    "2147483648",
    "99999999999999999999",
    "0.5",
    "",
];

fn mutate(rng: &mut Pcg64Mcg, input: &mut Vec<u8>, other: &[u8], text: bool) {
    let len = input.len();
    let at = |rng: &mut Pcg64Mcg| if len == 0 { 0 } else { rng.random_range(0..len) };
    match rng.random_range(0..if text { 10 } else { 8 }) {
        0 if len > 0 => {
            let i = at(rng);
            input[i] ^= 1 << rng.random_range(0..8);
        }
        1 if len > 0 => {
            let i = at(rng);
            input[i] = INTERESTING_BYTES[rng.random_range(0..INTERESTING_BYTES.len())];
        }
        2 if len >= 4 => {
            let i = rng.random_range(0..=len - 4);
            let mut w = INTERESTING_WORDS[rng.random_range(0..INTERESTING_WORDS.len())];
            if rng.random_bool(0.3) {
                w = w.wrapping_add(len as u32);
            }
            input[i..i + 4].copy_from_slice(&w.to_le_bytes());
        }
        3 if len > 0 => {
            let i = at(rng);
            let n = rng.random_range(1..=16.max(len / 8)).min(len - i);
            input.drain(i..i + n);
        }
        4 if len > 0 => {
            let i = at(rng);
            let n = rng.random_range(1..=64).min(len - i);
            let copy = input[i..i + n].to_vec();
            let j = at(rng);
            input.splice(j..j, copy);
        }
        5 => input.truncate(at(rng)),
        6 if !other.is_empty() => {
            let (i, j) = (at(rng), rng.random_range(0..other.len()));
            input.truncate(i);
            input.extend_from_slice(&other[j..]);
        }
        7 => {
            let i = at(rng);
            let n = rng.random_range(1..=8);
            let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
            input.splice(i..i, bytes);
        }
        8 => replace_number(rng, input),
        9 => {
            let lines: Vec<&[u8]> = input.split(|&b| b == b'\n').collect();
            let (i, j) = (rng.random_range(0..lines.len()), rng.random_range(0..lines.len()));
            let mut out: Vec<&[u8]> = lines.clone();
            if rng.random_bool(0.5) {
                out.insert(j, lines[i]);
            } else {
                out.remove(i);
            }
            *input = out.join(&b'\n');
        }
        _ => {}
    }
}

/// Replace one run of number characters with an interesting number.
fn replace_number(rng: &mut Pcg64Mcg, input: &mut Vec<u8>) {
    let is_num = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
    let starts: Vec<usize> =
        (0..input.len()).filter(|&i| input[i].is_ascii_digit() && (i == 0 || !is_num(input[i - 1]))).collect();
    if starts.is_empty() {
        return;
    }
    let s = starts[rng.random_range(0..starts.len())];
    let e = (s..input.len()).find(|&i| !is_num(input[i])).unwrap_or(input.len());
    let n = INTERESTING_NUMBERS[rng.random_range(0..INTERESTING_NUMBERS.len())];
    input.splice(s..e, n.bytes());
}

/// Load `input` as `reader` reads it; `Err` says what was wrong with the outcome itself (not
/// the input): an error not naming the file, or a mesh with an index out of range.
fn execute(reader: Reader, input: &[u8], dir: &Path) -> Result<bool, String> {
    match reader {
        Reader::Mesh(format, name) => {
            let path = dir.join(name);
            match Mesh::load_bytes(&path, input, format) {
                Ok(mesh) => {
                    let n = mesh.positions.len();
                    if mesh.faces.iter().flatten().any(|&i| i as usize >= n) {
                        return Err("a loaded face indexes past the vertices".into());
                    }
                    if mesh.kept.len() + mesh.dropped() != mesh.faces.len() {
                        return Err("kept + dropped != faces".into());
                    }
                    Ok(true)
                }
                Err(e) if e.to_string().contains(name) && !e.to_string().contains('\n') => Ok(false),
                Err(e) => Err(format!("error not one line naming the file: {e}")),
            }
        }
        Reader::Rays | Reader::Points => {
            let path = dir.join("fuzz.rec");
            let r = if reader == Reader::Rays {
                workload::rays_from_bytes(&path, input).map(|r| r.len())
            } else {
                workload::points_from_bytes(&path, input).map(|p| p.len())
            };
            match r {
                Ok(_) => Ok(true),
                Err(e) if e.to_string().contains("fuzz.rec") && !e.to_string().contains('\n') => Ok(false),
                Err(e) => Err(format!("error not naming the file: {e}")),
            }
        }
    }
}

/// A scratch folder for the inputs that must be files.
pub fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rayscope-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Run `execs` mutated inputs through `target`, deterministically from `seed`.
pub fn run(target: &Target, execs: usize, seed: u64, dir: &Path) -> Report {
    install_panic_counter();
    FUZZING.with(|f| f.set(true));
    let mut rng = Pcg64Mcg::seed_from_u64(seed);
    let mut report = Report { name: target.name, ..Report::default() };
    for _ in 0..execs {
        let mut input = target.seeds[rng.random_range(0..target.seeds.len())].clone();
        let other = &target.seeds[rng.random_range(0..target.seeds.len())];
        for _ in 0..rng.random_range(1..=4) {
            mutate(&mut rng, &mut input, other, target.text);
        }
        let panics_before = PANICS.load(Ordering::Relaxed) + rayscope_core::mesh::caught_panics().0;
        let base = reset_peak();
        let start = Instant::now();
        let outcome = std::panic::catch_unwind(|| execute(target.reader, &input, dir))
            .unwrap_or_else(|_| Err("panicked out of the loader".into()));
        report.slowest = report.slowest.max(start.elapsed());
        report.peak_bytes = report.peak_bytes.max((PEAK.with(Cell::get) - base).max(0) as usize);
        report.execs += 1;
        let (caught, caught_message) = rayscope_core::mesh::caught_panics();
        let panicked = PANICS.load(Ordering::Relaxed) + caught > panics_before;
        let failure = match outcome {
            Ok(loaded) => {
                report.loaded += loaded as usize;
                report.refused += !loaded as usize;
                None
            }
            Err(why) => {
                report.wrong += 1;
                Some(why)
            }
        };
        if panicked {
            report.panics += 1;
        }
        if report.first_failure.is_none() && (panicked || failure.is_some()) {
            let why = match (panicked, failure) {
                (false, Some(why)) => why,
                _ if caught_message.is_empty() => LAST_PANIC.lock().map(|s| s.clone()).unwrap_or_default(),
                _ => caught_message,
            };
            report.first_failure = Some((why, input));
        }
    }
    FUZZING.with(|f| f.set(false));
    report
}
