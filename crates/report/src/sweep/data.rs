//! The results as the report reads them: rows grouped by part and by a key, the swept
//! values of a row as text, and the worst of a metric.

use oaca_sweep::figure::{Stat, DEFAULT_BY};
use oaca_sweep::plan::{KeyShape, PART};
use oaca_sweep::Results;
use std::collections::HashMap;

/// Rows of one part, or of one group, by index.
pub(super) type Rows = Vec<usize>;

/// The results with the shapes of their keys.
pub(super) struct Data {
    pub(super) results: Results,
    shapes: HashMap<String, KeyShape>,
    /// The key runs are grouped by, when it is swept.
    pub(super) by: Option<String>,
}

impl Data {
    pub(super) fn new(results: Results) -> Self {
        let shapes = results
            .layout
            .keys
            .iter()
            .cloned()
            .zip(results.layout.shapes.iter().cloned())
            .collect();
        let by = results
            .layout
            .keys
            .iter()
            .find(|k| *k == DEFAULT_BY)
            .cloned();
        Self {
            results,
            shapes,
            by,
        }
    }

    /// Column `column` of a row as `results.csv` has it; none if missing.
    pub(super) fn text(&self, row: usize, column: &str) -> Option<String> {
        self.results.column(column)?.text(row)
    }

    /// Column `column` of a row as a number; none if missing.
    pub(super) fn number(&self, row: usize, column: &str) -> Option<f64> {
        self.results.column(column)?.number(row)
    }

    /// A swept key's value in a run, as text (a list as `[a, b]`); empty if not set.
    pub(super) fn key(&self, row: usize, key: &str) -> String {
        match self.shapes.get(key) {
            Some(KeyShape::Floats(n)) => {
                let cells: Vec<String> = (1..=*n)
                    .filter_map(|i| self.text(row, &format!("{key}_{i}")))
                    .collect();
                match cells.is_empty() {
                    true => String::new(),
                    false => format!("[{}]", cells.join(", ")),
                }
            }
            _ => self.text(row, key).unwrap_or_default(),
        }
    }

    pub(super) fn is_numeric(&self, key: &str) -> bool {
        matches!(self.shapes.get(key), Some(KeyShape::Int | KeyShape::Float))
    }

    /// The rows by the value of `key`, in order of first appearance; all rows in one
    /// group named "" without a key.
    pub(super) fn groups(&self, rows: &[usize], key: Option<&str>) -> Vec<(String, Rows)> {
        let mut groups: Vec<(String, Rows)> = Vec::new();
        for &r in rows {
            let name = key.map_or(String::new(), |k| self.key(r, k));
            match groups.iter_mut().find(|(n, _)| *n == name) {
                Some((_, g)) => g.push(r),
                None => groups.push((name, vec![r])),
            }
        }
        groups
    }

    /// The rows of each part (one part named "" without parts).
    pub(super) fn parts(&self) -> Vec<(String, Rows)> {
        let all: Rows = (0..self.results.len()).collect();
        let part = self.results.column(PART).is_some().then_some(PART);
        self.groups(&all, part)
    }

    pub(super) fn run(&self, row: usize) -> u64 {
        self.results.run(row)
    }

    /// A run's swept values, for a table: `key = value, ...` without the part and `by`.
    pub(super) fn values(&self, row: usize) -> String {
        self.results
            .layout
            .keys
            .iter()
            .filter(|k| k.as_str() != PART && Some(k.as_str()) != self.by.as_deref())
            .map(|k| (k, self.key(row, k)))
            .filter(|(_, v)| !v.is_empty())
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The rows that set `key`.
    pub(super) fn with_key(&self, rows: &[usize], key: &str) -> Rows {
        rows.iter()
            .copied()
            .filter(|&r| !self.key(r, key).is_empty())
            .collect()
    }
}

/// The worst (largest) finite value of a metric (one value per row) over rows, with its
/// row.
pub(super) fn worst(rows: &[usize], metric: &[f64]) -> Option<(f64, usize)> {
    rows.iter()
        .map(|&r| (metric[r], r))
        .filter(|(v, _)| v.is_finite())
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// `stat` of the finite values of a metric over rows.
pub(super) fn stat(rows: &[usize], metric: &[f64], stat: Stat) -> f64 {
    let mut v: Vec<f64> = rows
        .iter()
        .map(|&r| metric[r])
        .filter(|x| x.is_finite())
        .collect();
    stat.of(&mut v)
}
