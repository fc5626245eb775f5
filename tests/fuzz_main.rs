//! The long fuzz runs: `cargo run --profile fuzz -p rayscope-tests --example fuzz -- [EXECS] [SEED]`
//! (default 1,000,000 executions per target, seed 1). Prints one line per target; writes each
//! target's first failing input to `fuzz-failures/`; exits non-zero on any panic, wrong outcome,
//! execution over 1 s or allocation peak over 256 MiB.

#[path = "fuzz.rs"]
mod fuzz;

use std::time::Duration;

#[global_allocator]
static ALLOCATOR: fuzz::Counting = fuzz::Counting;

const SLOW: Duration = Duration::from_secs(1);
const MEMORY: usize = 256 << 20;

fn main() {
    let mut args = std::env::args().skip(1);
    let execs: usize = args.next().map_or(1_000_000, |a| a.replace('_', "").parse().expect("EXECS: a count"));
    let seed: u64 = args.next().map_or(1, |a| a.parse().expect("SEED: an integer"));
    assert!(fuzz::peak_is_measured(), "the counting allocator is installed");
    let dir = fuzz::scratch_dir();
    let mut failed = false;
    println!(
        "{:<11} {:>9} {:>9} {:>9} {:>6} {:>6} {:>10} {:>10} {:>8}",
        "target", "execs", "loaded", "refused", "panics", "wrong", "slowest ms", "peak KiB", "wall s"
    );
    for (i, target) in fuzz::targets().iter().enumerate() {
        let start = std::time::Instant::now();
        let r = fuzz::run(target, execs, seed.wrapping_add(i as u64), &dir);
        println!(
            "{:<11} {:>9} {:>9} {:>9} {:>6} {:>6} {:>10.2} {:>10} {:>8.1}",
            r.name,
            r.execs,
            r.loaded,
            r.refused,
            r.panics,
            r.wrong,
            r.slowest.as_secs_f64() * 1e3,
            r.peak_bytes / 1024,
            start.elapsed().as_secs_f64()
        );
        if let Some((why, input)) = &r.first_failure {
            std::fs::create_dir_all("fuzz-failures").unwrap();
            let file = format!("fuzz-failures/{}.bin", r.name);
            std::fs::write(&file, input).unwrap();
            println!("  first failure ({file}): {why}");
        }
        failed |= r.panics > 0 || r.wrong > 0 || r.slowest > SLOW || r.peak_bytes > MEMORY;
    }
    std::fs::remove_dir_all(&dir).ok();
    std::process::exit(failed as i32);
}
