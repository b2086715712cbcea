//! `oaca sweep report DIR`: a sweep's results as `report.md` and a self-contained
//! `report.html`. On top, per part and controller, the worst cases and how often each
//! thing went wrong; then OACA against the other controllers run for run; the figures
//! the sweep file asks for (or chosen from its axes); the worst runs, by number, so any
//! can be rerun; and the sweep's definition.

mod data;
mod figures;
mod pairs;
mod summary;

use crate::plot::{render, PlotError};
use crate::report::{number as f, Document};
use data::Data;
use oaca_store::write_atomic;
use oaca_sweep::plan::SweepFile;
use oaca_sweep::SweepError;
use std::path::{Path, PathBuf};

/// Overshoot above this counts as overshoot in the summary (rad or m): far above the
/// arm's crossing floor with an exact model (about 1e-5 rad at most, docs/guarantee.md).
pub const OVERSHOOT_COUNTED: f64 = 1e-4;

/// Two runs' values tie when they differ by at most this, absolute, plus this share of
/// the larger.
pub const TIE: (f64, f64) = (1e-9, 0.01);

/// What a report wrote.
#[derive(Debug)]
pub struct Written {
    pub markdown: PathBuf,
    pub html: PathBuf,
    pub figures: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum SweepReportError {
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error("{0}")]
    Definition(String),
    #[error("figure: {0}")]
    Figure(#[from] PlotError),
    #[error("writing {}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// Writes `dir/report.md`, `dir/report.html` and the figures `dir/report-<k>.png` (and
/// `.svg`) from the finished sweep in `dir`.
pub fn write_sweep_report(dir: &Path) -> Result<Written, SweepReportError> {
    let results = oaca_sweep::results(dir)?;
    let file: SweepFile = oaca_lab::parse::parse_toml(&results.definition)
        .map_err(|e| SweepReportError::Definition(format!("sweep.json's definition: {e}")))?;
    let data = Data::new(results);
    let mut d = Document::new(format!("Sweep {}", data.results.name));
    data.overview(&mut d);
    data.summary(&mut d);
    data.pairs(&mut d);
    let specs = if file.figures.is_empty() {
        data.default_figures()
    } else {
        file.figures.clone()
    };
    if !specs.is_empty() {
        d.h(1, "Figures");
    }
    let mut figures = 0;
    for spec in &specs {
        for (fig, caption) in data.figure(spec) {
            figures += 1;
            let stem = format!("report-{figures}");
            render(&fig, &dir.join(&stem))?;
            d.figure(stem, caption);
        }
    }
    remove_stale_figures(dir, figures);
    data.worst_cases(&mut d);
    d.h(1, "The sweep");
    d.p(format!(
        "{} runs{}. The sweep file, as run (relative paths are relative to it):",
        data.results.len(),
        data.results
            .shard
            .map_or(String::new(), |s| format!(", shard {s}"))
    ));
    d.p(format!(
        "~~~~toml\n{}\n~~~~",
        data.results.definition.trim_end()
    ));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| SweepReportError::Io { path, error }
    };
    let markdown = dir.join("report.md");
    write_atomic(&markdown, d.markdown().as_bytes()).map_err(io(&markdown))?;
    let html = dir.join("report.html");
    let page = d.html(dir).map_err(io(&html))?;
    write_atomic(&html, page.as_bytes()).map_err(io(&html))?;
    Ok(Written {
        markdown,
        html,
        figures,
    })
}

/// Removes the figures of an earlier report that this one does not have.
fn remove_stale_figures(dir: &Path, figures: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let stale = name
            .to_str()
            .and_then(|n| n.strip_prefix("report-"))
            .and_then(|n| n.strip_suffix(".png").or_else(|| n.strip_suffix(".svg")))
            .and_then(|k| k.parse::<usize>().ok())
            .is_some_and(|k| k > figures);
        if stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// A number, or a dash for none.
fn or_dash(v: f64) -> String {
    match v.is_finite() {
        true => f(v),
        false => "–".into(),
    }
}

/// `k of n (p%)`.
fn share(k: usize, n: usize) -> String {
    match n {
        0 => "–".into(),
        n => format!("{k} ({:.1}%)", 100.0 * k as f64 / n as f64),
    }
}
