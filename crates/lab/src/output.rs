//! Files written by experiments: every file is written whole to a temporary name in its
//! directory and then renamed, so a reader never sees half a file.
//!
//! The temporary names are `.oaca-<pid>-<random>.tmp` (and were `.<name>.<pid>.tmp` before
//! this writer). A run that is killed leaves its temporary files behind; the next write into
//! the same directory removes those that are stale, and never those of a run still going:
//! a writer holds an exclusive lock on its temporary file until the rename, which the
//! system releases when the process dies, in any PID namespace. A file counts as stale when
//! no one holds its lock, its pid is not running here, and it is older than [`STALE_AGE`]
//! (the moment between creating a file and locking it).

use crate::run::RunOutput;
use oaca_control::Law;
use oaca_sim::Record;
use serde::Serialize;
use std::collections::BTreeMap;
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
/// of dead runs in that directory first.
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

/// The pid in a temporary file name of ours: `.oaca-<pid>-<6 letters or digits>.tmp`, or
/// the earlier writer's `.<name>.<pid>.tmp`. A pid is digits without a leading zero.
fn temp_pid(name: &str) -> Option<u32> {
    let pid = |digits: &str| {
        let plain = !digits.is_empty()
            && !digits.starts_with('0')
            && digits.bytes().all(|b| b.is_ascii_digit());
        plain.then(|| digits.parse().ok()).flatten()
    };
    let rest = name.strip_suffix(TEMP_SUFFIX)?;
    match rest.strip_prefix(TEMP_PREFIX) {
        Some(ours) => {
            let (digits, random) = ours.split_once('-')?;
            let random_part =
                random.len() == TEMP_RANDOM && random.bytes().all(|b| b.is_ascii_alphanumeric());
            random_part.then(|| pid(digits)).flatten()
        }
        None => {
            let (file, digits) = rest.strip_prefix('.')?.rsplit_once('.')?;
            (!file.is_empty()).then(|| pid(digits)).flatten()
        }
    }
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
/// another run removes first, or one that cannot be removed, is left to it.
fn remove_stale_temps(dir: &Path) {
    remove_temps(dir, false);
}

/// Removes every temporary file of ours in `dir` that no writer holds, however young and
/// whatever its pid: for a directory whose caller keeps every other writer out (a sweep
/// holding its directory's lock), where a file not locked is a killed writer's.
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

/// Column names of a run CSV: `t, q1.., dq1.., q1_ref.., x, y[, z], x_ref.., tau1..,
/// tau_cmd1.., law1..`: `tau` is the torque applied, `tau_cmd` the controller's command
/// before the plant clipped it to the torque limits. A shaped reference (`kind = "ruckig"`)
/// adds its raw target last, `q1_target.., x_target..`, which the metrics measure against.
pub fn run_csv_header(record: &Record) -> Vec<String> {
    let task = ["x", "y", "z"];
    let n = record.dof;
    let mut h = vec!["t".to_string()];
    h.extend((1..=n).map(|i| format!("q{i}")));
    h.extend((1..=n).map(|i| format!("dq{i}")));
    h.extend((1..=n).map(|i| format!("q{i}_ref")));
    h.extend(task[..record.task_dim].iter().map(|s| s.to_string()));
    h.extend(task[..record.task_dim].iter().map(|s| format!("{s}_ref")));
    h.extend((1..=n).map(|i| format!("tau{i}")));
    h.extend((1..=n).map(|i| format!("tau_cmd{i}")));
    h.extend((1..=record.axes()).map(|i| format!("law{i}")));
    if record.target.is_some() {
        h.extend((1..=n).map(|i| format!("q{i}_target")));
        h.extend(
            task[..record.task_dim]
                .iter()
                .map(|s| format!("{s}_target")),
        );
    }
    h
}

/// The run as CSV text. The `law` columns name the law each axis held (`Law::name`).
pub fn run_csv(record: &Record) -> Vec<u8> {
    // About 24 bytes a value.
    let width = Record::width(record.dof, record.task_dim, record.axes())
        + (record.target.as_ref()).map_or(0, |_| Record::target_width(record.dof, record.task_dim));
    let mut out = Vec::with_capacity(record.len() * 24 * width);
    out.extend_from_slice(run_csv_header(record).join(",").as_bytes());
    out.push(b'\n');
    let mut buf = ryu::Buffer::new();
    let (n, m, a) = (record.dof, record.task_dim, record.axes());
    for k in 0..record.len() {
        let mut first = true;
        let mut put = |out: &mut Vec<u8>, v: f64| {
            if !first {
                out.push(b',');
            }
            first = false;
            if v.is_finite() {
                out.extend_from_slice(buf.format_finite(v).as_bytes());
            } else {
                out.extend_from_slice(b"NaN");
            }
        };
        put(&mut out, record.t[k]);
        for (values, w) in [
            (&record.q, n),
            (&record.dq, n),
            (&record.q_ref, n),
            (&record.x, m),
            (&record.x_ref, m),
            (&record.tau, n),
            (&record.tau_cmd, n),
        ] {
            for &v in &values[k * w..(k + 1) * w] {
                put(&mut out, v);
            }
        }
        for law in &record.laws[k * a..(k + 1) * a] {
            out.push(b',');
            out.extend_from_slice(law.name().as_bytes());
        }
        if let Some(target) = &record.target {
            for (values, w) in [(&target.q, n), (&target.x, m)] {
                for &v in &values[k * w..(k + 1) * w] {
                    put(&mut out, v);
                }
            }
        }
        out.push(b'\n');
    }
    out
}

/// `summary.json`: the run's metrics, its limits and how it ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub name: String,
    pub controller: &'static str,
    pub space: &'static str,
    pub alpha: f64,
    pub samples: usize,
    pub mae_joint: Vec<f64>,
    pub mae_task: Vec<f64>,
    pub overshoot_joint: Vec<f64>,
    pub overshoot_task: Vec<f64>,
    pub growth_joint: Vec<f64>,
    pub growth_task: Vec<f64>,
    pub settling_time_joint: Vec<Option<f64>>,
    pub settling_time_task: Vec<Option<f64>>,
    pub time_within_joint: Vec<Option<f64>>,
    pub peak_torque: Vec<f64>,
    pub rms_torque: Vec<f64>,
    pub peak_command: Vec<f64>,
    /// `null` where a joint has no such limit.
    pub limits: LimitsSummary,
    pub command_over_limit: f64,
    /// `within limits`, or how many violations there were.
    pub verdict: String,
    pub violations: Vec<ViolationSummary>,
    pub reference_beyond: Vec<f64>,
    /// The share of axis-samples under each law, by the law's name.
    pub law_share: BTreeMap<&'static str, f64>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitsSummary {
    pub torque: Vec<Option<f64>>,
    pub lower: Vec<Option<f64>>,
    pub upper: Vec<Option<f64>>,
    pub velocity: Vec<Option<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViolationSummary {
    pub joint: String,
    pub kind: &'static str,
    pub start: f64,
    pub end: f64,
    pub amount: f64,
}

impl Summary {
    pub fn of(run: &RunOutput) -> Self {
        let (exp, record, m) = (&run.experiment, &run.record, &run.metrics);
        let finite = |values: &[f64]| -> Vec<Option<f64>> {
            values.iter().map(|v| v.is_finite().then_some(*v)).collect()
        };
        Self {
            name: exp.name.clone(),
            controller: exp.controller.kind.name(),
            space: record.space.name(),
            alpha: exp.controller.alpha,
            samples: record.len(),
            mae_joint: m.joint.mae.clone(),
            mae_task: m.task.mae.clone(),
            overshoot_joint: m.joint.overshoot.clone(),
            overshoot_task: m.task.overshoot.clone(),
            growth_joint: m.joint.growth.clone(),
            growth_task: m.task.growth.clone(),
            settling_time_joint: m.joint.settling_time.clone(),
            settling_time_task: m.task.settling_time.clone(),
            time_within_joint: m.joint.time_within.clone(),
            peak_torque: m.peak_torque.clone(),
            rms_torque: m.rms_torque.clone(),
            peak_command: m.peak_command.clone(),
            limits: LimitsSummary {
                torque: finite(&record.limits.torque),
                lower: finite(&record.limits.lower),
                upper: finite(&record.limits.upper),
                velocity: finite(&record.limits.velocity),
            },
            command_over_limit: m.command_over_limit,
            verdict: match record.violations.len() {
                0 => "within limits".to_string(),
                n => format!("{n} limit violations"),
            },
            violations: record
                .violations
                .iter()
                .map(|v| ViolationSummary {
                    joint: record.joint_names[v.joint].clone(),
                    kind: v.kind.name(),
                    start: v.start,
                    end: v.end,
                    amount: v.amount,
                })
                .collect(),
            reference_beyond: record.reference_beyond.clone(),
            law_share: Law::ALL.iter().map(|&l| (l.name(), m.share(l))).collect(),
            stopped: run.stop.as_ref().map(|s| s.to_string()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pid no process can have: Linux's pids are below `pid_max`.
    fn dead_pid() -> u32 {
        std::fs::read_to_string("/proc/sys/kernel/pid_max")
            .ok()
            .and_then(|s| s.trim().parse().ok())
            .unwrap_or(4_194_304)
    }

    /// Writes `path` as a temporary file some time ago.
    fn leave(path: &Path, seconds_ago: u64) {
        std::fs::write(path, b"half").unwrap();
        let then = std::time::SystemTime::now() - std::time::Duration::from_secs(seconds_ago);
        std::fs::File::options()
            .write(true)
            .open(path)
            .unwrap()
            .set_modified(then)
            .unwrap();
    }

    #[test]
    fn writes_whole_files_and_removes_only_dead_runs_temps() {
        let dir = tempfile::tempdir().unwrap();
        let d = |name: String| dir.path().join(name);
        let dead = dead_pid();
        let stale = d(format!(".oaca-{dead}-abc123.tmp"));
        let legacy = d(format!(".run.csv.{dead}.tmp"));
        let live = d(format!(".oaca-{}-def456.tmp", std::process::id()));
        // A writer in another PID namespace: its pid is not running here, but it holds the lock.
        let locked = d(format!(".oaca-{dead}-ghi789.tmp"));
        // Just created: its writer may not have locked it yet.
        let young = d(format!(".oaca-{dead}-jkl012.tmp"));
        let other = d(".oaca-notes.tmp".into());
        for p in [&stale, &legacy, &live, &locked, &other] {
            leave(p, 10);
        }
        leave(&young, 0);
        let holder = std::fs::File::open(&locked).unwrap();
        holder.lock().unwrap();
        #[cfg(unix)]
        let link = {
            let link = d(format!(".oaca-{dead}-mno345.tmp"));
            std::os::unix::fs::symlink(&other, &link).unwrap();
            link
        };
        let path = dir.path().join("sub").join("table.csv");
        let bytes: Vec<u8> = (0..100_000u32).flat_map(|i| i.to_le_bytes()).collect();
        write_atomic(&path, &bytes).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), bytes);
        // The stale files of `sub/` only are looked at when writing there.
        assert!(stale.exists());
        write_atomic(&dir.path().join("a.csv"), b"a\n").unwrap();
        if cfg!(target_os = "linux") {
            assert!(!stale.exists(), "a dead run's temporary file is removed");
            assert!(!legacy.exists(), "and the earlier writer's");
        }
        assert!(live.exists(), "a running process's temporary file is kept");
        assert!(locked.exists(), "a locked one is kept, whatever its pid");
        assert!(young.exists(), "a young one is kept");
        assert!(other.exists(), "a name not of ours is kept");
        #[cfg(unix)]
        assert!(
            link.symlink_metadata().is_ok(),
            "a link is not followed or removed"
        );
        drop(holder);
        // Overwrites, and leaves no temporary file of its own.
        write_atomic(&path, b"short").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"short");
        let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, ["table.csv"]);
        assert_eq!(temp_pid(".oaca-42-x1Y2z3.tmp"), Some(42));
        assert_eq!(
            temp_pid(".table.csv.42.tmp"),
            Some(42),
            "the earlier writer's"
        );
        for other in [
            ".42.tmp",
            "table.csv.42.tmp",
            ".table.csv.tmp",
            ".oaca-x-1.tmp",
            ".oaca-+30001-abcdef.tmp",
            ".oaca-030001-abcdef.tmp",
            ".oaca-30001-my-notes-for-tomorrow.tmp",
            ".oaca-30001-.tmp",
            ".oaca-30001-abc def.tmp",
            ".run.csv.+42.tmp",
        ] {
            assert_eq!(temp_pid(other), None, "{other}");
        }
    }
}
