//! Removing our own files, and nothing else: files are ours by their names, and a link out
//! of a directory is never followed.

use crate::StoreError;
use std::path::{Path, PathBuf};

/// Removes the file at `path`; one that is not there is fine.
pub fn remove_file(path: &Path) -> Result<(), StoreError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(StoreError::io(path, e)),
        _ => Ok(()),
    }
}

/// Whether `path` is a directory, not a link to one.
pub fn is_real_dir(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir())
}

/// The regular files of `dir` with names of ours; none if `dir` is not a real directory.
pub fn files_named(dir: &Path, ours: fn(&str) -> bool) -> Vec<PathBuf> {
    if !is_real_dir(dir) {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .flatten()
        .filter(|e| e.file_type().is_ok_and(|t| t.is_file()))
        .filter(|e| e.file_name().to_str().is_some_and(ours))
        .map(|e| e.path())
        .collect()
}

/// Removes the files of `sub` with names of ours and our orphan temporary files (`sub` is
/// in a directory we hold the lock of), then `sub` if that empties it.
pub fn remove_ours(sub: &Path, ours: fn(&str) -> bool) -> Result<(), StoreError> {
    for path in files_named(sub, ours) {
        remove_file(&path)?;
    }
    if is_real_dir(sub) {
        crate::remove_orphan_temps(sub);
        // Kept if something else is in it.
        let _ = std::fs::remove_dir(sub);
    }
    Ok(())
}
