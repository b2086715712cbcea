//! The results table: its columns, and one row per run as CSV text.
//!
//! A row is CSV text from the moment its run ends: chunks, shards and the final file hold
//! the same bytes, so the results are byte-identical however the runs were spread. The
//! Parquet file is made from that text, read into [`Values`](crate::Values). Numbers are
//! written shortest-round-trip (ryu) and read back exactly; an empty cell is a missing
//! value (a metric that is not finite, or a joint a smaller robot does not have).

use crate::plan::KeyShape;
use oaca_control::Law;
use oaca_lab::output::Summary;
use serde::{Deserialize, Serialize};

/// A column's type, in the CSV's text and in Parquet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Kind {
    Int,
    Float,
    Bool,
    Text,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Column {
    pub name: String,
    pub kind: Kind,
}

/// The columns of a sweep's results: `run`, the swept keys, the metrics of `summary.json`
/// for the largest robot of the sweep, and `stopped`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Layout {
    pub columns: Vec<Column>,
    /// The swept keys and their shapes, in column order.
    pub keys: Vec<String>,
    pub shapes: Vec<KeyShape>,
    /// The keys one grid axis sets together.
    #[serde(default)]
    pub together: Vec<Vec<String>>,
    dof: usize,
    task_dim: usize,
}

/// The per-joint metrics, in `summary.json`'s order, as `(name, per task axis)`.
const PER_AXIS: [(&str, bool); 16] = [
    ("mae_joint", false),
    ("mae_task", true),
    ("overshoot_joint", false),
    ("overshoot_task", true),
    ("growth_joint", false),
    ("growth_task", true),
    ("settling_time_joint", false),
    ("settling_time_task", true),
    ("time_within_joint", false),
    ("peak_torque", false),
    ("rms_torque", false),
    ("peak_command", false),
    ("limits_torque", false),
    ("limits_lower", false),
    ("limits_upper", false),
    ("limits_velocity", false),
];

impl Layout {
    /// The columns for these keys, over runs of at most `dof` joints and `task_dim` task
    /// axes.
    pub fn new(
        keys: &[String],
        shapes: &[KeyShape],
        together: Vec<Vec<String>>,
        dof: usize,
        task_dim: usize,
    ) -> Self {
        let mut columns = vec![column("run", Kind::Int)];
        for (key, shape) in keys.iter().zip(shapes) {
            match shape {
                KeyShape::Int => columns.push(column(key, Kind::Int)),
                KeyShape::Float => columns.push(column(key, Kind::Float)),
                KeyShape::Bool => columns.push(column(key, Kind::Bool)),
                KeyShape::Text | KeyShape::Toml => columns.push(column(key, Kind::Text)),
                KeyShape::Floats(n) => {
                    columns.extend((1..=*n).map(|i| column(&format!("{key}_{i}"), Kind::Float)))
                }
            }
        }
        columns.push(column("samples", Kind::Int));
        let per_axis = |name: &'static str, task: bool| {
            let n = if task { task_dim } else { dof };
            (1..=n).map(move |i| column(&format!("{name}_{i}"), Kind::Float))
        };
        for (name, task) in PER_AXIS {
            columns.extend(per_axis(name, task));
        }
        for name in SCALARS {
            let kind = if name == "violations" {
                Kind::Int
            } else {
                Kind::Float
            };
            columns.push(column(name, kind));
        }
        columns.extend(per_axis("reference_beyond", false));
        for law in oaca_control_laws() {
            columns.push(column(&format!("law_share_{law}"), Kind::Float));
        }
        columns.push(column("stopped", Kind::Text));
        Self {
            columns,
            keys: keys.to_vec(),
            shapes: shapes.to_vec(),
            together,
            dof,
            task_dim,
        }
    }

    /// Whether the results have `metric`: its column, or a per-axis metric's first.
    pub fn has_metric(&self, metric: &str) -> bool {
        let first = format!("{metric}_1");
        self.columns
            .iter()
            .any(|c| c.name == metric || c.name == first)
    }

    /// The header row.
    pub fn header(&self) -> Vec<&str> {
        self.columns.iter().map(|c| c.name.as_str()).collect()
    }

    /// One run's row: its swept values and its summary, or why it has none.
    pub fn row(
        &self,
        run: u64,
        values: &[Option<toml::Value>],
        outcome: Result<&Summary, &str>,
    ) -> Vec<String> {
        let mut row = Vec::with_capacity(self.columns.len());
        row.push(run.to_string());
        for (value, shape) in values.iter().zip(&self.shapes) {
            let Some(value) = value else {
                // A key this run's part does not sweep.
                let width = match shape {
                    KeyShape::Floats(n) => *n,
                    _ => 1,
                };
                row.extend(std::iter::repeat_n(String::new(), width));
                continue;
            };
            match shape {
                KeyShape::Floats(n) => {
                    let list = value.as_array().map(Vec::as_slice).unwrap_or(&[]);
                    row.extend((0..*n).map(|i| list.get(i).map_or(String::new(), as_float)));
                }
                KeyShape::Text => row.push(value.as_str().unwrap_or_default().to_string()),
                KeyShape::Toml => row.push(value.to_string()),
                KeyShape::Float => row.push(as_float(value)),
                KeyShape::Int | KeyShape::Bool => row.push(number(value)),
            }
        }
        match outcome {
            Ok(summary) => self.metrics(summary, &mut row),
            Err(reason) => {
                row.resize(self.columns.len() - 1, String::new());
                row.push(reason.to_string());
            }
        }
        debug_assert_eq!(row.len(), self.columns.len());
        row
    }

    fn metrics(&self, s: &Summary, row: &mut Vec<String>) {
        // Every field, so that a new one in summary.json must be placed here.
        let Summary {
            name: _,
            // The inputs: swept ones are columns already, the rest are the base's.
            controller: _,
            space: _,
            alpha: _,
            samples,
            mae_joint,
            mae_task,
            overshoot_joint,
            overshoot_task,
            growth_joint,
            growth_task,
            settling_time_joint,
            settling_time_task,
            time_within_joint,
            peak_torque,
            rms_torque,
            peak_command,
            limits,
            command_over_limit,
            // The count of `violations`, in words.
            verdict: _,
            violations,
            reference_beyond,
            law_share,
            stopped,
        } = s;
        row.push(samples.to_string());
        let all = |v: &[f64]| v.iter().map(|&x| Some(x)).collect::<Vec<_>>();
        let lists: [Vec<Option<f64>>; 16] = [
            all(mae_joint),
            all(mae_task),
            all(overshoot_joint),
            all(overshoot_task),
            all(growth_joint),
            all(growth_task),
            settling_time_joint.clone(),
            settling_time_task.clone(),
            time_within_joint.clone(),
            all(peak_torque),
            all(rms_torque),
            all(peak_command),
            limits.torque.clone(),
            limits.lower.clone(),
            limits.upper.clone(),
            limits.velocity.clone(),
        ];
        for (list, (_, task)) in lists.iter().zip(PER_AXIS) {
            let n = if task { self.task_dim } else { self.dof };
            row.extend((0..n).map(|i| list.get(i).copied().flatten().map_or(String::new(), float)));
        }
        row.push(float(*command_over_limit));
        row.push(violations.len().to_string());
        for kind in ["position", "velocity"] {
            let worst = violations
                .iter()
                .filter(|v| v.kind == kind)
                .fold(0.0_f64, |m, v| m.max(v.amount));
            row.push(float(worst));
        }
        row.extend(
            (0..self.dof).map(|i| reference_beyond.get(i).map_or(String::new(), |&x| float(x))),
        );
        for law in oaca_control_laws() {
            row.push(law_share.get(law).map_or(String::new(), |&x| float(x)));
        }
        row.push(stopped.clone().unwrap_or_default());
    }
}

/// The scalar metrics, after the per-axis ones.
const SCALARS: [&str; 4] = [
    "command_over_limit",
    "violations",
    "position_violation",
    "velocity_violation",
];

/// Whether `name` is a metric of the results: a metric column (`overshoot_joint_2`,
/// `command_over_limit`, `law_share_cea`), or a per-axis metric's name (`overshoot_joint`).
pub fn is_metric(name: &str) -> bool {
    let per_axis = |base: &str| {
        base == name
            || name
                .strip_prefix(base)
                .and_then(|rest| rest.strip_prefix('_'))
                .is_some_and(|i| {
                    i.bytes().all(|b| b.is_ascii_digit()) && !i.starts_with('0') && !i.is_empty()
                })
    };
    PER_AXIS
        .iter()
        .map(|(n, _)| *n)
        .chain(["reference_beyond"])
        .any(per_axis)
        || SCALARS.contains(&name)
        || oaca_control_laws().any(|law| name.strip_prefix("law_share_") == Some(law))
}

fn column(name: &str, kind: Kind) -> Column {
    Column {
        name: name.to_string(),
        kind,
    }
}

/// The law names of `summary.json`'s `law_share`.
fn oaca_control_laws() -> impl Iterator<Item = &'static str> {
    Law::ALL.iter().map(|l| l.name())
}

/// A finite number as its shortest round-trip text; nothing for NaN and infinities.
pub(crate) fn float(x: f64) -> String {
    if x.is_finite() {
        ryu::Buffer::new().format_finite(x).to_string()
    } else {
        String::new()
    }
}

/// A value of a number column: an integer among numbers as the number the run used.
fn as_float(v: &toml::Value) -> String {
    match v {
        toml::Value::Integer(i) => float(*i as f64),
        v => number(v),
    }
}

fn number(v: &toml::Value) -> String {
    match v {
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Float(x) => float(*x),
        toml::Value::Boolean(b) => b.to_string(),
        other => other.to_string(),
    }
}

/// Rows as CSV text, without a header.
pub fn csv_rows(rows: &[Vec<String>]) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    for row in rows {
        w.write_record(row).expect("writing to memory");
    }
    w.into_inner().expect("writing to memory")
}

/// Reads rows of CSV text (without a header) that have `width` fields each.
pub fn read_rows(bytes: &[u8], width: usize) -> Result<Vec<csv::StringRecord>, String> {
    let mut r = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(false)
        .from_reader(bytes);
    let mut rows = Vec::new();
    for record in r.records() {
        let record = record.map_err(|e| e.to_string())?;
        if record.len() != width {
            return Err(format!("a row has {} fields, not {width}", record.len()));
        }
        rows.push(record);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_without_a_summary_keeps_its_values_and_says_why() {
        use toml::Value as V;
        let keys = ["a".to_string(), "b".to_string(), "c".to_string()];
        let shapes = [KeyShape::Float, KeyShape::Floats(3), KeyShape::Toml];
        let layout = Layout::new(&keys, &shapes, Vec::new(), 2, 2);
        let values = [
            Some(V::Integer(10)),
            Some(V::Array(vec![V::Integer(1), V::Float(0.5)])),
            Some(V::String("urdf".into())),
        ];
        let row = layout.row(7, &values, Err("it could not run"));
        assert_eq!(row.len(), layout.columns.len());
        // Integers in number columns as the numbers the run used; a short list, empty.
        assert_eq!(row[..6], ["7", "10.0", "1.0", "0.5", "", "\"urdf\""]);
        assert!(row[6..row.len() - 1].iter().all(String::is_empty));
        assert_eq!(row[row.len() - 1], "it could not run");
        let header = layout.header();
        assert_eq!(header[..6], ["run", "a", "b_1", "b_2", "b_3", "c"]);
        assert_eq!(header[6], "samples");
        assert_eq!(header[header.len() - 1], "stopped");
    }
}
