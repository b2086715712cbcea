//! Figures, reports and the paper: what `oaca paper` and `oaca run` show a reader, made
//! from the results of [`oaca_lab`]'s experiments.
//!
//! * [`plot`]: figures as PNG and SVG (plotters), written atomically.
//! * [`figures`]: the figures of a run and of the paper.
//! * [`report`]: a report written once as Markdown, and its self-contained HTML.
//! * [`template`]: a report's prose as Markdown files under `templates/`, filled from results.
//! * [`paper`]: `oaca paper`, the runs of [`oaca_lab::paper`] written up.

pub mod figures;
pub mod paper;
pub mod plot;
pub mod report;
pub mod sweep;
pub mod template;

use figures::run_figure;
use oaca_lab::output::{run_csv, Summary};
use oaca_lab::run::RunOutput;
use oaca_store::write_atomic;
use plot::{render, PlotError};
use std::path::{Path, PathBuf};

/// The files of one run in `dir`: `run.csv`, `summary.json` and the `tracking` figure.
/// Returns the summary's JSON text.
pub fn write_run(run: &RunOutput, dir: &Path) -> Result<String, WriteError> {
    let csv = dir.join("run.csv");
    write_atomic(&csv, &run_csv(&run.record))
        .map_err(|error| WriteError::Io { path: csv, error })?;
    let path = dir.join("summary.json");
    let json = serde_json::to_string_pretty(&Summary::of(run)).expect("a summary serialises");
    write_atomic(&path, json.as_bytes()).map_err(|error| WriteError::Io { path, error })?;
    render(&run_figure(run), &dir.join("tracking"))?;
    Ok(json)
}

/// A run's file that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("writing {}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("figure: {0}")]
    Figure(#[from] PlotError),
}
