//! How oaca keeps its files on disk, safe against a kill at any moment:
//!
//! - [`write_atomic`]: a file is written whole to a temporary name beside it, then renamed,
//!   and the temporary files of dead writers are removed;
//! - [`DirLock`]: one writer per directory;
//! - [`Journal`]: an append-only file of lines, whose half-written last line is dropped;
//! - [`read_json`] and [`write_json`]: a directory's manifest;
//! - [`remove_ours`] and its helpers: removing our own files, and nothing else.
//!
//! What the files hold is their callers' (a run's CSV in `oaca-lab`, a sweep's manifest
//! and journal lines in `oaca-sweep`).

mod atomic;
mod clean;
mod journal;
mod lock;
mod manifest;

pub use atomic::{remove_orphan_temps, write_atomic, write_atomic_unsynced, STALE_AGE};
pub use clean::{files_named, is_real_dir, remove_file, remove_ours};
pub use journal::Journal;
pub use lock::DirLock;
pub use manifest::{read_json, write_json};

use std::path::{Path, PathBuf};

/// Why a file of the store could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// Another process holds the directory's lock.
    #[error("{}: another process is writing here", dir.display())]
    Busy { dir: PathBuf },
    /// A manifest that is not JSON of its type.
    #[error("{}: {source}", path.display())]
    NotJson {
        path: PathBuf,
        source: serde_json::Error,
    },
}

impl StoreError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

#[cfg(test)]
mod tests;
