//! The last line of defence around the parsers: a panic inside one (a bug in it, found by
//! fuzzing) becomes an error naming the file, and its message and backtrace are not printed,
//! so that the user reads one line. Every such panic is still counted, for the fuzzer.

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, Once};

use super::MeshError;

thread_local! {
    static GUARDED: Cell<bool> = const { Cell::new(false) };
}

static CAUGHT: AtomicUsize = AtomicUsize::new(0);
static LAST: Mutex<String> = Mutex::new(String::new());

/// Installs, once, a panic hook that keeps quiet about panics inside [`guarded`] and passes
/// every other panic to the hook that was there before.
fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !GUARDED.with(Cell::get) {
                return previous(info);
            }
            CAUGHT.fetch_add(1, Ordering::Relaxed);
            if let Ok(mut last) = LAST.lock() {
                *last = info.to_string();
            }
        }));
    });
}

/// `parse()`, with a panic turned into "malformed {format} (the parser failed on it)".
pub(super) fn guarded<T>(
    path: &Path,
    format: &str,
    parse: impl FnOnce() -> Result<T, MeshError>,
) -> Result<T, MeshError> {
    install();
    let was = GUARDED.with(|g| g.replace(true));
    let result = catch_unwind(AssertUnwindSafe(parse));
    GUARDED.with(|g| g.set(was));
    result.unwrap_or_else(|_| Err(MeshError::new(path, format!("malformed {format} (the parser failed on it)"))))
}

/// How many parser panics the loaders has turned into errors in this process, and the last
/// one's message: a fuzzer's measure (each is a bug to fix, although the user saw one line).
pub fn caught_panics() -> (usize, String) {
    (CAUGHT.load(Ordering::Relaxed), LAST.lock().map(|s| s.clone()).unwrap_or_default())
}
