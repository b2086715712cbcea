//! The description of one experiment, as read from TOML by `oaca run` and as built by
//! `oaca paper`. [`Experiment::validate`] checks every value that does not need the robot;
//! [`Setup`](crate::setup::Setup) converts a valid experiment into what runs, checking the
//! rest. Errors name the key.

use crate::error::check;
pub use crate::error::ConfigError;
pub use crate::parse::{parse_table, parse_toml};
use oaca_controller::value::{finite, non_negative, positive, positive_or_infinite};
use oaca_controller::{ControllerParams, Count, Kind, Space};
use oaca_sim::trajectory::Interpolation;
use oaca_sim::{DEFAULT_SUBSTEPS, MAX_SUBSTEPS};
use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer};
use std::path::{Path, PathBuf};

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
    /// The robot's torque, position and velocity limits, for the plant and the controller.
    #[serde(default)]
    pub limits: LimitsConfig,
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
    DEFAULT_SUBSTEPS
}

/// The robot, as the controller knows it.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// A built-in model: `two-link` (the paper's arm, the default without `urdf`).
    pub model: Option<RobotModel>,
    /// A URDF file (relative to the config file).
    pub urdf: Option<PathBuf>,
    /// The URDF's text, when the program carries it (`oaca paper` runs from anywhere):
    /// read instead of the file `urdf` names.
    #[serde(skip)]
    pub urdf_text: Option<&'static str>,
    /// URDF only: the link that carries the tool point (default: the last link).
    pub tool: Option<String>,
    /// URDF only: the tool point in that link's frame (m).
    pub tool_offset: Option<Vec<f64>>,
    /// Gravity vector (m/s²). Default (0, -9.81, 0) for the planar arm, (0, 0, -9.81)
    /// for URDF robots.
    pub gravity: Option<Vec<f64>>,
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
    /// A point mass at the tool point (kg) that the controller does not know about.
    #[serde(default)]
    pub payload: f64,
    /// Factor on every link and rotor mass and inertia of the plant.
    pub mass_scale: Option<f64>,
    /// Per-joint viscous damping (N·m·s/rad) the controller does not know about.
    pub damping: Option<Vec<f64>>,
}

/// Where a limit comes from: the URDF's `<limit>`, nowhere, or the values given.
#[derive(Clone, Debug, PartialEq)]
pub enum LimitSource<T> {
    Urdf,
    None,
    Values(T),
}

impl<'de, T: DeserializeOwned> Deserialize<'de> for LimitSource<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            toml::Value::String(s) if s == "urdf" => Ok(Self::Urdf),
            toml::Value::String(s) if s == "none" => Ok(Self::None),
            v @ toml::Value::Array(_) => v
                .try_into()
                .map(Self::Values)
                .map_err(|e: toml::de::Error| D::Error::custom(e.message())),
            _ => Err(D::Error::custom(
                "expected \"urdf\", \"none\" or a list of values",
            )),
        }
    }
}

/// `[limits]`: each entry defaults to `"urdf"` for a URDF robot and `"none"` for the
/// two-link arm (the paper's arm has no limits).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LimitsConfig {
    /// N·m (or N) per joint, `|τ| ≤ τ_max`.
    pub torque: Option<LimitSource<Vec<f64>>>,
    /// `[[lower, upper], ...]` per joint.
    pub position: Option<LimitSource<Vec<[f64; 2]>>>,
    /// rad/s (or m/s) per joint, `|q̇| ≤ v_max`.
    pub velocity: Option<LimitSource<Vec<f64>>>,
}

impl LimitsConfig {
    /// The lists have one value per joint of a robot of `dof` joints.
    pub fn check_sizes(&self, dof: usize) -> Result<(), ConfigError> {
        fn len<T>(source: &Option<LimitSource<Vec<T>>>) -> Option<usize> {
            match source {
                Some(LimitSource::Values(v)) => Some(v.len()),
                _ => None,
            }
        }
        for (name, got) in [
            ("limits.torque", len(&self.torque)),
            ("limits.position", len(&self.position)),
            ("limits.velocity", len(&self.velocity)),
        ] {
            match got {
                Some(n) if n != dof => {
                    return Err(ConfigError::length(name, Count::PerJoint(dof), n))
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// Checks the values; `urdf` tells whether the robot has a URDF to take them from.
    pub fn validate(&self, urdf: bool) -> Result<(), ConfigError> {
        let l = self;
        for (name, is_urdf) in [
            ("limits.torque", matches!(l.torque, Some(LimitSource::Urdf))),
            (
                "limits.position",
                matches!(l.position, Some(LimitSource::Urdf)),
            ),
            (
                "limits.velocity",
                matches!(l.velocity, Some(LimitSource::Urdf)),
            ),
        ] {
            if is_urdf && !urdf {
                return Err(ConfigError::new(
                    name,
                    "\"urdf\" needs a URDF robot: give a list or \"none\"",
                ));
            }
        }
        if let Some(LimitSource::Values(v)) = &l.torque {
            for (i, &t) in v.iter().enumerate() {
                check(&format!("limits.torque[{i}]"), positive, t)?;
            }
        }
        if let Some(LimitSource::Values(v)) = &l.velocity {
            for (i, &t) in v.iter().enumerate() {
                check(&format!("limits.velocity[{i}]"), positive_or_infinite, t)?;
            }
        }
        if let Some(LimitSource::Values(v)) = &l.position {
            for (i, &[lo, hi]) in v.iter().enumerate() {
                if lo.is_nan() || hi.is_nan() || lo >= hi {
                    return Err(ConfigError::new(
                        format!("limits.position[{i}]"),
                        format!("needs lower < upper, got [{lo}, {hi}]"),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    pub kind: Kind,
    /// The space the errors live in.
    #[serde(default)]
    pub space: Space,
    /// The critically damped gain α (1/s).
    pub alpha: f64,
    /// Bound on |ë| per axis (OACA only), one value for all axes or one per axis.
    pub accel_bound: Option<Vec<f64>>,
    /// OACA's noise floor (axis units): within it, and with `|ė| ≤ α` times it, the
    /// axis counts as arrived and PD applies.
    #[serde(default = "default_tolerance")]
    pub position_tolerance: f64,
    /// OACA only: the share of the braking bound held back for model error and for the
    /// torque limits' change along a stop (0 to 0.5; docs/guarantee.md §11).
    #[serde(default)]
    pub margin: f64,
    /// OACA only: the bound on an acceleration error (rad/s² in joint space) that stops are
    /// planned for, one value for all axes or one per axis; they end in a band around the
    /// target (docs/guarantee.md §12). Default 0.
    pub disturbance: Option<PerAxis>,
    /// Joint-space OACA only: plan each joint's stop for the arm's floor too, the drift of
    /// its acceleration within a period (docs/guarantee.md §10.1). Default false.
    #[serde(default)]
    pub plan_floor: bool,
    /// Task space: damping λ of the pseudo-inverse `Jᵀ(J Jᵀ + λ² I)⁻¹` (default 0 for a
    /// square Jacobian, 1e-3 for a redundant arm).
    pub damping: Option<f64>,
}

impl ControllerConfig {
    /// The controller's parameters for control period `period`: the keys as they are,
    /// checked by the controller's own rules ([`ControllerParams::validate`]).
    pub fn params(&self, period: f64) -> ControllerParams {
        ControllerParams {
            accel_bound: self.accel_bound.clone(),
            disturbance: self.disturbance.as_ref().map(|d| d.0.clone()),
            ..ControllerParams::new(self.kind, self.alpha, period)
                .space(self.space)
                .position_tolerance(self.position_tolerance)
                .margin(self.margin)
                .plan_floor(self.plan_floor)
                .damping(self.damping)
        }
    }

    /// Checks the values for control period `period`.
    pub fn validate(&self, period: f64) -> Result<(), ConfigError> {
        Ok(self.params(period).validate()?)
    }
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
        space: Space,
        #[serde(default = "default_interpolation")]
        interpolation: Interpolation,
        points: Option<Vec<Vec<f64>>>,
        file: Option<PathBuf>,
        /// Every point's offset from the first point, times this: the jumps' size.
        #[serde(default = "one")]
        scale: f64,
    },
    /// The points of `waypoints` with `interpolation = "hold"` (inline or from a file) as
    /// targets, the reference shaped by Ruckig ([`oaca_sim::trajectory::Shaped`]): before
    /// the first time the first point holds; from each later point's time the reference
    /// follows Ruckig's time-optimal, jerk-limited motion from its own position, velocity
    /// and acceleration there to that point at rest, every axis time-synchronised. The
    /// limits are per axis, or one value for all. Metrics measure against the raw targets.
    Ruckig {
        #[serde(default)]
        space: Space,
        points: Option<Vec<Vec<f64>>>,
        file: Option<PathBuf>,
        /// As for `waypoints`.
        #[serde(default = "one")]
        scale: f64,
        max_velocity: PerAxis,
        max_acceleration: PerAxis,
        max_jerk: PerAxis,
    },
}

fn one() -> f64 {
    1.0
}

fn default_interpolation() -> Interpolation {
    Interpolation::Smooth
}

impl TrajectoryConfig {
    pub fn space(&self) -> Space {
        match self {
            TrajectoryConfig::Circle { .. } => Space::Task,
            TrajectoryConfig::Waypoints { space, .. } | TrajectoryConfig::Ruckig { space, .. } => {
                *space
            }
        }
    }

    /// The CSV file the points come from, if they do.
    pub fn file(&self) -> Option<&PathBuf> {
        match self {
            TrajectoryConfig::Waypoints { file, .. } | TrajectoryConfig::Ruckig { file, .. } => {
                file.as_ref()
            }
            TrajectoryConfig::Circle { .. } => None,
        }
    }

    fn file_mut(&mut self) -> Option<&mut PathBuf> {
        match self {
            TrajectoryConfig::Waypoints { file, .. } | TrajectoryConfig::Ruckig { file, .. } => {
                file.as_mut()
            }
            TrajectoryConfig::Circle { .. } => None,
        }
    }
}

/// Values per axis, given as a list (`[1.0, 2.0]`) or as one number for every axis
/// (`2.0`, read as `[2.0]`); [`Experiment::expand`] widens one value to every axis.
#[derive(Clone, Debug, PartialEq)]
pub struct PerAxis(pub Vec<f64>);

impl<'de> Deserialize<'de> for PerAxis {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match toml::Value::deserialize(d)? {
            toml::Value::Float(v) => Ok(Self(vec![v])),
            toml::Value::Integer(v) => Ok(Self(vec![v as f64])),
            v @ toml::Value::Array(_) => v
                .try_into()
                .map(Self)
                .map_err(|e: toml::de::Error| D::Error::custom(e.message())),
            _ => Err(D::Error::custom("expected a number or a list of numbers")),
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
    /// Instead of an error: the joint posture at t = 0 (needed for task-space control of
    /// a URDF robot, which has no analytic inverse kinematics).
    pub q: Option<Vec<f64>>,
    /// With `q`: the joint rates at t = 0 (default zero).
    pub dq: Option<Vec<f64>>,
}

fn zero() -> Vec<f64> {
    vec![0.0]
}

impl Default for InitialConfig {
    fn default() -> Self {
        Self {
            error: zero(),
            error_rate: zero(),
            q: None,
            dq: None,
        }
    }
}

impl Experiment {
    /// Parses TOML; relative trajectory and URDF files are resolved against `base`. The
    /// values are checked when the experiment becomes a [`Setup`](crate::setup::Setup).
    pub fn from_toml(text: &str, base: &Path) -> Result<Self, ConfigError> {
        parse_toml::<Experiment>(text)?.resolved(base)
    }

    /// As [`from_toml`](Self::from_toml), from a parsed TOML table (a sweep's run: the
    /// base config with the swept keys set).
    pub fn from_table(table: toml::Table, base: &Path) -> Result<Self, ConfigError> {
        parse_table::<Experiment>(table)?.resolved(base)
    }

    /// The keys that hold file paths, resolved against the config's directory.
    pub const PATH_KEYS: [&'static str; 2] = ["robot.urdf", "trajectory.file"];

    fn resolved(mut self, base: &Path) -> Result<Self, ConfigError> {
        for f in [self.robot.urdf.as_mut(), self.trajectory.file_mut()]
            .into_iter()
            .flatten()
        {
            if f.is_relative() {
                *f = base.join(&*f);
            }
        }
        if let Some(dir) = &self.output {
            if dir.as_os_str().is_empty() {
                return Err(ConfigError::new("output", "must be a directory path"));
            }
        }
        Ok(self)
    }

    /// Checks every value that does not depend on the robot; the first problem found is
    /// returned with its field. The conversion into a [`Setup`](crate::setup::Setup) does
    /// it first, then checks the rest against the robot.
    pub fn validate(&self) -> Result<(), ConfigError> {
        check_file_name("name", &self.name)?;
        check("duration", positive, self.duration)?;
        if !(1..=MAX_SUBSTEPS).contains(&self.substeps) {
            return Err(ConfigError::new(
                "substeps",
                format!(
                    "must be between 1 and {MAX_SUBSTEPS}, got {}",
                    self.substeps
                ),
            ));
        }
        self.validate_robot()?;
        check("plant.payload", non_negative, self.plant.payload)?;
        if let Some(s) = self.plant.mass_scale {
            check("plant.mass_scale", positive, s)?;
        }
        self.limits.validate(self.robot.urdf.is_some())?;
        for (i, &v) in self.plant.damping.iter().flatten().enumerate() {
            check(&format!("plant.damping[{i}]"), non_negative, v)?;
        }
        self.controller.validate(self.period)?;
        if self.controller.space == Space::Task && self.trajectory.space() == Space::Joint {
            return Err(ConfigError::new(
                "trajectory.space",
                "a task-space controller needs a task-space trajectory",
            ));
        }
        let i = &self.initial;
        if i.dq.is_some() && i.q.is_none() {
            return Err(ConfigError::new("initial.dq", "needs initial.q"));
        }
        if i.q.is_some() && (i.error != zero() || i.error_rate != zero()) {
            return Err(ConfigError::new(
                "initial.q",
                "give either the joint posture or an initial error, not both",
            ));
        }
        let lists = [
            ("initial.error", Some(&i.error)),
            ("initial.error_rate", Some(&i.error_rate)),
            ("initial.q", i.q.as_ref()),
            ("initial.dq", i.dq.as_ref()),
        ];
        for (name, v) in lists {
            for (k, &x) in v.into_iter().flatten().enumerate() {
                check(&format!("{name}[{k}]"), finite, x)?;
            }
        }
        Ok(())
    }

    fn validate_robot(&self) -> Result<(), ConfigError> {
        let r = &self.robot;
        if r.model.is_some() && r.urdf.is_some() {
            return Err(ConfigError::new(
                "robot",
                "give either model or urdf, not both",
            ));
        }
        if r.urdf.is_none() && (r.tool.is_some() || r.tool_offset.is_some()) {
            return Err(ConfigError::new(
                "robot.tool",
                "applies to URDF robots only",
            ));
        }
        if let Some(o) = &r.tool_offset {
            fixed_length("robot.tool_offset", o, 3)?;
        }
        if let Some(g) = &r.gravity {
            fixed_length("robot.gravity", g, 3)?;
        }
        Ok(())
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

/// A name that names a directory: not empty, `.` or `..`, at most 255 bytes (as file
/// systems allow), without slashes or control characters.
pub fn check_file_name(field: &str, name: &str) -> Result<(), ConfigError> {
    let n = name.trim();
    if n.is_empty()
        || name.len() > 255
        || n == "."
        || n == ".."
        || name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
    {
        return Err(ConfigError::new(
            field,
            "must be a file name: not empty, `.` or `..`, at most 255 bytes, without slashes or control characters",
        ));
    }
    Ok(())
}

fn fixed_length(field: &str, values: &[f64], n: usize) -> Result<(), ConfigError> {
    if values.len() != n {
        return Err(ConfigError::new(
            field,
            format!("needs {n} values, got {}", values.len()),
        ));
    }
    for (i, &v) in values.iter().enumerate() {
        check(&format!("{field}[{i}]"), finite, v)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = oaca_testkit::SMALL_EXPERIMENT;

    /// Parses and checks, as `oaca run` does.
    fn parse(text: &str) -> Result<Experiment, ConfigError> {
        let exp = Experiment::from_toml(text, Path::new("."))?;
        crate::setup::Setup::try_from(&exp)?;
        Ok(exp)
    }

    #[test]
    fn defaults_fill_in() {
        let e = parse(GOOD).unwrap();
        assert_eq!(e.period, 1e-3);
        assert_eq!(e.substeps, DEFAULT_SUBSTEPS);
        assert_eq!(e.controller.space, Space::Joint);
    }

    /// Every bad value is refused, by the parser or the conversion, naming its field.
    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            ("alpha = 20.0", "alpha = 0.0", "controller.alpha"),
            ("alpha = 20.0", "alpha = -3.0", "controller.alpha"),
            ("alpha = 20.0", "alpha = 5000.0", "controller.alpha"),
            // OACA's guarantee holds up to α h = 1 (h = 1 ms here).
            ("alpha = 20.0", "alpha = 1000.5", "controller.alpha"),
            ("alpha = 20.0", "alpha = \"ten\"", "controller.alpha"),
            ("alpha = 20.0", "alpha = 20.0\ngain = 3", "controller"),
            ("duration = 0.5", "duration = -1.0", "duration"),
            ("duration = 0.5", "duration = 0.0", "duration"),
            ("duration = 0.5", "duration = 0.5\nperiod = 0.0", "period"),
            ("duration = 0.5", "duration = 1e9\nperiod = 1e-3", "period"),
            ("duration = 0.5", "duration = 0.5\nsubsteps = 0", "substeps"),
            ("radius = 0.5", "radius = 0.0", "trajectory.radius"),
            ("radius = 0.5", "radius = nan", "trajectory.radius"),
            ("radius = 0.5", "radius = 5.0", "trajectory"),
            ("period = 10.0", "period = inf", "trajectory.period"),
            ("center = [1.0, 0.5]", "center = [1.0]", "trajectory.center"),
            (
                "center = [1.0, 0.5]",
                "center = [1.0, 0.5, 2.0]",
                "trajectory.center",
            ),
            ("kind = \"circle\"", "kind = \"spiral\"", "trajectory"),
            ("kind = \"oaca\"", "kind = \"lqr\"", "controller.kind"),
            (
                "kind = \"oaca\"",
                "kind = \"ij-pid\"\nspace = \"task\"",
                "controller.space",
            ),
            (
                "alpha = 20.0",
                "alpha = 20.0\naccel_bound = [0.0]",
                "controller.accel_bound",
            ),
            (
                "alpha = 20.0",
                "alpha = 20.0\naccel_bound = [1.0, 2.0, 3.0]",
                "controller.accel_bound",
            ),
            (
                "alpha = 20.0",
                "alpha = 20.0\nposition_tolerance = -1.0",
                "controller.position_tolerance",
            ),
            (
                "alpha = 20.0",
                "alpha = 20.0\nmargin = 0.7",
                "controller.margin",
            ),
            ("error = [0.2]", "error = [0.2, 0.1, 0.0]", "initial.error"),
            (
                "error_rate = [-8.0]",
                "error_rate = [nan]",
                "initial.error_rate",
            ),
            ("name = \"small\"", "name = \"\"", "name"),
            ("name = \"small\"", "name = \"..\"", "name"),
            ("name = \"small\"", "name = \"a\\u0000\"", "name"),
            // serde names a missing or unknown key; the line the error points at may be a
            // comment or another key.
            ("name = \"small\"\n", "", "name"),
            ("[controller]", "[controler]", "controler"),
            (
                "kind = \"oaca\"\nalpha = 20.0",
                "kind = \"ij-pd\"\nalpha = 1e-300",
                "controller.alpha",
            ),
            (
                "duration = 0.5",
                "duration = 4e-323\nperiod = 4e-323\nsubsteps = 3",
                "period",
            ),
            (
                "duration = 0.5",
                "duration = 1e-323\nperiod = 1e-323\nsubsteps = 4",
                "period",
            ),
            ("name = \"small\"", "name = \"small\"\ncolour = 3", "colour"),
            (
                "[controller]",
                "[limits]\ntorque = \"urdf\"\n[controller]",
                "limits.torque",
            ),
            (
                "[controller]",
                "[limits]\ntorque = [1, -2]\n[controller]",
                "limits.torque[1]",
            ),
            (
                "[controller]",
                "[limits]\ntorque = 3\n[controller]",
                "limits.torque",
            ),
            (
                "[controller]",
                "[limits]\ntorque = [1, 2, 3]\n[controller]",
                "limits.torque",
            ),
            (
                "[controller]",
                "[limits]\nposition = [[1, 0]]\n[controller]",
                "limits.position[0]",
            ),
            (
                "[controller]",
                "[limits]\nspeed = [1]\n[controller]",
                "limits",
            ),
            (
                "[initial]",
                "[plant]\ntorque_limit = [1.0]\n[initial]",
                "plant.torque_limit",
            ),
            (
                "[initial]",
                "[plant]\npayload = -2.0\n[initial]",
                "plant.payload",
            ),
            (
                "[initial]",
                "[plant]\nmass_scale = 0.0\n[initial]",
                "plant.mass_scale",
            ),
            (
                "[initial]",
                "[plant]\ndamping = [1.0]\n[initial]",
                "plant.damping",
            ),
            (
                "[initial]",
                "[robot]\ngravity = [1.0, 0.0, 0.0]\n[initial]",
                "robot.gravity",
            ),
        ];
        for (from, to, field) in cases {
            let text = GOOD.replace(from, to);
            assert_ne!(text, GOOD, "{from} is not in the config");
            let e = parse(&text).unwrap_err();
            assert!(
                e.path.to_string().starts_with(field),
                "{to}: got field {} ({})",
                e.path,
                e.kind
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
