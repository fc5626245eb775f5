//! Progress on a terminal for work that takes seconds (builds, batches of millions of rays,
//! `bench`): drawn on stderr only when it is a terminal and the output is not JSON, so that
//! pipes, files and tests see nothing but the result.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A spinner or a bar, or nothing where progress would not be read.
pub struct Progress(Option<ProgressBar>);

static JSON: AtomicBool = AtomicBool::new(false);
/// One progress line at a time: an inner one (a build inside `bench`) stays hidden.
static SHOWN: AtomicBool = AtomicBool::new(false);

/// The command prints JSON: no progress at all (a script reads it).
pub fn set_json(json: bool) {
    JSON.store(json, Ordering::Relaxed);
}

/// True where a person watches stderr and no other progress line is shown (which this call
/// then claims).
fn watched() -> bool {
    !JSON.load(Ordering::Relaxed) && std::io::stderr().is_terminal() && !SHOWN.swap(true, Ordering::Relaxed)
}

/// Units of work per step of a batch shown with a bar.
pub const STEP: usize = 1 << 16;

impl Progress {
    /// A spinner saying `what` with the time spent, for one call of unknown length.
    pub fn spinner(what: impl Into<String>) -> Self {
        if !watched() {
            return Self(None);
        }
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(ProgressStyle::with_template("{spinner} {msg} ({elapsed})").expect("a valid template"));
        bar.set_message(what.into());
        bar.enable_steady_tick(Duration::from_millis(120));
        Self(Some(bar))
    }

    /// A bar over `len` units of work, saying `what`.
    pub fn bar(len: usize, what: impl Into<String>) -> Self {
        if !watched() {
            return Self(None);
        }
        let bar = ProgressBar::with_draw_target(Some(len as u64), ProgressDrawTarget::stderr());
        let style = ProgressStyle::with_template("{msg} {wide_bar} {human_pos}/{human_len} {eta}");
        bar.set_style(style.expect("a valid template").progress_chars("=> "));
        bar.set_message(what.into());
        Self(Some(bar))
    }

    /// `n` more units done.
    pub fn inc(&self, n: usize) {
        if let Some(b) = &self.0 {
            b.inc(n as u64);
        }
    }

    /// `f` over `items` in steps of [`STEP`], the bar moving after each.
    pub fn map_steps<T, R>(&self, items: &[T], f: impl Fn(&[T]) -> Vec<R>) -> Vec<R> {
        let mut out = Vec::with_capacity(items.len());
        for step in items.chunks(STEP) {
            out.extend(f(step));
            self.inc(step.len());
        }
        out
    }

    /// Say what is being done now.
    pub fn say(&self, what: impl Into<String>) {
        if let Some(b) = &self.0 {
            b.set_message(what.into());
        }
    }
}

impl Drop for Progress {
    /// The finished bar is cleared: the command's own line says what was done.
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
            SHOWN.store(false, Ordering::Relaxed);
        }
    }
}
