//! What is checked before any run: every run's config, as `oaca run` checks it, and the
//! results' columns, from the sweep's robots.

use crate::plan::{sha256_hex, Plan, PART};
use crate::table::Layout;
use crate::Progress;
use crate::SweepError;
use oaca_lab::error::ConfigError;
use oaca_lab::robot::RobotCache;
use oaca_lab::setup::Setup;
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

/// Checks every run of the sweep as `oaca run` does, on all workers (a shard too, so that
/// no shard of a bad sweep runs); the first bad run (in run order) is the error. Returns
/// the files the runs read, with their hashes.
/// A cancelled check stops checking (its result is then the caller's to discard).
pub fn validate(
    plan: &Plan,
    robots: &RobotCache,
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
                Setup::with_cache(&exp, robots).map_err(|error| plan.run_error(r, error))?;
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
            Ok((canonical.display().to_string(), sha256_hex(&bytes)))
        })
        .collect::<Result<BTreeMap<_, _>, _>>()
}

/// The columns: the most joints and task axes of any robot of the sweep. Only the keys
/// `robot`, `robot.urdf` and `robot.model` change them, so one run per distinct value of
/// those is loaded.
pub fn layout(plan: &Plan, cache: &RobotCache) -> Result<Layout, SweepError> {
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
        let model = cache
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
