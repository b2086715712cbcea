//! An append-only journal of lines: a line counts once it is whole, so a kill while
//! appending loses that line alone.

use crate::StoreError;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A journal open for appending.
#[derive(Debug)]
pub struct Journal {
    path: PathBuf,
    file: File,
}

impl Journal {
    /// Opens (or creates) the journal at `path`, dropping a last line a kill left half
    /// written; returns it with its whole lines, in order. Bytes that are not UTF-8 (what a
    /// power loss can leave) are read as U+FFFD, for the caller to refuse.
    pub fn open(path: &Path) -> Result<(Self, Vec<String>), StoreError> {
        let io = |e| StoreError::io(path, e);
        let text = match std::fs::read(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(io(e)),
        };
        let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let lines = String::from_utf8_lossy(&text[..whole])
            .lines()
            .map(str::to_string)
            .collect();
        let file = File::options()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        file.set_len(whole as u64).map_err(io)?;
        let journal = Self {
            path: path.to_path_buf(),
            file,
        };
        Ok((journal, lines))
    }

    /// Appends `line` and its newline in one write, not synced to the disk: what it records
    /// must be checkable after a power loss (a file's hash, say).
    pub fn append(&mut self, line: &str) -> Result<(), StoreError> {
        self.file
            .write_all(format!("{line}\n").as_bytes())
            .map_err(|e| StoreError::io(&self.path, e))
    }
}
