//! Running a sweep (or a shard of it) into a directory on a pool of workers, resumably:
//! chunk by chunk, each recorded in the journal once its file is in place.

use crate::dir::{chunk_path, clear, is_chunk, refuse_foreign, tidy, CHUNKS, JOURNAL};
use crate::dir::{LOCK, MANIFEST, RESULTS_CSV, RUNS};
use crate::finish::finish;
use crate::journal::ChunkJournal;
use crate::manifest::Manifest;
use crate::plan::Plan;
use crate::results::{read_results, stopped};
use crate::shard::{Shard, Share};
use crate::table::{csv_rows, Layout};
use crate::validate::{layout, validate};
use crate::SweepError;
use oaca_lab::output::{run_csv, Summary};
use oaca_lab::robot::RobotCache;
use oaca_lab::setup::Setup;
use oaca_store::{remove_ours, write_atomic, write_atomic_unsynced, DirLock};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

/// How to run a sweep.
#[derive(Clone, Debug)]
pub struct Options {
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    pub jobs: Option<usize>,
    pub shard: Option<Shard>,
    /// Discard the directory's earlier work first.
    pub restart: bool,
}

/// What a caller is told as a sweep goes.
pub trait Progress: Sync {
    /// Every run of the sweep is being checked.
    fn checking(&self, _runs: u64) {}
    /// The share's runs, and how many of them earlier processes finished.
    fn started(&self, _runs: u64, _done: u64) {}
    /// One more run finished.
    fn run_finished(&self) {}
    /// Whether the caller wants the sweep to stop: checked before each run. The chunks
    /// finished by then are kept, and a later call resumes from them.
    fn cancelled(&self) -> bool {
        false
    }
}

/// Reports nothing.
impl Progress for () {}

/// A finished sweep, shard or merge.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    pub dir: PathBuf,
    /// Rows in the results.
    pub runs: u64,
    /// Runs computed by this call (the rest were done before).
    pub computed: u64,
    /// Rows whose run stopped early or could not run.
    pub stopped: u64,
    pub seconds: f64,
}

/// The chunk size for a share of `len` runs: a few hundred chunks, 4 to 1024 runs each.
fn chunk_len(len: u64) -> u64 {
    len.div_ceil(256).clamp(4, 1024)
}

/// Runs `plan` (or its shard) into `opts.out`, continuing earlier work there.
pub fn run(plan: &Plan, opts: &Options, progress: &dyn Progress) -> Result<Outcome, SweepError> {
    // No more workers than runs: the rest would only wait.
    let most = usize::try_from(plan.runs()).unwrap_or(usize::MAX).max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.map_or(0, |j| j.min(most)))
        .build()
        .map_err(|e| SweepError::Workers(e.to_string()))?;
    pool.install(|| run_in_pool(plan, opts, progress))
}

fn run_in_pool(
    plan: &Plan,
    opts: &Options,
    progress: &dyn Progress,
) -> Result<Outcome, SweepError> {
    let start = Instant::now();
    let share = Share::new(plan.runs(), opts.shard);
    let robots = RobotCache::default();
    progress.checking(plan.runs());
    let dir = &opts.out;
    let inputs = validate(plan, &robots, progress)?;
    if progress.cancelled() {
        return Err(SweepError::Cancelled { dir: dir.clone() });
    }
    let layout = layout(plan, &robots)?;
    let manifest = Manifest {
        oaca: env!("CARGO_PKG_VERSION").to_string(),
        name: plan.file.name.clone(),
        definition: plan.text.clone(),
        sweep_sha256: plan.sweep_hash.clone(),
        base_sha256: plan.base_hash.clone(),
        runs: plan.runs(),
        shard: opts.shard,
        inputs,
        layout,
    };
    let _lock = DirLock::take(dir, LOCK)?;
    let found = if opts.restart {
        if dir.join(MANIFEST).exists() {
            clear(dir)?;
        }
        None
    } else {
        Manifest::read(&dir.join(MANIFEST))?
    };
    tidy(dir, found.is_some());
    let journal_path = dir.join(JOURNAL);
    match found {
        Some(found) => {
            if let Some(reason) = found.differs(&manifest) {
                return Err(SweepError::Changed {
                    dir: dir.clone(),
                    reason,
                });
            }
            if dir.join(RESULTS_CSV).exists() && !journal_path.exists() {
                let rows = read_results(dir, &manifest.layout)?;
                return Ok(Outcome {
                    dir: dir.clone(),
                    runs: rows.len() as u64,
                    computed: 0,
                    stopped: stopped(&rows),
                    seconds: start.elapsed().as_secs_f64(),
                });
            }
        }
        None => {
            refuse_foreign(dir)?;
            manifest.write(&dir.join(MANIFEST))?;
        }
    }
    let size = chunk_len(share.len);
    let chunks = share.len.div_ceil(size);
    let journal = ChunkJournal::open(&journal_path)?;
    let done = journal.done(dir, chunks);
    let runs_in = |c: u64| (c * size..((c + 1) * size).min(share.len)).map(|p| share.run(p));
    let done_runs: u64 = done.iter().map(|&c| runs_in(c).count() as u64).sum();
    progress.started(share.len, done_runs);
    let journal = Mutex::new(journal);
    let keep_width = plan.runs().saturating_sub(1).to_string().len();
    let todo: Vec<u64> = (0..chunks).filter(|c| !done.contains(c)).collect();
    todo.par_iter().try_for_each(|&c| {
        let runs: Vec<u64> = runs_in(c).collect();
        let rows = runs
            .par_iter()
            .map(|&r| {
                if progress.cancelled() {
                    return Err(SweepError::Cancelled { dir: dir.clone() });
                }
                let row = run_row(plan, &robots, &manifest.layout, r, dir, keep_width);
                progress.run_finished();
                row
            })
            .collect::<Result<Vec<_>, _>>()?;
        let bytes = csv_rows(&rows);
        let path = chunk_path(dir, c);
        write_atomic_unsynced(&path, &bytes).map_err(|e| SweepError::io(&path, e))?;
        journal.lock().expect("journal").commit(c, &bytes)
    })?;
    // Every chunk is done: the results, whole, in run order.
    let mut csv = csv_rows(&[manifest
        .layout
        .header()
        .iter()
        .map(|s| s.to_string())
        .collect()]);
    for c in 0..chunks {
        let path = chunk_path(dir, c);
        csv.extend(std::fs::read(&path).map_err(|e| SweepError::io(&path, e))?);
    }
    let (rows, stopped) = finish(dir, &manifest.layout, &csv, share)?;
    let _ = std::fs::remove_file(&journal_path);
    let _ = remove_ours(&dir.join(CHUNKS), is_chunk);
    Ok(Outcome {
        dir: dir.clone(),
        runs: rows,
        computed: share.len - done_runs,
        stopped,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// Runs run `r` and gives its row; a run that stops early, or cannot run, is a row too.
fn run_row(
    plan: &Plan,
    robots: &RobotCache,
    layout: &Layout,
    r: u64,
    dir: &Path,
    keep_width: usize,
) -> Result<Vec<String>, SweepError> {
    let values = plan.values(r);
    let output = plan.experiment(r).and_then(|exp| {
        Setup::with_cache(&exp, robots)
            .and_then(Setup::run)
            .map_err(|e| plan.run_error(r, e))
    });
    let output = match output {
        Ok(output) => output,
        Err(e) => return Ok(layout.row(r, &values, Err(&e.to_string()))),
    };
    if plan.file.keep_runs {
        let path = dir.join(RUNS).join(format!("run-{r:0keep_width$}.csv"));
        write_atomic(&path, &run_csv(&output.record)).map_err(|e| SweepError::io(&path, e))?;
    }
    Ok(layout.row(r, &values, Ok(&Summary::of(&output))))
}
