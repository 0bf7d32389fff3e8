//! Output files that are never half-written: a run writes its recording to a temporary file
//! beside the target and renames it into place when the file is complete (also after Ctrl-C:
//! the recording is finalized first), and holds an advisory lock on the target meanwhile, so
//! that a second run with the same target refuses to start instead of interleaving its bytes
//! with the first's. Summaries, reports and figures are written to a temporary file and renamed.
//!
//! A target that exists and is not a regular file (a device, a pipe) is written in place,
//! without a lock.
//!
//! The lock is an OS advisory lock (`flock`) on a hidden `.<name>.lock` beside the target. It
//! is released when the run ends, also when it crashes (the OS drops it with the process), and
//! the lock file is left in place: removing it would let a waiting run lock a file that a third
//! one no longer sees.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A problem with an output file. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Another run holds the file's lock.
    #[error("{}: another run is writing it (it holds {}): choose another output or wait", path.display(), lock.display())]
    Busy {
        /// The output file.
        path: PathBuf,
        /// The lock file the other run holds.
        lock: PathBuf,
    },
    /// An I/O operation on the file failed.
    #[error("{}: {what}: {source}", path.display())]
    Io {
        /// The output file.
        path: PathBuf,
        /// What failed (e.g. "cannot lock it").
        what: &'static str,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
}

fn io<'a>(path: &'a Path, what: &'static str) -> impl FnOnce(std::io::Error) -> OutputError + 'a {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        what,
        source,
    }
}

/// `dir/.<name><suffix>` beside `path`.
fn sibling(path: &Path, suffix: &str) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".{name}{suffix}"))
}

/// True when `path` exists and is not a regular file (a device such as /dev/null or
/// /dev/stdout, a pipe): it is written in place, never replaced by a rename.
fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// A temporary name beside `path` that keeps its extension (plotters picks the image format
/// from it): `.<stem>.partial-<pid>.<ext>`.
pub fn temp_path(path: &Path) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!(".{stem}.partial-{}{ext}", std::process::id()))
}

/// An output claimed by this process: locked, written under [`Claim::temp`], renamed into place
/// by [`Claim::commit`].
#[derive(Debug)]
pub struct Claim {
    path: PathBuf,
    temp: PathBuf,
    /// Holds the advisory lock until the claim is dropped (none for a device or pipe).
    _lock: Option<File>,
}

impl Claim {
    /// Locks `path` for this process, or fails with [`OutputError::Busy`] when another live run
    /// holds it.
    pub fn new(path: &Path) -> Result<Self, OutputError> {
        if is_special(path) {
            // /dev/null, /dev/stdout, a pipe: written in place, shared by whoever writes it.
            return Ok(Self {
                path: path.to_path_buf(),
                temp: path.to_path_buf(),
                _lock: None,
            });
        }
        let lock_path = sibling(path, ".lock");
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(io(path, "cannot create its lock file"))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(OutputError::Busy {
                    path: path.to_path_buf(),
                    lock: lock_path,
                });
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(io(path, "cannot lock it")(e));
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            temp: temp_path(path),
            _lock: Some(lock),
        })
    }

    /// Where to write until the file is complete.
    pub fn temp(&self) -> &Path {
        &self.temp
    }

    /// The target.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Moves the complete file into place (atomic on one file system) and releases the lock.
    pub fn commit(self) -> Result<(), OutputError> {
        if self.temp == self.path {
            return Ok(());
        }
        std::fs::rename(&self.temp, &self.path).map_err(io(&self.path, "cannot move it into place"))
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename: readers see the old file or
/// the new one, never a part.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    if is_special(path) {
        return std::fs::write(path, bytes).map_err(io(path, "cannot write it"));
    }
    let temp = temp_path(path);
    let result = (|| {
        let mut f = File::create(&temp).map_err(io(path, "cannot create it"))?;
        f.write_all(bytes).map_err(io(path, "cannot write it"))?;
        f.sync_all().map_err(io(path, "cannot write it"))?;
        std::fs::rename(&temp, path).map_err(io(path, "cannot move it into place"))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temp);
    }
    result
}
