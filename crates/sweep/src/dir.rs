//! A sweep's directory: the files it holds, which of them are ours, and clearing them.
//!
//! The directory holds, while a sweep runs:
//! - `sweep.json`: what is being computed (the hashes of the sweep file and the base
//!   config, the shard, the columns), written before any run;
//! - `chunks/<c>.csv`: the rows of chunk `c`, a fixed block of consecutive runs of the
//!   shard, each file written whole (temporary file, then rename);
//! - `journal`: one line `chunk <c> <sha256>` per finished chunk, appended after its file is
//!   in place. A chunk counts as done when its line is whole and its file has that hash;
//!   anything else is computed again, so a kill at any moment loses at most the chunks in
//!   flight. Neither is synced to the disk (a sync per chunk cost more than the runs): after
//!   a power loss, a chunk whose bytes did not reach the disk fails its hash and is run
//!   again;
//! - `.oaca-sweep.lock`: held while a process writes here.
//!
//! When every chunk is done, `results.parquet` and then `results.csv` are written whole,
//! and the chunks, the journal and the lock are removed.

use crate::SweepError;
use oaca_store::{files_named, is_real_dir, remove_file, remove_orphan_temps, remove_ours};
use std::path::{Path, PathBuf};

pub const MANIFEST: &str = "sweep.json";
pub const JOURNAL: &str = "journal";
pub const CHUNKS: &str = "chunks";
pub const RUNS: &str = "runs";
pub const RESULTS_CSV: &str = "results.csv";
pub const RESULTS_PARQUET: &str = "results.parquet";
pub const LOCK: &str = ".oaca-sweep.lock";

pub fn chunk_path(dir: &Path, c: u64) -> PathBuf {
    dir.join(CHUNKS).join(format!("{c}.csv"))
}

/// `<c>.csv`.
pub fn is_chunk(name: &str) -> bool {
    name.strip_suffix(".csv")
        .is_some_and(|c| !c.is_empty() && c.bytes().all(|b| b.is_ascii_digit()))
}

/// `run-<r>.csv`.
fn is_kept_run(name: &str) -> bool {
    name.strip_prefix("run-").is_some_and(is_chunk)
}

/// Removes a sweep's files from `dir`, and nothing else: the files it names, chunks and
/// kept runs by their names, their directories when that empties them, and `sweep.json`
/// last (a kill midway leaves a directory `--restart` clears again).
pub fn clear(dir: &Path) -> Result<(), SweepError> {
    for name in [RESULTS_CSV, RESULTS_PARQUET, JOURNAL] {
        remove_file(&dir.join(name))?;
    }
    remove_ours(&dir.join(CHUNKS), is_chunk)?;
    remove_ours(&dir.join(RUNS), is_kept_run)?;
    Ok(remove_file(&dir.join(MANIFEST))?)
}

/// Removes what a killed process left in a directory we hold: temporary files, and, in a
/// sweep's directory, chunks no journal counts (the journal is removed before them once the
/// results are written). Best effort: what cannot be removed is left.
pub fn tidy(dir: &Path, ours: bool) {
    remove_orphan_temps(dir);
    for sub in [dir.join(CHUNKS), dir.join(RUNS)] {
        if is_real_dir(&sub) {
            remove_orphan_temps(&sub);
        }
    }
    if ours && !dir.join(JOURNAL).exists() {
        let _ = remove_ours(&dir.join(CHUNKS), is_chunk);
    }
}

/// A directory without a `sweep.json` that holds a sweep's files is someone else's.
pub fn refuse_foreign(dir: &Path) -> Result<(), SweepError> {
    let ours = dir.join(RESULTS_CSV).exists()
        || dir.join(RESULTS_PARQUET).exists()
        || dir.join(JOURNAL).exists()
        || !files_named(&dir.join(CHUNKS), is_chunk).is_empty();
    if ours {
        return Err(SweepError::Changed {
            dir: dir.to_path_buf(),
            reason: format!("it holds results without a {MANIFEST}"),
        });
    }
    Ok(())
}
