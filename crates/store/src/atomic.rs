//! Files written whole: every file is written to a temporary name in its directory and then
//! renamed, so a reader never sees half a file.
//!
//! The temporary names are `.oaca-<pid>-<random>.tmp`. A writer that is killed leaves its
//! temporary files behind; the next write into the same directory removes those that are
//! stale, and never those of a writer still going: a writer holds an exclusive lock on its
//! temporary file until the rename, which the system releases when the process dies, in any
//! PID namespace. A file counts as stale when no one holds its lock, its pid is not running
//! here, and it is older than [`STALE_AGE`] (the moment between creating a file and locking
//! it).

use std::io::Write;
use std::path::Path;

const TEMP_PREFIX: &str = ".oaca-";
const TEMP_SUFFIX: &str = ".tmp";
/// tempfile's random part: this many ASCII letters and digits.
const TEMP_RANDOM: usize = 6;
/// A temporary file younger than this is never removed.
pub const STALE_AGE: std::time::Duration = std::time::Duration::from_secs(1);

/// Writes `bytes` to `path` atomically, creating the parent directory: a temporary file in
/// the same directory, synced, then renamed over `path`. Removes the stale temporary files
/// of dead writers in that directory first.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_whole(path, bytes, true)
}

/// As [`write_atomic`], without waiting for the disk: the file is whole for every reader
/// and after a kill, but a power loss may leave it empty or short. For files whose content
/// is checked before use (a sweep's chunks, against its journal's hashes), where a sync per
/// file would cost more than the work.
pub fn write_atomic_unsynced(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_whole(path, bytes, false)
}

fn write_whole(path: &Path, bytes: &[u8], sync: bool) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    remove_stale_temps(dir);
    let prefix = format!("{TEMP_PREFIX}{}-", std::process::id());
    let mut builder = tempfile::Builder::new();
    builder
        .prefix(&prefix)
        .suffix(TEMP_SUFFIX)
        .rand_bytes(TEMP_RANDOM);
    // tempfile's default is 0o600; a report is as readable as any file we create.
    #[cfg(unix)]
    builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
    // The temporary file is removed if anything below fails.
    let mut tmp = builder.tempfile_in(dir)?;
    tmp.as_file().lock()?;
    tmp.write_all(bytes)?;
    if sync {
        tmp.as_file().sync_all()?;
    }
    tmp.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// The pid in a temporary file name of ours, `.oaca-<pid>-<6 letters or digits>.tmp`. A
/// pid is digits without a leading zero.
pub(crate) fn temp_pid(name: &str) -> Option<u32> {
    let (digits, random) = name
        .strip_suffix(TEMP_SUFFIX)?
        .strip_prefix(TEMP_PREFIX)?
        .split_once('-')?;
    let pid = !digits.is_empty()
        && !digits.starts_with('0')
        && digits.bytes().all(|b| b.is_ascii_digit());
    let random_part =
        random.len() == TEMP_RANDOM && random.bytes().all(|b| b.is_ascii_alphanumeric());
    (pid && random_part).then(|| digits.parse().ok()).flatten()
}

/// Whether process `pid` is running. Only Linux's `/proc` is asked; elsewhere every
/// process counts as running, so nothing is removed.
fn running(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Removes our stale temporary files in `dir` (see the module's header). Best effort: a file
/// another writer removes first, or one that cannot be removed, is left to it.
fn remove_stale_temps(dir: &Path) {
    remove_temps(dir, false);
}

/// Removes every temporary file of ours in `dir` that no writer holds, however young and
/// whatever its pid: for a directory whose caller keeps every other writer out (one it
/// holds the [`DirLock`](crate::DirLock) of), where a file not locked is a killed writer's.
pub fn remove_orphan_temps(dir: &Path) {
    remove_temps(dir, true);
}

fn remove_temps(dir: &Path, exclusive: bool) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temp_pid) else {
            continue;
        };
        let path = entry.path();
        // Regular files only, never through a link.
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        let old = meta
            .modified()
            .ok()
            .and_then(|m| m.elapsed().ok())
            .is_some_and(|age| age >= STALE_AGE);
        if !meta.file_type().is_file() || !(exclusive || old && !running(pid)) {
            continue;
        }
        // Unlocked: its writer is gone. Removed while we hold the lock.
        if let Ok(file) = std::fs::File::open(&path) {
            if file.try_lock().is_ok() {
                let _ = std::fs::remove_file(&path);
            }
        }
    }
}
