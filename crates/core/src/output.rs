//! Output files written whole or not at all: the bytes go to a temporary file in the target's
//! folder, which is renamed over the target once complete (a rename within a folder replaces
//! the target in one step on every platform Rust supports). A killed run leaves no truncated
//! file at the target, two runs writing one target leave one run's file rather than a mix, and
//! a failed write leaves an existing file as it was.
//!
//! [`check_output`] runs before the expensive work: the target must be creatable, must not be a
//! folder, and must not be one of the run's inputs.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file that cannot be read, written or used as asked: the file and what is wrong, printed
/// as `path: message` (the readers and writers of [`crate::workload`] and this module).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{path}: {message}")]
pub struct FileError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub message: String,
}

impl FileError {
    /// An error about `path`.
    pub fn new(path: &Path, message: impl Into<String>) -> Self {
        Self { path: path.display().to_string(), message: message.into() }
    }
}

/// For callers that keep errors as text (the command line adds no more context than the
/// message has).
impl From<FileError> for String {
    fn from(e: FileError) -> String {
        e.to_string()
    }
}

/// Check that `path` can be written by this run: not a folder, not one of `inputs` (the same
/// file under another name included), in a folder that exists and takes new files.
pub fn check_output(path: &Path, inputs: &[&Path]) -> Result<(), FileError> {
    if path.is_dir() {
        return Err(FileError::new(path, "is a folder; name a file to write"));
    }
    if path.as_os_str().is_empty() {
        return Err(FileError::new(path, "the output path is empty"));
    }
    for input in inputs {
        if same_file(path, input) {
            return Err(FileError::new(path, "is also an input of this run; write the output elsewhere"));
        }
    }
    // Creating (and removing) the temporary file proves the folder takes new files.
    let tmp = temporary(path)?;
    let _ = std::fs::remove_file(&tmp.0);
    Ok(())
}

/// Write `path` whole or not at all: `write` fills a temporary file beside it, which is then
/// renamed over `path`.
pub fn write_whole(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), FileError> {
    let (tmp, file) = temporary(path)?;
    let mut out = std::io::BufWriter::new(file);
    let written = write(&mut out).and_then(|_| out.flush()).and_then(|_| out.get_ref().sync_all());
    drop(out);
    let done = written
        .map_err(|e| FileError::new(path, format!("write failed: {e}")))
        .and_then(|_| std::fs::rename(&tmp, path).map_err(|e| FileError::new(path, format!("cannot replace: {e}"))));
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done
}

/// A new file beside `path` that no other run or thread uses.
fn temporary(path: &Path) -> Result<(PathBuf, std::fs::File), FileError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(FileError::new(path, format!("the folder {} does not exist", dir.display())));
    }
    let name = path.file_name().map_or("output".into(), |n| n.to_string_lossy().into_owned());
    for _ in 0..16 {
        let k = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = dir.join(format!(".{name}.{}.{k}.tmp", std::process::id()));
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(FileError::new(path, format!("cannot create a file in {}: {e}", dir.display()))),
        }
    }
    Err(FileError::new(path, format!("cannot find a free temporary name in {}", dir.display())))
}

/// True when `a` and `b` name one file (compared after resolving both, when `b` exists).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => a == b,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder, removed with everything in it when the test ends.
    fn dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new().prefix(&format!("rayscope-output-{name}-")).tempdir().unwrap()
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let folder = dir("failed");
        let d = folder.path();
        let target = d.join("keep.bin");
        std::fs::write(&target, b"old contents").unwrap();
        let err = write_whole(&target, |w: &mut dyn Write| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(err.unwrap_err().to_string().contains("keep.bin: write failed: disk full"));
        assert_eq!(std::fs::read(&target).unwrap(), b"old contents");
        assert_eq!(std::fs::read_dir(d).unwrap().count(), 1, "no temporary left behind");
        write_whole(&target, |w: &mut dyn Write| w.write_all(b"new")).unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert_eq!(std::fs::read_dir(d).unwrap().count(), 1);
    }

    #[test]
    fn concurrent_writers_leave_one_whole_file() {
        let folder = dir("concurrent");
        let d = folder.path();
        let target = d.join("out.bin");
        let threads: Vec<_> = (0..8u8)
            .map(|k| {
                let target = target.clone();
                std::thread::spawn(move || {
                    write_whole(&target, |w: &mut dyn Write| {
                        for _ in 0..2000 {
                            w.write_all(&[k; 64])?;
                        }
                        Ok(())
                    })
                    .unwrap()
                })
            })
            .collect();
        threads.into_iter().for_each(|t| t.join().unwrap());
        let bytes = std::fs::read(&target).unwrap();
        assert_eq!(bytes.len(), 2000 * 64);
        assert!(bytes.iter().all(|&b| b == bytes[0]), "one writer's bytes only");
    }

    #[test]
    fn outputs_that_are_folders_inputs_or_nowhere_are_refused() {
        let folder = dir("check");
        let d = folder.path();
        let input = d.join("mesh.ply");
        std::fs::write(&input, b"ply").unwrap();
        assert!(check_output(d, &[]).unwrap_err().to_string().contains("is a folder"));
        let alias = d.join(".").join("mesh.ply");
        assert!(check_output(&alias, &[&input]).unwrap_err().to_string().contains("is also an input"));
        assert!(check_output(&d.join("no/such/dir/out.png"), &[]).unwrap_err().to_string().contains("does not exist"));
        check_output(&d.join("fine.png"), &[&input]).unwrap();
        assert!(!d.join("fine.png").exists(), "a check writes nothing");
        assert_eq!(std::fs::read_dir(d).unwrap().count(), 1);
    }
}
