//! Sweeps of experiments: a base config, grids and random draws of its keys, run on all
//! cores or in shards of a cluster, resumable after a kill, with one row of metrics per
//! run in `results.parquet` and `results.csv`.
//!
//! - [`plan`]: the sweep file and its expansion into runs;
//! - [`figure`]: the figures a sweep file asks its report for;
//! - [`table`]: the results' columns, and their rows as CSV text;
//! - [`run()`]: running a sweep (or a shard of it) into a directory, resumably, on the
//!   store's files (`oaca-store`); [`merge`]: merging shards;
//! - [`results()`]: a finished sweep's results, read once into typed columns.

pub mod figure;
pub mod plan;
pub mod table;

mod columns;
mod dir;
mod finish;
mod journal;
mod manifest;
mod results;
mod runner;
mod shard;
mod validate;

pub use columns::Values;
pub use finish::merge;
pub use plan::Plan;
pub use results::{results, Results};
pub use runner::{run, Options, Outcome, Progress};
pub use shard::Shard;

use oaca_lab::error::ConfigError;
use oaca_store::StoreError;
use std::path::{Path, PathBuf};

/// Why a sweep could not run, or a merge could not be made.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// A bad value in the sweep file.
    #[error("{}: {error}", path.display())]
    Config { path: PathBuf, error: ConfigError },
    /// The base config is not a valid run config.
    #[error("base config {}: {error}", path.display())]
    Base { path: PathBuf, error: ConfigError },
    /// A run's config is not valid.
    #[error("run {run} ({values}): {error}{}", others_invalid(*others))]
    Run {
        run: u64,
        values: String,
        error: ConfigError,
        /// How many more runs are invalid.
        others: u64,
    },
    /// The directory holds work of another sweep, or of this one changed since.
    #[error("{}: {reason}; `--restart` discards it", dir.display())]
    Changed { dir: PathBuf, reason: String },
    /// The caller cancelled the sweep ([`Progress::cancelled`](crate::Progress::cancelled)).
    #[error("{}: the sweep was interrupted; its finished chunks are kept there and a later run resumes from them", dir.display())]
    Cancelled { dir: PathBuf },
    /// Another process is writing the directory.
    #[error("{}: another `oaca sweep` is writing here", dir.display())]
    Busy { dir: PathBuf },
    #[error("{0}")]
    Shard(String),
    #[error("{}: {reason}", path.display())]
    Corrupt { path: PathBuf, reason: String },
    #[error("cannot start the workers: {0}")]
    Workers(String),
    #[error("writing Parquet: {0}")]
    Parquet(String),
}

fn others_invalid(others: u64) -> String {
    match others {
        0 => String::new(),
        1 => " (and 1 more run is invalid)".into(),
        n => format!(" (and {n} more runs are invalid)"),
    }
}

impl SweepError {
    fn io(path: &Path, source: std::io::Error) -> Self {
        Self::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    fn config(path: &Path, error: ConfigError) -> Self {
        Self::Config {
            path: path.to_path_buf(),
            error,
        }
    }
}

/// The store's errors are a sweep's: its one JSON file is the manifest.
impl From<StoreError> for SweepError {
    fn from(e: StoreError) -> Self {
        match e {
            StoreError::Io { path, source } => Self::Io { path, source },
            StoreError::Busy { dir } => Self::Busy { dir },
            StoreError::NotJson { path, source } => Self::Corrupt {
                path,
                reason: format!("not a sweep manifest: {source}"),
            },
        }
    }
}
