//! `rayscope`: build, traverse and inspect ray-tracing acceleration structures.
//!
//! Each subcommand lives in `commands/`; this file parses arguments and turns errors into one
//! line and a non-zero exit status.

mod app;
mod args;
mod commands;
mod mesh_source;

use clap::{CommandFactory, Parser};

use args::{Cli, Command};

/// A build allocates and frees tens of megabytes (working set, nodes, reordered primitives).
/// glibc's malloc returns such blocks to the kernel and maps them again, page fault by page
/// fault, from several threads' arenas; mimalloc keeps them for reuse. Measured with `rayscope
/// bench` on the dragon (202k triangles, median of 15): two-thread build 38 -> 32 ms, one
/// thread 62 -> 59 ms.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        None if commands::view::has_display() => commands::view::run(&args::ViewArgs::default_bunny()),
        None => commands::stats::default_view(&mut Cli::command()),
        Some(Command::Stats(a)) => commands::stats::run(&a),
        Some(Command::Trace(a)) => commands::trace::run_trace(&a),
        Some(Command::Closest(a)) => commands::trace::run_closest(&a),
        Some(Command::Bench(a)) => commands::bench::run(&a),
        Some(Command::Render(a)) => commands::render::run(&a),
        Some(Command::View(a)) => commands::view::run(&a),
    };
    if let Err(e) = result {
        eprintln!("rayscope: error: {e}");
        std::process::exit(1);
    }
}
