//! `rayscope`: build, traverse and inspect ray-tracing acceleration structures.
//!
//! Each subcommand lives in `commands/`; this file parses arguments and turns errors into one
//! line and a non-zero exit status.

mod app;
mod args;
mod commands;
mod mesh_source;
mod progress;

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
    private_runtime_dir();
    let cli = Cli::try_parse().unwrap_or_else(|e| exit_on_usage_error(e));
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

/// Mesa's Vulkan and EGL drivers print "error: XDG_RUNTIME_DIR is invalid or not set" on every
/// device they open where the variable is unset (containers, CI, ssh): a user reads it as a
/// failure. Where it is unset or names no folder, point it at a private one of our own.
fn private_runtime_dir() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt};
    let valid = std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if valid {
        return;
    }
    // This process's user: the owner of its /proc entry.
    let uid = std::fs::metadata("/proc/self").map_or(0, |m| m.uid());
    let dir = std::env::temp_dir().join(format!("rayscope-runtime-{uid}"));
    if std::fs::DirBuilder::new().mode(0o700).create(&dir).is_ok() || dir.is_dir() {
        // SAFETY: called first in `main`, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}

/// A value clap refused (`--accel kd-magic`, `--bins x`) in the one line every other error
/// gets, exit status 2; help, version and missing-argument usage print as clap prints them.
fn exit_on_usage_error(e: clap::Error) -> ! {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::InvalidValue | ErrorKind::ValueValidation) {
        let text = e.to_string();
        let first = text.lines().next().unwrap_or_default();
        eprintln!("rayscope: error: {}", first.trim_start_matches("error: "));
        std::process::exit(2);
    }
    e.exit()
}
