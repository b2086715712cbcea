//! Waypoint lists: inline `points` rows or a CSV file, read into times and points, and a
//! waypoint trajectory's errors at the config key of the point or limit they are about.

use crate::error::{check, ConfigError};
use oaca_controller::value::finite;
use oaca_controller::LengthError;
use oaca_sim::trajectory::TrajectoryError;
use std::path::Path;

/// The times and the points (row after row) of a waypoint list: inline `points` rows of
/// `[t, dim values]` or a CSV `file`, exactly one of them; each point's offset from the
/// first `scale`d.
pub(crate) fn waypoint_rows(
    points: Option<&[Vec<f64>]>,
    file: Option<&Path>,
    dim: usize,
    scale: f64,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    check("trajectory.scale", finite, scale)?;
    let rows = match (points, file) {
        (Some(_), Some(_)) => {
            return Err(ConfigError::new(
                "trajectory",
                "give either points or file, not both",
            ))
        }
        (None, None) => {
            return Err(ConfigError::new(
                "trajectory",
                "waypoints need points or a file",
            ))
        }
        (None, Some(f)) => read_waypoints(f, dim)?,
        (Some(p), None) => {
            if p.is_empty() {
                return Err(ConfigError::new(
                    "trajectory.points",
                    "needs at least one point",
                ));
            }
            if let Some(i) = p.iter().position(|row| row.len() != dim + 1) {
                return Err(ConfigError::new(
                    format!("trajectory.points[{i}]"),
                    format!("needs [t, {dim} values], got {} numbers", p[i].len()),
                ));
            }
            p.to_vec()
        }
    };
    let times = rows.iter().map(|r| r[0]).collect();
    let first = rows[0][1..].to_vec();
    // Unscaled points are kept as written, to the bit.
    let scaled = |(v, f): (&f64, &f64)| {
        if scale == 1.0 {
            *v
        } else {
            f + scale * (v - f)
        }
    };
    let values = rows
        .iter()
        .flat_map(|r| r[1..].iter().zip(&first).map(scaled))
        .collect();
    Ok((times, values))
}

/// A waypoint trajectory that cannot be built, as a config error: a point's problem names
/// the point, in the file or the list; a limit's names the limit.
pub(crate) fn trajectory_error(file: Option<&Path>, e: TrajectoryError) -> ConfigError {
    match e {
        TrajectoryError::Limit { what, axis, value } => {
            return ConfigError::new(
                format!("trajectory.{what}[{axis}]"),
                format!("must be finite and positive, got {value}"),
            )
        }
        TrajectoryError::Length(LengthError { what, .. }) => {
            return ConfigError::new(format!("trajectory.{what}"), e.to_string())
        }
        _ => {}
    }
    let point = match e {
        TrajectoryError::NonFiniteTime { point }
        | TrajectoryError::NonFiniteValue { point }
        | TrajectoryError::NotIncreasing { point, .. }
        | TrajectoryError::Ruckig { point, .. } => Some(point - 1),
        _ => None,
    };
    let field = match (file, point) {
        (Some(_), _) => "trajectory.file".to_string(),
        (None, Some(i)) => format!("trajectory.points[{i}]"),
        (None, None) => "trajectory.points".to_string(),
    };
    ConfigError::new(field, e.to_string())
}

/// Reads `t, v1, v2, ...` rows after a header line.
fn read_waypoints(path: &Path, dim: usize) -> Result<Vec<Vec<f64>>, ConfigError> {
    let field = "trajectory.file";
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| ConfigError::new(field, format!("cannot read {}: {e}", path.display())))?;
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let line = i + 2;
        let record =
            record.map_err(|e| ConfigError::new(field, format!("{}: {e}", path.display())))?;
        let row: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
        let row = row
            .map_err(|e| ConfigError::new(field, format!("{} line {line}: {e}", path.display())))?;
        if row.len() != dim + 1 {
            return Err(ConfigError::new(
                field,
                format!(
                    "{} line {line}: needs t and {dim} values, got {} columns",
                    path.display(),
                    row.len()
                ),
            ));
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(ConfigError::new(
            field,
            format!("{} has no waypoints", path.display()),
        ));
    }
    Ok(rows)
}
