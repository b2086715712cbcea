//! A finished sweep's results: `results.csv`, checked against its manifest and read once
//! into typed columns.

use crate::columns::Values;
use crate::dir::{JOURNAL, MANIFEST, RESULTS_CSV};
use crate::manifest::Manifest;
use crate::plan::sha256_hex;
use crate::shard::{Shard, Share};
use crate::table::{csv_rows, read_rows, Layout};
use crate::SweepError;
use std::collections::HashMap;
use std::path::Path;

/// A finished sweep's results, as its directory holds them: one row per run, in run order.
#[derive(Clone, Debug)]
pub struct Results {
    pub name: String,
    /// The sweep file's text.
    pub definition: String,
    /// The shard they are, if not the whole sweep.
    pub shard: Option<Shard>,
    pub layout: Layout,
    /// One per layout column, in its order.
    columns: Vec<Values>,
    /// Where each column is, by name.
    index: HashMap<String, usize>,
    share: Share,
}

impl Results {
    /// The number of rows.
    pub fn len(&self) -> usize {
        self.share.len as usize
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The run of row `row`.
    pub fn run(&self, row: usize) -> u64 {
        self.share.run(row as u64)
    }

    /// The column `name`, if the results have it.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.index.get(name).map(|&j| &self.columns[j])
    }

    /// A metric of every row: its column, or for a per-axis metric's name
    /// (`overshoot_joint`) the worst (largest) of the row's axes; NaN where a row has none.
    pub fn metric(&self, name: &str) -> Vec<f64> {
        let axes: Vec<&Values> = match self.column(name) {
            Some(c) => vec![c],
            None => (1..)
                .map_while(|i| self.column(&format!("{name}_{i}")))
                .collect(),
        };
        (0..self.len())
            .map(|r| (axes.iter().filter_map(|c| c.number(r))).fold(f64::NAN, f64::max))
            .collect()
    }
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
    if sha256_hex(manifest.definition.as_bytes()) != manifest.sweep_sha256 {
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
    let columns =
        Values::read_all(&manifest.layout, &rows).map_err(|reason| SweepError::Corrupt {
            path: dir.join(RESULTS_CSV),
            reason,
        })?;
    let index = (manifest.layout.columns.iter().enumerate())
        .map(|(j, c)| (c.name.clone(), j))
        .collect();
    Ok(Results {
        name: manifest.name,
        definition: manifest.definition,
        shard: manifest.shard,
        layout: manifest.layout,
        columns,
        index,
        share,
    })
}

/// The rows of `dir`'s `results.csv`, as text.
pub(crate) fn read_results(
    dir: &Path,
    layout: &Layout,
) -> Result<Vec<csv::StringRecord>, SweepError> {
    let path = dir.join(RESULTS_CSV);
    let csv = std::fs::read(&path).map_err(|e| SweepError::io(&path, e))?;
    parse_results(&path, &csv, layout)
}

/// The rows of a results text, after checking its header against the layout.
pub(crate) fn parse_results(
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

/// The rows whose run stopped early or could not run: a `stopped` cell, the last, is set.
pub(crate) fn stopped(rows: &[csv::StringRecord]) -> u64 {
    rows.iter()
        .filter(|r| r.get(r.len() - 1).is_some_and(|s| !s.is_empty()))
        .count() as u64
}
