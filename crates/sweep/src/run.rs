//! Running a sweep into a directory, resumably, and merging shards.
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

use crate::plan::{Plan, PART};
use crate::table::{csv_rows, parquet, read_rows, Layout};
use crate::SweepError;
use oaca_lab::config::ConfigError;
use oaca_lab::output::{run_csv, write_atomic, write_atomic_unsynced, Summary};
use oaca_lab::robot::Arms;
use oaca_lab::setup::Setup;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

const MANIFEST: &str = "sweep.json";
const JOURNAL: &str = "journal";
const CHUNKS: &str = "chunks";
const RUNS: &str = "runs";
const RESULTS_CSV: &str = "results.csv";
const RESULTS_PARQUET: &str = "results.parquet";
const LOCK: &str = ".oaca-sweep.lock";

/// The runs with `run % count == index - 1` (`index` from 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let parse = |x: &str| x.trim().parse::<u64>().ok();
        match s.split_once('/').map(|(k, n)| (parse(k), parse(n))) {
            Some((Some(index), Some(count))) if (1..=count).contains(&index) => {
                Ok(Self { index, count })
            }
            _ => Err(format!("`{s}` is not K/N with 1 ≤ K ≤ N")),
        }
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// The runs one process computes: all of them, or a shard's.
#[derive(Clone, Copy, Debug)]
struct Share {
    offset: u64,
    stride: u64,
    len: u64,
}

impl Share {
    fn new(runs: u64, shard: Option<Shard>) -> Self {
        let (offset, stride) = shard.map_or((0, 1), |s| (s.index - 1, s.count));
        let len = runs.saturating_sub(offset).div_ceil(stride);
        Self {
            offset,
            stride,
            len,
        }
    }

    /// The run at position `p` of the share.
    fn run(&self, p: u64) -> u64 {
        self.offset + p * self.stride
    }
}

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

/// `sweep.json`: what a directory's results are of.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    oaca: String,
    name: String,
    /// The sweep file's text, for the report (its hash is `sweep_sha256`).
    definition: String,
    sweep_sha256: String,
    base_sha256: String,
    runs: u64,
    shard: Option<Shard>,
    /// The files the runs read (URDFs, trajectory CSVs), by path, with their SHA-256.
    inputs: BTreeMap<String, String>,
    layout: Layout,
}

impl Manifest {
    fn bytes(&self) -> Vec<u8> {
        let mut b = serde_json::to_vec_pretty(self).expect("a manifest serializes");
        b.push(b'\n');
        b
    }

    fn read(path: &Path) -> Result<Option<Self>, SweepError> {
        match std::fs::read(path) {
            Ok(b) => serde_json::from_slice(&b)
                .map(Some)
                .map_err(|e| SweepError::Corrupt {
                    path: path.to_path_buf(),
                    reason: format!("not a sweep manifest: {e}"),
                }),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(SweepError::io(path, e)),
        }
    }

    /// Why `self` (found) is not `want`, if it is not.
    fn differs(&self, want: &Self) -> Option<String> {
        if self.oaca != want.oaca {
            Some(format!(
                "it holds work of oaca {}, this is {}",
                self.oaca, want.oaca
            ))
        } else if self.sweep_sha256 != want.sweep_sha256 {
            Some("it holds work of another sweep file, or of this one before it changed".into())
        } else if self.base_sha256 != want.base_sha256 {
            Some("the base config changed since its work was done".into())
        } else if self.inputs != want.inputs {
            let changed = want
                .inputs
                .iter()
                .find(|(path, hash)| self.inputs.get(*path) != Some(hash))
                .map(|(path, _)| path)
                .or_else(|| self.inputs.keys().find(|p| !want.inputs.contains_key(*p)));
            Some(match changed {
                Some(path) => format!("{path} changed since its work was done"),
                None => "the files the runs read changed".into(),
            })
        } else if self.shard != want.shard {
            let name =
                |s: Option<Shard>| s.map_or("the whole sweep".into(), |s| format!("shard {s}"));
            Some(format!(
                "it holds {}, not {}",
                name(self.shard),
                name(want.shard)
            ))
        } else if self != want {
            Some("it holds work of a sweep with other columns".into())
        } else {
            None
        }
    }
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
    let arms = Arms::default();
    progress.checking(plan.runs());
    let dir = &opts.out;
    let inputs = validate(plan, &arms, progress)?;
    if progress.cancelled() {
        return Err(SweepError::Cancelled { dir: dir.clone() });
    }
    let layout = layout(plan, &arms)?;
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
    let _lock = DirLock::take(dir)?;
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
            let path = dir.join(MANIFEST);
            write_atomic(&path, &manifest.bytes()).map_err(|e| SweepError::io(&path, e))?;
        }
    }
    let size = chunk_len(share.len);
    let chunks = share.len.div_ceil(size);
    let journal = Journal::open(&journal_path)?;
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
                let row = run_row(plan, &arms, &manifest.layout, r, dir, keep_width);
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

/// Checks every run of the sweep as `oaca run` does, on all workers (a shard too, so that
/// no shard of a bad sweep runs); the first bad run (in run order) is the error. Returns
/// the files the runs read, with their hashes.
/// A cancelled check stops checking (its result is then the caller's to discard).
fn validate(
    plan: &Plan,
    arms: &Arms,
    progress: &dyn Progress,
) -> Result<BTreeMap<String, String>, SweepError> {
    /// What the runs checked so far found: the first bad run, how many are bad, and the
    /// files they read. Folded, so that memory does not grow with the runs.
    #[derive(Default)]
    struct Found {
        first: Option<SweepError>,
        bad: u64,
        files: BTreeSet<PathBuf>,
    }
    let run_of = |e: &SweepError| match e {
        SweepError::Run { run, .. } => *run,
        _ => 0,
    };
    let merge = |mut a: Found, b: Found| {
        a.bad += b.bad;
        a.files.extend(b.files);
        a.first = match (a.first, b.first) {
            (Some(x), Some(y)) => Some(if run_of(&y) < run_of(&x) { y } else { x }),
            (x, y) => x.or(y),
        };
        a
    };
    let found = (0..plan.runs())
        .into_par_iter()
        .fold(Found::default, |mut found, r| {
            if progress.cancelled() {
                return found;
            }
            let checked = plan.experiment(r).and_then(|exp| {
                Setup::with_arms(&exp, arms).map_err(|error| plan.run_error(r, error))?;
                Ok(exp)
            });
            match checked {
                Ok(exp) => {
                    if let Some(f) = exp.trajectory.file() {
                        found.files.insert(f.clone());
                    }
                    found.files.extend(exp.robot.urdf);
                }
                Err(e) => {
                    found.bad += 1;
                    found = merge(
                        found,
                        Found {
                            first: Some(e),
                            ..Found::default()
                        },
                    );
                }
            }
            found
        })
        .reduce(Found::default, merge);
    match found.first {
        Some(SweepError::Run {
            run, values, error, ..
        }) => {
            return Err(SweepError::Run {
                run,
                values,
                error,
                others: found.bad - 1,
            })
        }
        Some(e) => return Err(e),
        None => {}
    }
    // By their canonical paths, which do not depend on where the sweep is run from.
    found
        .files
        .into_iter()
        .map(|path| {
            let io = |e| SweepError::io(&path, e);
            let canonical = std::fs::canonicalize(&path).map_err(io)?;
            let bytes = std::fs::read(&canonical).map_err(io)?;
            Ok((
                canonical.display().to_string(),
                crate::plan::sha256_hex(&bytes),
            ))
        })
        .collect::<Result<BTreeMap<_, _>, _>>()
}

/// The columns: the most joints and task axes of any robot of the sweep. Only the keys
/// `robot`, `robot.urdf` and `robot.model` change them, so one run per distinct value of
/// those is loaded.
fn layout(plan: &Plan, arms: &Arms) -> Result<Layout, SweepError> {
    let robot_keys: Vec<usize> = (0..plan.keys().len())
        .filter(|&i| {
            [PART, "robot", "robot.urdf", "robot.model"].contains(&plan.keys()[i].as_str())
        })
        .collect();
    let mut robots: BTreeMap<String, u64> = BTreeMap::new();
    let runs = if robot_keys.is_empty() {
        0..1
    } else {
        0..plan.runs()
    };
    for r in runs {
        let values = plan.values(r);
        let id: Vec<String> = robot_keys
            .iter()
            .map(|&i| format!("{:?}", values[i]))
            .collect();
        robots.entry(id.join("\u{0}")).or_insert(r);
    }
    let (mut dof, mut task_dim) = (0, 0);
    for &r in robots.values() {
        let exp = plan.experiment(r)?;
        let model = arms
            .load(&exp.robot)
            .map_err(|e| plan.run_error(r, e))?
            .model();
        dof = dof.max(model.dof());
        task_dim = task_dim.max(model.task_dim());
    }
    let layout = Layout::new(plan.keys(), &plan.shapes(), plan.together(), dof, task_dim);
    // A figure's metric must be a column of these robots' results.
    for (i, figure) in plan.file.figures.iter().enumerate() {
        let metric = figure.metric();
        if !layout.has_metric(metric) {
            return Err(SweepError::Config {
                path: plan.path.clone(),
                error: ConfigError::new(
                    format!("figure[{i}].metric"),
                    format!("the results have no `{metric}`: the sweep's robots have {dof} joints and {task_dim} task axes"),
                ),
            });
        }
    }
    Ok(layout)
}

/// Runs run `r` and gives its row; a run that stops early, or cannot run, is a row too.
fn run_row(
    plan: &Plan,
    arms: &Arms,
    layout: &Layout,
    r: u64,
    dir: &Path,
    keep_width: usize,
) -> Result<Vec<String>, SweepError> {
    let values = plan.values(r);
    let output = plan.experiment(r).and_then(|exp| {
        Setup::with_arms(&exp, arms)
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

/// Writes `results.parquet`, then `results.csv`, from the CSV text of every row of the
/// share; checks first that the rows are the share's runs in order. Returns the count of
/// rows and of stopped runs.
fn finish(dir: &Path, layout: &Layout, csv: &[u8], share: Share) -> Result<(u64, u64), SweepError> {
    let csv_path = dir.join(RESULTS_CSV);
    let rows = parse_results(&csv_path, csv, layout)?;
    let runs_ok = rows.len() as u64 == share.len
        && rows
            .iter()
            .enumerate()
            .all(|(p, row)| row[0].parse() == Ok(share.run(p as u64)));
    if !runs_ok {
        return Err(SweepError::Corrupt {
            path: csv_path,
            reason: "the rows are not the runs of the sweep in order".into(),
        });
    }
    let parquet_path = dir.join(RESULTS_PARQUET);
    write_atomic(&parquet_path, &parquet(layout, &rows)?)
        .map_err(|e| SweepError::io(&parquet_path, e))?;
    write_atomic(&csv_path, csv).map_err(|e| SweepError::io(&csv_path, e))?;
    Ok((rows.len() as u64, stopped(&rows)))
}

/// The rows of a results text, after checking its header against the layout.
fn parse_results(
    path: &Path,
    csv: &[u8],
    layout: &Layout,
) -> Result<Vec<csv::StringRecord>, SweepError> {
    let header = csv_rows(&[layout.header().iter().map(|s| s.to_string()).collect()]);
    let corrupt = |reason: String| SweepError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    let body = csv
        .strip_prefix(header.as_slice())
        .ok_or_else(|| corrupt("its header is not the sweep's columns".into()))?;
    read_rows(body, layout.columns.len()).map_err(corrupt)
}

/// A finished sweep's results, as its directory holds them.
pub struct Results {
    pub name: String,
    /// The sweep file's text.
    pub definition: String,
    /// The shard they are, if not the whole sweep.
    pub shard: Option<Shard>,
    pub layout: Layout,
    /// The rows of `results.csv`, in run order.
    pub rows: Vec<csv::StringRecord>,
}

/// Reads the results of the sweep run (or merged) into `dir`; an unfinished sweep is an
/// error that says so.
pub fn results(dir: &Path) -> Result<Results, SweepError> {
    let manifest = Manifest::read(&dir.join(MANIFEST))?.ok_or_else(|| SweepError::Corrupt {
        path: dir.to_path_buf(),
        reason: format!("holds no sweep ({MANIFEST} is missing)"),
    })?;
    if dir.join(JOURNAL).exists() || !dir.join(RESULTS_CSV).exists() {
        return Err(SweepError::Corrupt {
            path: dir.to_path_buf(),
            reason: "the sweep is not finished: run it again to complete it".into(),
        });
    }
    let corrupt = |reason: String| SweepError::Corrupt {
        path: dir.to_path_buf(),
        reason,
    };
    if crate::plan::sha256_hex(manifest.definition.as_bytes()) != manifest.sweep_sha256 {
        return Err(corrupt(format!(
            "{MANIFEST}'s sweep definition is not the sweep that ran"
        )));
    }
    let rows = read_results(dir, &manifest.layout)?;
    let share = Share::new(manifest.runs, manifest.shard);
    if rows.len() as u64 != share.len {
        return Err(corrupt(format!(
            "{RESULTS_CSV} has {} rows, not the {} runs of {MANIFEST}",
            rows.len(),
            share.len
        )));
    }
    for (p, row) in rows.iter().enumerate() {
        let run = share.run(p as u64);
        if row.get(0) != Some(run.to_string().as_str()) {
            return Err(corrupt(format!(
                "{RESULTS_CSV}'s row {} is not run {run}",
                p + 1
            )));
        }
    }
    Ok(Results {
        name: manifest.name,
        definition: manifest.definition,
        shard: manifest.shard,
        layout: manifest.layout,
        rows,
    })
}

fn read_results(dir: &Path, layout: &Layout) -> Result<Vec<csv::StringRecord>, SweepError> {
    let path = dir.join(RESULTS_CSV);
    let csv = std::fs::read(&path).map_err(|e| SweepError::io(&path, e))?;
    parse_results(&path, &csv, layout)
}

fn stopped(rows: &[csv::StringRecord]) -> u64 {
    rows.iter()
        .filter(|r| r.get(r.len() - 1).is_some_and(|s| !s.is_empty()))
        .count() as u64
}

fn chunk_path(dir: &Path, c: u64) -> PathBuf {
    dir.join(CHUNKS).join(format!("{c}.csv"))
}

/// The lock on a directory, held while a process writes there; the system releases it if
/// the process dies, and dropping it removes the lock file.
struct DirLock {
    path: PathBuf,
    _file: File,
}

impl DirLock {
    /// Creates `dir` if needed and locks it.
    fn take(dir: &Path) -> Result<Self, SweepError> {
        if dir.exists() && !dir.is_dir() {
            let e = std::io::Error::new(std::io::ErrorKind::NotADirectory, "not a directory");
            return Err(SweepError::io(dir, e));
        }
        std::fs::create_dir_all(dir).map_err(|e| SweepError::io(dir, e))?;
        let path = dir.join(LOCK);
        loop {
            let file = File::options()
                .create(true)
                .truncate(false)
                .write(true)
                .open(&path)
                .map_err(|e| SweepError::io(&path, e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(std::fs::TryLockError::WouldBlock) => {
                    return Err(SweepError::Busy {
                        dir: dir.to_path_buf(),
                    })
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(SweepError::io(&path, e)),
            }
            // The file may have been removed by its last holder between our open and our
            // lock: then the lock is on a file no one else will open, so take the new one.
            if same_file(&file, &path) {
                return Ok(Self { path, _file: file });
            }
        }
    }
}

#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked, so no one takes the old file after us.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Removes a sweep's files from `dir`, and nothing else: the files it names, chunks and
/// kept runs by their names, their directories when that empties them, and `sweep.json`
/// last (a kill midway leaves a directory `--restart` clears again).
fn clear(dir: &Path) -> Result<(), SweepError> {
    for name in [RESULTS_CSV, RESULTS_PARQUET, JOURNAL] {
        remove(&dir.join(name))?;
    }
    remove_ours(&dir.join(CHUNKS), is_chunk)?;
    remove_ours(&dir.join(RUNS), is_kept_run)?;
    remove(&dir.join(MANIFEST))
}

fn remove(path: &Path) -> Result<(), SweepError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SweepError::io(path, e)),
        _ => Ok(()),
    }
}

/// Removes the files of `sub` with names of ours and our temporary files, then `sub` if
/// that empties it.
fn remove_ours(sub: &Path, ours: fn(&str) -> bool) -> Result<(), SweepError> {
    for path in files_named(sub, ours) {
        remove(&path)?;
    }
    if real_dir(sub) {
        oaca_lab::output::remove_orphan_temps(sub);
        // Kept if something else is in it.
        let _ = std::fs::remove_dir(sub);
    }
    Ok(())
}

/// Removes what a killed process left in a directory we hold: temporary files, and, in a
/// sweep's directory, chunks no journal counts (the journal is removed before them once the
/// results are written). Best effort: what cannot be removed is left.
fn tidy(dir: &Path, ours: bool) {
    oaca_lab::output::remove_orphan_temps(dir);
    for sub in [dir.join(CHUNKS), dir.join(RUNS)] {
        if real_dir(&sub) {
            oaca_lab::output::remove_orphan_temps(&sub);
        }
    }
    if ours && !dir.join(JOURNAL).exists() {
        let _ = remove_ours(&dir.join(CHUNKS), is_chunk);
    }
}

/// A directory without a `sweep.json` that holds a sweep's files is someone else's.
fn refuse_foreign(dir: &Path) -> Result<(), SweepError> {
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

fn real_dir(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok_and(|m| m.is_dir())
}

/// `<c>.csv`.
fn is_chunk(name: &str) -> bool {
    name.strip_suffix(".csv")
        .is_some_and(|c| !c.is_empty() && c.bytes().all(|b| b.is_ascii_digit()))
}

/// `run-<r>.csv`.
fn is_kept_run(name: &str) -> bool {
    name.strip_prefix("run-").is_some_and(is_chunk)
}

/// The files of `dir` with names of ours; none if `dir` is not a real directory (a link
/// out of the sweep's directory is never followed).
fn files_named(dir: &Path, ours: fn(&str) -> bool) -> Vec<PathBuf> {
    if !real_dir(dir) {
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

/// The journal of finished chunks.
struct Journal {
    path: PathBuf,
    file: File,
    /// The chunks of the journal's whole lines, with their files' hashes.
    lines: BTreeMap<u64, String>,
}

impl Journal {
    /// Opens (or creates) the journal, dropping a last line a kill left half written.
    fn open(path: &Path) -> Result<Self, SweepError> {
        let io = |e| SweepError::io(path, e);
        let text = match std::fs::read(path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
            Err(e) => return Err(io(e)),
        };
        let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        let mut lines = BTreeMap::new();
        // A line that is not a journal line (what a power loss can leave) counts for
        // nothing: its chunk runs again.
        for line in String::from_utf8_lossy(&text[..whole]).lines() {
            if let ["chunk", c, hash] = line.split(' ').collect::<Vec<_>>().as_slice() {
                if let (Ok(c), 64) = (c.parse::<u64>(), hash.len()) {
                    lines.insert(c, hash.to_string());
                }
            }
        }
        let file = File::options()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        file.set_len(whole as u64).map_err(io)?;
        Ok(Self {
            path: path.to_path_buf(),
            file,
            lines,
        })
    }

    /// The chunks below `chunks` whose file is in place with the journal's hash.
    fn done(&self, dir: &Path, chunks: u64) -> BTreeSet<u64> {
        let mut done = BTreeSet::new();
        for (&c, hash) in self.lines.range(..chunks) {
            match std::fs::read(chunk_path(dir, c)) {
                Ok(bytes) if crate::plan::sha256_hex(&bytes) == *hash => {
                    done.insert(c);
                }
                _ => {}
            }
        }
        done
    }

    /// Records chunk `c` as done, with its file's bytes, once the file is in place.
    fn commit(&mut self, c: u64, bytes: &[u8]) -> Result<(), SweepError> {
        let line = format!("chunk {c} {}\n", crate::plan::sha256_hex(bytes));
        self.file
            .write_all(line.as_bytes())
            .map_err(|e| SweepError::io(&self.path, e))
    }
}

/// Merges the directories of a sweep's shards into `out`: every shard once, none missing.
/// The files are byte-identical to those of the sweep run whole.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<Outcome, SweepError> {
    let start = Instant::now();
    let mut shards: BTreeMap<u64, (PathBuf, Manifest)> = BTreeMap::new();
    let mut first: Option<Manifest> = None;
    for dir in dirs {
        let path = dir.join(MANIFEST);
        let m = Manifest::read(&path)?.ok_or_else(|| {
            SweepError::Shard(format!(
                "{} holds no sweep ({MANIFEST} is missing)",
                dir.display()
            ))
        })?;
        let shard = m.shard.ok_or_else(|| {
            SweepError::Shard(format!(
                "{} holds a whole sweep, not a shard",
                dir.display()
            ))
        })?;
        if let Some(f) = &first {
            let same = Manifest {
                shard: f.shard,
                ..m.clone()
            };
            if let Some(reason) = same.differs(f) {
                return Err(SweepError::Shard(format!(
                    "{} is not a shard of the same sweep as {}: {reason}",
                    dir.display(),
                    dirs[0].display()
                )));
            }
            if shard.count != f.shard.expect("a shard").count {
                return Err(SweepError::Shard(format!(
                    "{} is shard {shard}, but {} is shard {}",
                    dir.display(),
                    dirs[0].display(),
                    f.shard.expect("a shard")
                )));
            }
        }
        if let Some((other, _)) = shards.get(&shard.index) {
            return Err(SweepError::Shard(format!(
                "shards overlap: {} and {} are both shard {shard}",
                other.display(),
                dir.display()
            )));
        }
        first.get_or_insert_with(|| m.clone());
        shards.insert(shard.index, (dir.clone(), m));
    }
    let first = first.ok_or_else(|| SweepError::Shard("no shard directories given".into()))?;
    let count = first.shard.expect("a shard").count;
    let missing: Vec<String> = (1..=count)
        .filter(|k| !shards.contains_key(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Shard(format!(
            "shard {} of the sweep {} is missing",
            missing.join(", "),
            first.name
        )));
    }
    let mut parts = Vec::new();
    for (dir, m) in shards.values() {
        if !dir.join(RESULTS_CSV).exists() || dir.join(JOURNAL).exists() {
            return Err(SweepError::Shard(format!(
                "shard {} in {} is not finished: run it again to complete it",
                m.shard.expect("a shard"),
                dir.display()
            )));
        }
        let rows = read_results(dir, &m.layout)?;
        let want = Share::new(m.runs, m.shard).len;
        if rows.len() as u64 != want {
            return Err(SweepError::Shard(format!(
                "shard {} in {} has {} rows, not {want}",
                m.shard.expect("a shard"),
                dir.display(),
                rows.len()
            )));
        }
        parts.push(rows);
    }
    // Run r is row r / count of shard r % count + 1.
    let layout = &first.layout;
    let mut rows = Vec::with_capacity(first.runs as usize);
    let mut header = vec![layout
        .header()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()];
    for r in 0..first.runs {
        let part = &parts[(r % count) as usize];
        let row = part.get((r / count) as usize).ok_or_else(|| {
            SweepError::Shard(format!("shard {}/{count} lacks run {r}", r % count + 1))
        })?;
        rows.push(row.iter().map(str::to_string).collect::<Vec<_>>());
    }
    let canonical = |d: &Path| std::fs::canonicalize(d).ok();
    if let Some(o) = canonical(out) {
        if let Some(dir) = dirs.iter().find(|d| canonical(d).as_ref() == Some(&o)) {
            return Err(SweepError::Shard(format!(
                "{} is a shard: merge into another directory",
                dir.display()
            )));
        }
    }
    let manifest = Manifest {
        shard: None,
        ..first.clone()
    };
    let _lock = DirLock::take(out)?;
    if out.join(JOURNAL).exists() {
        return Err(SweepError::Changed {
            dir: out.to_path_buf(),
            reason: "a sweep is under way here".into(),
        });
    }
    match Manifest::read(&out.join(MANIFEST))? {
        Some(found) if found != manifest => {
            return Err(SweepError::Shard(format!(
                "{} holds other results; merge into a new directory or remove them",
                out.display()
            )));
        }
        Some(_) => {}
        None => refuse_foreign(out)?,
    }
    tidy(out, true);
    let path = out.join(MANIFEST);
    write_atomic(&path, &manifest.bytes()).map_err(|e| SweepError::io(&path, e))?;
    header.append(&mut rows);
    let csv = csv_rows(&header);
    let (n, stopped) = finish(out, layout, &csv, Share::new(first.runs, None))?;
    Ok(Outcome {
        dir: out.to_path_buf(),
        runs: n,
        computed: 0,
        stopped,
        seconds: start.elapsed().as_secs_f64(),
    })
}
