//! One module per subcommand.

pub mod bench;
pub mod bench_report;
pub mod gpu;
pub mod render;
pub mod stats;
pub mod trace;
pub mod view;

use std::time::Instant;

use rayscope_core::accel::Accel;
use rayscope_core::mesh::Mesh;
use rayscope_core::select::Kind;

use crate::args::AccelArgs;

/// Build the structure the arguments name, timing the build (inside the thread pool given).
pub fn build(
    mesh: &Mesh,
    kind: Kind,
    args: &AccelArgs,
    pool: &rayon::ThreadPool,
) -> Result<(Box<dyn Accel>, f64), String> {
    let options = args.options()?;
    let spinner = crate::progress::Progress::spinner(format!("building {kind} over {} triangles", mesh.kept.len()));
    let start = Instant::now();
    let accel = pool.install(|| rayscope_core::select::build(mesh, kind, &options)).map_err(|e| e.to_string())?;
    drop(spinner);
    let ms = start.elapsed().as_secs_f64() * 1e3;
    for note in accel.stats().notes {
        eprintln!("rayscope: note: {note}");
    }
    Ok((accel, ms))
}

/// Write `text` to standard output. A closed pipe (`rayscope stats … | head`) ends the program
/// quietly, as it does for other command-line tools, instead of panicking in `println!`.
pub fn emit(text: &str) -> Result<(), String> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        r => r.map_err(|e| format!("cannot write to standard output: {e}")),
    }
}
