//! `oaca.run` and `oaca.sweep`'s compiled halves: a config run as `oaca run` runs it, and a
//! sweep run into a directory as `oaca sweep run` does.

use crate::arrays::{array, value_error};
use crate::config::toml_value;
use numpy::{PyArray1, PyArrayMethods};
use oaca_lab::config::Experiment;
use oaca_lab::output::Summary;
use oaca_lab::run::{run, RunOutput};
use oaca_sim::Record;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// The config `config` names: a path to a TOML file, or a dict of its keys (paths in it
/// relative to the working directory). Errors are prefixed as `oaca run` prefixes them.
fn experiment(config: &Bound<'_, PyAny>) -> PyResult<(Experiment, String)> {
    if let Ok(d) = config.cast::<PyDict>() {
        let toml::Value::Table(table) = toml_value(d.as_any(), "")? else {
            unreachable!("a dict is a table")
        };
        let exp = Experiment::from_table(table, Path::new(".")).map_err(value_error)?;
        return Ok((exp, String::new()));
    }
    let path: PathBuf = config.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "config must be a path to a TOML file or a dict of its keys, got {}",
            config
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string())
        ))
    })?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| value_error(format!("cannot read {}: {e}", path.display())))?;
    let base = path.parent().unwrap_or(Path::new("."));
    let label = format!("{}: ", path.display());
    let exp = Experiment::from_toml(&text, base).map_err(|e| value_error(format!("{label}{e}")))?;
    Ok((exp, label))
}

/// An integer argument's decimal text (numpy's integers too); anything else, a bool among
/// them, is a TypeError.
fn integer(name: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let index = (!value.is_instance_of::<PyBool>())
        .then(|| {
            value
                .py()
                .import("operator")?
                .call_method1("index", (value,))
        })
        .and_then(Result::ok);
    match index {
        Some(i) if !value.get_type().name()?.to_cow()?.starts_with("bool") => {
            Ok(i.str()?.to_string())
        }
        _ => Err(PyTypeError::new_err(format!(
            "{name}: must be an integer, got {}",
            value.get_type().name()?
        ))),
    }
}

/// An output directory must be named: an empty path would be the working directory.
fn check_out(dir: &Path) -> PyResult<()> {
    if dir.as_os_str().is_empty() {
        return Err(value_error("out: must be a directory path"));
    }
    Ok(())
}

/// The record's series as arrays, one row per sample.
fn series<'py>(py: Python<'py>, record: &Record) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let n = record.len();
    let (dof, task, axes) = (record.dof, record.task_dim, record.axes());
    d.set_item("t", array(py, record.t.clone(), &[n])?)?;
    let put = |name: &str, values: &[f64], width: usize| {
        d.set_item(name, array(py, values.to_vec(), &[n, width])?)
    };
    put("q", &record.q, dof)?;
    put("dq", &record.dq, dof)?;
    put("q_ref", &record.q_ref, dof)?;
    put("x", &record.x, task)?;
    put("x_ref", &record.x_ref, task)?;
    put("tau", &record.tau, dof)?;
    put("tau_cmd", &record.tau_cmd, dof)?;
    if let Some(target) = &record.target {
        put("q_target", &target.q, dof)?;
        put("x_target", &target.x, task)?;
    }
    let laws: Vec<u8> = record.laws.iter().map(|&l| l as u8).collect();
    d.set_item("laws", PyArray1::from_vec(py, laws).reshape([n, axes])?)?;
    d.set_item("joint_names", record.joint_names.clone())?;
    Ok(d)
}

/// Runs a config: `(series, summary JSON)`, and writes `oaca run`'s files into `out` when
/// given. The run is computed with the GIL released.
#[pyfunction]
#[pyo3(name = "_run", signature = (config, out=None))]
pub fn run_config<'py>(
    py: Python<'py>,
    config: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
) -> PyResult<(Bound<'py, PyDict>, String)> {
    let (exp, label) = experiment(config)?;
    if let Some(dir) = &out {
        check_out(dir)?;
    }
    // The run and its files, the figures among them, without the GIL.
    let (result, summary) = py
        .detach(|| {
            let result: RunOutput = run(&exp).map_err(|e| format!("{label}{e}"))?;
            let summary = match &out {
                Some(dir) => oaca_report::write_run(&result, dir).map_err(|e| e.to_string())?,
                None => serde_json::to_string_pretty(&Summary::of(&result))
                    .expect("a summary serialises"),
            };
            Ok::<_, String>((result, summary))
        })
        .map_err(value_error)?;
    Ok((series(py, &result.record)?, summary))
}

/// Runs a sweep, or shard `(k, n)` of it, into `out` (resuming what is there unless
/// `restart`), with `jobs` worker threads; the GIL is released meanwhile, and Ctrl-C stops
/// it at the next run (the finished chunks stay in `out`). Returns the results directory.
#[pyfunction]
#[pyo3(name = "_sweep", signature = (path, out, shard=None, jobs=None, restart=false))]
pub fn run_sweep(
    py: Python<'_>,
    path: PathBuf,
    out: PathBuf,
    shard: Option<(Bound<'_, PyAny>, Bound<'_, PyAny>)>,
    jobs: Option<Bound<'_, PyAny>>,
    restart: bool,
) -> PyResult<PathBuf> {
    // Read as the command line reads `--shard K/N` and `--jobs J`, so that any integer,
    // however large or negative, gets the command line's answer.
    let shard = match shard {
        Some((k, n)) => {
            let text = format!("{}/{}", integer("shard", &k)?, integer("shard", &n)?);
            Some(
                text.parse::<oaca_sweep::Shard>()
                    .map_err(|e| value_error(format!("shard: {e}")))?,
            )
        }
        None => None,
    };
    let jobs = match jobs {
        Some(j) => {
            let text = integer("jobs", &j)?;
            match text.parse::<u16>() {
                Ok(j) if j >= 1 => Some(usize::from(j)),
                _ => return Err(value_error(format!("jobs: must be 1 to 65535, got {text}"))),
            }
        }
        None => None,
    };
    check_out(&out)?;
    let plan = oaca_sweep::Plan::load(&path).map_err(value_error)?;
    let opts = oaca_sweep::Options {
        out,
        jobs,
        shard,
        restart,
    };
    // The sweep runs on its own thread, so that this one can take Ctrl-C (Python runs
    // signal handlers on the main thread only): it asks the sweep to stop at its next run.
    let interrupt = Interrupt(AtomicBool::new(false));
    let mut interrupted = None;
    let outcome = std::thread::scope(|s| {
        let sweep = s.spawn(|| oaca_sweep::run(&plan, &opts, &interrupt));
        while !sweep.is_finished() {
            py.detach(|| std::thread::sleep(SIGNAL_POLL));
            if interrupted.is_none() {
                if let Err(e) = py.check_signals() {
                    interrupt.0.store(true, Ordering::Relaxed);
                    interrupted = Some(e);
                }
            }
        }
        sweep
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    });
    if let Some(e) = interrupted {
        return Err(e);
    }
    // The command line's flag is the keyword here.
    let outcome =
        outcome.map_err(|e| value_error(e.to_string().replace("`--restart`", "`restart=True`")))?;
    Ok(outcome.dir)
}

/// How often a running sweep looks for Ctrl-C.
const SIGNAL_POLL: std::time::Duration = std::time::Duration::from_millis(20);

/// A sweep's stop request, set from Python's signal handlers.
struct Interrupt(AtomicBool);

impl oaca_sweep::Progress for Interrupt {
    fn cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
