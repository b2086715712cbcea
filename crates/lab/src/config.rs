//! The description of one experiment, as read from TOML by `oaca run` and as built by
//! `oaca paper`. Every field is checked before anything runs; errors name the field.

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A bad configuration value: the dotted path of the field and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ConfigError {
    pub field: String,
    pub message: String,
}

impl ConfigError {
    pub fn new(field: impl Into<String>, message: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// One simulated experiment.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    /// Names the run and its output file.
    pub name: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Control period `h` (s).
    #[serde(default = "default_period")]
    pub period: f64,
    /// RK4 steps per control period.
    #[serde(default = "default_substeps")]
    pub substeps: usize,
    #[serde(default)]
    pub robot: RobotConfig,
    /// Differences of the simulated plant from the controller's model.
    #[serde(default)]
    pub plant: PlantConfig,
    pub controller: ControllerConfig,
    pub trajectory: TrajectoryConfig,
    #[serde(default)]
    pub initial: InitialConfig,
    /// Directory for the run's files (default `results/<name>`); `--out` overrides it.
    pub output: Option<PathBuf>,
}

fn default_period() -> f64 {
    1e-3
}

fn default_substeps() -> usize {
    4
}

/// The robot, as the controller knows it.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// `two-link` (the paper's arm, the default).
    #[serde(default)]
    pub model: RobotModel,
    /// Gravity along -y (m/s²) for the two-link arm.
    pub gravity: Option<f64>,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RobotModel {
    #[default]
    TwoLink,
}

/// Model mismatch and actuator limits of the simulated plant.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlantConfig {
    /// A point mass at the tip (kg) that the controller does not know about.
    #[serde(default)]
    pub payload: f64,
    /// Factor on every link and rotor mass and inertia of the plant.
    pub mass_scale: Option<f64>,
    /// Per-joint torque bound (N·m); the controller's output is clipped to it.
    pub torque_limit: Option<Vec<f64>>,
    /// Per-joint viscous damping (N·m·s/rad) the controller does not know about.
    pub damping: Option<Vec<f64>>,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Computed torque driven by OACA.
    Oaca,
    /// Computed torque driven by the critically damped PD, no overshoot logic.
    Pd,
    /// Independent-joint PD with gravity compensation.
    IjPd,
    /// Independent-joint PID with gravity compensation and anti-windup.
    IjPid,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 4] = [Self::Oaca, Self::Pd, Self::IjPd, Self::IjPid];

    pub fn name(self) -> &'static str {
        match self {
            Self::Oaca => "oaca",
            Self::Pd => "pd",
            Self::IjPd => "ij-pd",
            Self::IjPid => "ij-pid",
        }
    }

    /// What the baseline is, in one phrase, for reports.
    pub fn describe(self) -> &'static str {
        match self {
            Self::Oaca => "computed torque (exact model) driven by OACA",
            Self::Pd => "computed torque (exact model) driven by the critically damped PD, same α, no overshoot logic",
            Self::IjPd => "independent-joint PD + gravity compensation, kp = b_ii α²/4, kd = b_ii α",
            Self::IjPid => "independent-joint PID + gravity compensation, triple pole at -α/2 via b_ii, anti-windup",
        }
    }

    pub fn is_model_based(self) -> bool {
        matches!(self, Self::Oaca | Self::Pd)
    }
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SpaceConfig {
    #[default]
    Joint,
    Task,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    pub kind: ControllerKind,
    /// The space the errors live in.
    #[serde(default)]
    pub space: SpaceConfig,
    /// The critically damped gain α (1/s).
    pub alpha: f64,
    /// Bound on |ë| per axis (OACA only), one value for all axes or one per axis.
    pub accel_bound: Option<Vec<f64>>,
    /// OACA's noise floor (axis units): within it, and with `|ė| ≤ α` times it, the
    /// axis counts as arrived and PD applies.
    #[serde(default = "default_tolerance")]
    pub position_tolerance: f64,
}

fn default_tolerance() -> f64 {
    1e-6
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectoryConfig {
    /// A circle of the tip in the x-y plane, at constant speed.
    Circle {
        center: Vec<f64>,
        radius: f64,
        /// Time for one lap (s).
        period: f64,
        /// Angle on the circle at t = 0 (rad).
        #[serde(default)]
        phase: f64,
    },
    /// Points at given times, inline (`points = [[t, v1, v2, ...], ...]`) or from a CSV
    /// file with a header row and the time in the first column.
    Waypoints {
        #[serde(default)]
        space: SpaceConfig,
        #[serde(default = "default_interpolation")]
        interpolation: InterpolationConfig,
        points: Option<Vec<Vec<f64>>>,
        file: Option<PathBuf>,
    },
}

fn default_interpolation() -> InterpolationConfig {
    InterpolationConfig::Smooth
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum InterpolationConfig {
    Hold,
    Linear,
    Smooth,
}

impl TrajectoryConfig {
    pub fn space(&self) -> SpaceConfig {
        match self {
            TrajectoryConfig::Circle { .. } => SpaceConfig::Task,
            TrajectoryConfig::Waypoints { space, .. } => *space,
        }
    }
}

/// The initial state, as an error from the reference in the controller's space.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialConfig {
    /// `e0 = reference - actual` at t = 0, one value for all axes or one per axis.
    #[serde(default = "zero")]
    pub error: Vec<f64>,
    /// `ė0`, likewise.
    #[serde(default = "zero")]
    pub error_rate: Vec<f64>,
}

fn zero() -> Vec<f64> {
    vec![0.0]
}

impl Default for InitialConfig {
    fn default() -> Self {
        Self {
            error: zero(),
            error_rate: zero(),
        }
    }
}

/// Most samples a run may have, to refuse a typo like `period = 1e-9` up front.
pub const MAX_SAMPLES: f64 = 2e7;

impl Experiment {
    /// Parses TOML; relative trajectory files are resolved against `base`.
    pub fn from_toml(text: &str, base: &Path) -> Result<Self, ConfigError> {
        let mut exp: Experiment = toml::from_str(text).map_err(|e| {
            let field = e
                .span()
                .map(|s| field_at(text, s.start))
                .unwrap_or_default();
            ConfigError::new(
                if field.is_empty() {
                    "config".to_string()
                } else {
                    field
                },
                e.message().to_string(),
            )
        })?;
        if let TrajectoryConfig::Waypoints { file: Some(f), .. } = &mut exp.trajectory {
            if f.is_relative() {
                *f = base.join(&*f);
            }
        }
        if let Some(dir) = &exp.output {
            if dir.as_os_str().is_empty() {
                return Err(ConfigError::new("output", "must be a directory path"));
            }
        }
        exp.validate()?;
        Ok(exp)
    }

    /// Checks every value; the first problem found is returned with its field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.name.trim().is_empty() || self.name.contains(['/', '\\']) {
            return Err(ConfigError::new(
                "name",
                "must be a non-empty file name without slashes",
            ));
        }
        positive("duration", self.duration)?;
        positive("period", self.period)?;
        if self.duration / self.period > MAX_SAMPLES {
            return Err(ConfigError::new(
                "period",
                format!(
                    "{} samples over {} s is more than {MAX_SAMPLES:e}",
                    self.duration / self.period,
                    self.duration
                ),
            ));
        }
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(ConfigError::new(
                "substeps",
                format!("must be between 1 and 1000, got {}", self.substeps),
            ));
        }
        if let Some(g) = self.robot.gravity {
            non_negative("robot.gravity", g)?;
        }
        let dof = 2;
        non_negative("plant.payload", self.plant.payload)?;
        if let Some(s) = self.plant.mass_scale {
            positive("plant.mass_scale", s)?;
        }
        if let Some(limit) = &self.plant.torque_limit {
            per_axis("plant.torque_limit", limit, dof, false)?;
            for (i, &v) in limit.iter().enumerate() {
                positive(&format!("plant.torque_limit[{i}]"), v)?;
            }
        }
        if let Some(d) = &self.plant.damping {
            per_axis("plant.damping", d, dof, false)?;
            for (i, &v) in d.iter().enumerate() {
                non_negative(&format!("plant.damping[{i}]"), v)?;
            }
        }
        let c = &self.controller;
        positive("controller.alpha", c.alpha)?;
        if c.alpha * self.period >= 2.0 {
            return Err(ConfigError::new(
                "controller.alpha",
                format!(
                    "α h = {} must be below 2, or the sampled PD loop is unstable (NOTES §5)",
                    c.alpha * self.period
                ),
            ));
        }
        let axes = 2;
        if let Some(bound) = &c.accel_bound {
            if c.kind != ControllerKind::Oaca {
                return Err(ConfigError::new(
                    "controller.accel_bound",
                    "applies to OACA only",
                ));
            }
            per_axis("controller.accel_bound", bound, axes, true)?;
            for (i, &v) in bound.iter().enumerate() {
                if v.is_nan() || v <= 0.0 {
                    return Err(ConfigError::new(
                        format!("controller.accel_bound[{i}]"),
                        format!("must be positive, got {v}"),
                    ));
                }
            }
        }
        non_negative("controller.position_tolerance", c.position_tolerance)?;
        if !c.kind.is_model_based() && c.space == SpaceConfig::Task {
            return Err(ConfigError::new(
                "controller.space",
                format!(
                    "{} is an independent-joint controller: it needs space = \"joint\"",
                    c.kind.name()
                ),
            ));
        }
        if c.space == SpaceConfig::Task && self.trajectory.space() == SpaceConfig::Joint {
            return Err(ConfigError::new(
                "trajectory.space",
                "a task-space controller needs a task-space trajectory",
            ));
        }
        self.validate_trajectory()?;
        per_axis("initial.error", &self.initial.error, axes, true)?;
        per_axis("initial.error_rate", &self.initial.error_rate, axes, true)?;
        for (name, v) in [
            ("initial.error", &self.initial.error),
            ("initial.error_rate", &self.initial.error_rate),
        ] {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(ConfigError::new(format!("{name}[{i}]"), "must be finite"));
            }
        }
        Ok(())
    }

    fn validate_trajectory(&self) -> Result<(), ConfigError> {
        match &self.trajectory {
            TrajectoryConfig::Circle {
                center,
                radius,
                period,
                phase,
            } => {
                if center.len() != 2 {
                    return Err(ConfigError::new(
                        "trajectory.center",
                        format!("needs 2 values (x, y), got {}", center.len()),
                    ));
                }
                for (i, &v) in center.iter().enumerate() {
                    finite(&format!("trajectory.center[{i}]"), v)?;
                }
                positive("trajectory.radius", *radius)?;
                positive("trajectory.period", *period)?;
                finite("trajectory.phase", *phase)
            }
            TrajectoryConfig::Waypoints { points, file, .. } => match (points, file) {
                (Some(_), Some(_)) => Err(ConfigError::new(
                    "trajectory",
                    "give either points or file, not both",
                )),
                (None, None) => Err(ConfigError::new(
                    "trajectory",
                    "waypoints need points or a file",
                )),
                (Some(p), None) => {
                    if p.is_empty() {
                        return Err(ConfigError::new(
                            "trajectory.points",
                            "needs at least one point",
                        ));
                    }
                    for (i, row) in p.iter().enumerate() {
                        if row.len() != 3 {
                            return Err(ConfigError::new(
                                format!("trajectory.points[{i}]"),
                                format!("needs [t, v1, v2], got {} values", row.len()),
                            ));
                        }
                    }
                    Ok(())
                }
                (None, Some(_)) => Ok(()),
            },
        }
    }

    /// A per-axis list that may be given as one value for all axes, expanded.
    pub fn expand(values: &[f64], axes: usize) -> Vec<f64> {
        if values.len() == 1 {
            vec![values[0]; axes]
        } else {
            values.to_vec()
        }
    }
}

fn finite(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::new(field, format!("must be finite, got {v}")))
    }
}

fn positive(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            format!("must be finite and positive, got {v}"),
        ))
    }
}

fn non_negative(field: &str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            format!("must be finite and non-negative, got {v}"),
        ))
    }
}

fn per_axis(
    field: &str,
    values: &[f64],
    axes: usize,
    one_for_all: bool,
) -> Result<(), ConfigError> {
    if values.len() == axes || (one_for_all && values.len() == 1) {
        Ok(())
    } else {
        let expected = if one_for_all {
            format!("1 or {axes}")
        } else {
            axes.to_string()
        };
        Err(ConfigError::new(
            field,
            format!("needs {expected} values, got {}", values.len()),
        ))
    }
}

/// The dotted key path of the TOML table entry that contains byte `offset`, for
/// parse errors that only carry a position.
fn field_at(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let table = before
        .lines()
        .rev()
        .find_map(|l| l.trim().strip_prefix('[').and_then(|r| r.split(']').next()))
        .map(|t| t.trim().to_string());
    let line = before.rsplit('\n').next().unwrap_or("");
    let rest_of_line = text[offset.min(text.len())..]
        .split('\n')
        .next()
        .unwrap_or("");
    let full = format!("{line}{rest_of_line}");
    let key = full
        .split('=')
        .next()
        .map(|k| k.trim().to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    match (table, key) {
        (Some(t), Some(k)) => format!("{t}.{k}"),
        (None, Some(k)) => k,
        (Some(t), None) => t,
        (None, None) => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"
name = "t"
duration = 1.0
[controller]
kind = "oaca"
alpha = 10.0
[trajectory]
kind = "circle"
center = [1.0, 0.5]
radius = 0.5
period = 10.0
"#;

    fn parse(text: &str) -> Result<Experiment, ConfigError> {
        Experiment::from_toml(text, Path::new("."))
    }

    #[test]
    fn defaults_fill_in() {
        let e = parse(GOOD).unwrap();
        assert_eq!(e.period, 1e-3);
        assert_eq!(e.substeps, 4);
        assert_eq!(e.controller.space, SpaceConfig::Joint);
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            ("alpha = 10.0", "alpha = -1.0", "controller.alpha"),
            ("alpha = 10.0", "alpha = 3000.0", "controller.alpha"),
            ("duration = 1.0", "duration = 0.0", "duration"),
            ("radius = 0.5", "radius = nan", "trajectory.radius"),
            ("center = [1.0, 0.5]", "center = [1.0]", "trajectory.center"),
            ("kind = \"oaca\"", "kind = \"lqr\"", "controller.kind"),
            ("alpha = 10.0", "alpha = 10.0\ngain = 3", "controller"),
            ("alpha = 10.0", "alpha = \"ten\"", "controller.alpha"),
            ("duration = 1.0", "duration = 1.0\nsubsteps = 0", "substeps"),
        ];
        for (from, to, field) in cases {
            let text = GOOD.replace(from, to);
            let e = parse(&text).unwrap_err();
            assert!(
                e.field.starts_with(field),
                "{to}: got field {:?} ({})",
                e.field,
                e.message
            );
        }
    }

    #[test]
    fn broken_toml_is_an_error_not_a_panic() {
        for text in [
            "",
            "name = ",
            "[controller",
            "name = \"x\"\nduration = 1.0\n",
            "\u{0}",
        ] {
            assert!(parse(text).is_err(), "{text:?}");
        }
    }
}
