//! An [`Experiment`] converted, once, into what runs: the robot loaded, every list checked
//! against it, the limits resolved, and the reference, start, controller and plant built.
//! The runner receives only values that are already valid.

use crate::config::{
    finite, positive, ConfigError, ControllerConfig, ControllerKind, Experiment, LimitSource,
    LimitsConfig, PerAxis, TrajectoryConfig,
};
use crate::robot::{Arm, Arms};
use oaca_control::Oaca;
use oaca_robot::{Elbow, Robot, TwoLinkArm};
use oaca_sim::trajectory::{
    Ellipse, MotionLimits, Shaped, TrajectoryError, TwoLinkJointPath, Waypoints,
};
use oaca_sim::{
    ComputedTorque, Controller, ErrorLaw, IndependentJoint, Limits, Plant, Posture, Record,
    SimOptions, Space, State, Trajectory,
};
use std::path::Path;

/// The elbow branch used for every inverse-kinematics call of the two-link arm.
pub const ELBOW: Elbow = Elbow::Down;

/// Damping of the task-space pseudo-inverse for a redundant arm, unless configured.
pub const REDUNDANT_DAMPING: f64 = 1e-3;

/// One experiment, ready to run.
pub struct Setup {
    pub experiment: Experiment,
    pub controller: Box<dyn Controller>,
    pub plant: Plant<Box<dyn Robot>>,
    pub reference: Box<dyn Trajectory>,
    pub start: State,
    pub options: SimOptions,
    /// The two-link arm's inverse kinematics, for the joint reference of a task-space run.
    pub two_link: Option<TwoLinkArm>,
}

impl TryFrom<&Experiment> for Setup {
    type Error = ConfigError;

    /// Checks the experiment and builds it; the first problem is returned with its field.
    fn try_from(exp: &Experiment) -> Result<Self, ConfigError> {
        Self::with_arms(exp, &Arms::default())
    }
}

impl Setup {
    /// As [`TryFrom`], taking the robot from `arms` when it is there.
    pub fn with_arms(exp: &Experiment, arms: &Arms) -> Result<Self, ConfigError> {
        exp.validate()?;
        let arm = arms.load(&exp.robot)?;
        let model = arm.model();
        check_sizes(exp, model.dof(), model.task_dim())?;
        let space = exp.controller.space;
        let limits = arm.limits(&exp.limits)?;
        let reference = reference(exp, &arm, model.as_ref(), &limits)?;
        let (q0, dq0) = initial_state(exp, &arm, reference.as_ref())?;
        check_start(&limits, &q0, &dq0, model.joint_names())?;
        // The independent-joint baselines are tuned at the reference posture at t = 0.
        let mut tuning = vec![0.0; model.dof()];
        if space == Space::Joint {
            let (mut v, mut a) = (tuning.clone(), tuning.clone());
            reference.sample(0.0, &mut tuning, &mut v, &mut a);
        }
        let controller = controller(
            &exp.controller,
            exp.period,
            model,
            reference.dim(),
            Postures {
                tuning: &tuning,
                start: &q0,
            },
            &limits,
        )?;
        // The plant's timestep is the period over the substeps: both name `period`, which
        // is what a too-small value is.
        let timestep = |e: oaca_sim::SetupError| ConfigError::new("period", e.to_string());
        let mut plant = Plant::new(arm.plant(&exp.plant)?, exp.period / exp.substeps as f64)
            .map_err(timestep)?;
        plant.substeps(exp.period).map_err(timestep)?;
        if let Some(d) = &exp.plant.damping {
            plant = plant
                .with_damping(d)
                .map_err(|e| ConfigError::new("plant.damping", e.to_string()))?;
        }
        let start = plant
            .state(&q0, &dq0)
            .map_err(|e| ConfigError::new("initial", e.to_string()))?;
        Ok(Setup {
            experiment: exp.clone(),
            controller,
            plant,
            reference,
            start,
            options: SimOptions {
                duration: exp.duration,
                limits: Some(limits),
            },
            two_link: (space == Space::Task).then(|| arm.two_link()).flatten(),
        })
    }
}

/// The length of every per-joint and per-axis list, and the size of the record.
fn check_sizes(exp: &Experiment, dof: usize, task_dim: usize) -> Result<(), ConfigError> {
    let dim = |space: Space| match space {
        Space::Joint => dof,
        Space::Task => task_dim,
    };
    let axes = dim(exp.controller.space);
    oaca_sim::samples(exp.duration, exp.period, Record::width(dof, task_dim, axes))
        .map_err(|e| ConfigError::new("period", e.to_string()))?;
    if let Some(v) = &exp.plant.damping {
        per_axis("plant.damping", v, dof, false)?;
    }
    check_limit_sizes(&exp.limits, dof)?;
    check_accel_bound(&exp.controller, axes)?;
    per_axis("initial.error", &exp.initial.error, axes, true)?;
    per_axis("initial.error_rate", &exp.initial.error_rate, axes, true)?;
    if let Some(q) = &exp.initial.q {
        per_axis("initial.q", q, dof, false)?;
    }
    if let Some(dq) = &exp.initial.dq {
        per_axis("initial.dq", dq, dof, false)?;
    }
    Ok(())
}

/// The acceleration bound has one value per axis, or one for all.
fn check_accel_bound(c: &ControllerConfig, axes: usize) -> Result<(), ConfigError> {
    match &c.accel_bound {
        Some(b) => per_axis("controller.accel_bound", b, axes, true),
        None => Ok(()),
    }
}

/// The limits' lists have one value per joint.
fn check_limit_sizes(l: &LimitsConfig, dof: usize) -> Result<(), ConfigError> {
    for (name, len) in [
        ("limits.torque", list_len(&l.torque)),
        ("limits.position", list_len(&l.position)),
        ("limits.velocity", list_len(&l.velocity)),
    ] {
        if let Some(n) = len {
            if n != dof {
                return Err(ConfigError::new(
                    name,
                    format!("needs {dof} values, one per joint, got {n}"),
                ));
            }
        }
    }
    Ok(())
}

/// The limits `l` names for `arm`, checked as a config's are and URDF values filled in.
pub fn limits(arm: &Arm, l: &LimitsConfig) -> Result<Limits, ConfigError> {
    l.validate(matches!(arm, Arm::Urdf(_)))?;
    check_limit_sizes(l, arm.model().dof())?;
    arm.limits(l)
}

fn list_len<T>(source: &Option<LimitSource<Vec<T>>>) -> Option<usize> {
    match source {
        Some(LimitSource::Values(v)) => Some(v.len()),
        _ => None,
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

/// A run must start within its limits, or none of them means anything.
fn check_start(
    limits: &Limits,
    q0: &[f64],
    dq0: &[f64],
    names: &[String],
) -> Result<(), ConfigError> {
    for i in 0..q0.len() {
        if !(limits.lower[i]..=limits.upper[i]).contains(&q0[i]) {
            return Err(ConfigError::new(
                "initial",
                format!(
                    "joint {} starts at {}, outside its position limits [{}, {}] (limits.position)",
                    names[i], q0[i], limits.lower[i], limits.upper[i]
                ),
            ));
        }
        if dq0[i].abs() > limits.velocity[i] {
            return Err(ConfigError::new(
                "initial",
                format!(
                    "joint {} starts at {} /s, beyond its velocity limit {} (limits.velocity); a reference that starts moving starts the arm at its rate",
                    names[i], dq0[i], limits.velocity[i]
                ),
            ));
        }
    }
    Ok(())
}

/// The reference in the controller's space.
fn reference(
    exp: &Experiment,
    arm: &Arm,
    model: &dyn Robot,
    joint_limits: &Limits,
) -> Result<Box<dyn Trajectory>, ConfigError> {
    let space = exp.controller.space;
    let (traj, traj_space): (Box<dyn Trajectory>, Space) = match &exp.trajectory {
        TrajectoryConfig::Circle {
            center,
            radius,
            period,
            phase,
        } => {
            let task_dim = model.task_dim();
            if center.len() != task_dim {
                return Err(ConfigError::new(
                    "trajectory.center",
                    format!(
                        "needs {task_dim} values for this robot's tool (x, y[, z]), got {}",
                        center.len()
                    ),
                ));
            }
            for (i, &v) in center.iter().enumerate() {
                finite(&format!("trajectory.center[{i}]"), v)?;
            }
            positive("trajectory.radius", *radius)?;
            positive("trajectory.period", *period)?;
            finite("trajectory.phase", *phase)?;
            let mut u = vec![0.0; center.len()];
            let mut v = vec![0.0; center.len()];
            u[0] = *radius;
            v[1] = *radius;
            (
                Box::new(Ellipse {
                    center: center.clone(),
                    u,
                    v,
                    period: *period,
                    phase: *phase,
                }),
                Space::Task,
            )
        }
        TrajectoryConfig::Waypoints {
            space,
            interpolation,
            points,
            file,
            scale,
        } => {
            let dim = space_dim(*space, model);
            let (times, values) = waypoint_rows(points.as_deref(), file.as_deref(), dim, *scale)?;
            let w = Waypoints::new(times, values, dim, *interpolation)
                .map_err(|e| trajectory_error(file.as_deref(), e))?;
            (Box::new(w), *space)
        }
        TrajectoryConfig::Ruckig {
            space,
            points,
            file,
            scale,
            max_velocity,
            max_acceleration,
            max_jerk,
        } => {
            let dim = space_dim(*space, model);
            let (times, values) = waypoint_rows(points.as_deref(), file.as_deref(), dim, *scale)?;
            let per_axis = |name: &str, v: &PerAxis| {
                per_axis(&format!("trajectory.{name}"), &v.0, dim, true)
                    .map(|()| Experiment::expand(&v.0, dim))
            };
            let limits = MotionLimits {
                velocity: per_axis("max_velocity", max_velocity)?,
                acceleration: per_axis("max_acceleration", max_acceleration)?,
                jerk: per_axis("max_jerk", max_jerk)?,
            };
            if *space == Space::Joint {
                // The run clamps a joint reference to the position limits: a shaped one
                // clamped would break the shaper's own limits, so its targets stay inside.
                for (k, row) in values.chunks(dim).enumerate() {
                    for (j, &v) in row.iter().enumerate() {
                        let (lo, hi) = (joint_limits.lower[j], joint_limits.upper[j]);
                        if !(lo..=hi).contains(&v) {
                            let field = match file {
                                Some(_) => "trajectory.file".to_string(),
                                None => format!("trajectory.points[{k}]"),
                            };
                            return Err(ConfigError::new(field, format!(
                                "point {} has joint {} at {v}, beyond its position limits [{lo}, {hi}]: a shaped reference must stay inside them",
                                k + 1,
                                model.joint_names()[j]
                            )));
                        }
                    }
                }
            }
            let shaped = Shaped::new(times, values, dim, limits)
                .map_err(|e| trajectory_error(file.as_deref(), e))?;
            (Box::new(shaped), *space)
        }
    };
    match (space, traj_space, arm.two_link()) {
        (Space::Joint, Space::Task, Some(two_link)) => {
            let path = TwoLinkJointPath::new(traj, two_link, ELBOW, exp.duration, exp.period.max(1e-3))
                .map_err(|e| ConfigError::new("trajectory", e.to_string()))?;
            Ok(Box::new(path))
        }
        (Space::Joint, Space::Task, None) => Err(ConfigError::new(
            "controller.space",
            "joint-space control of a tool path needs inverse kinematics, which only the two-link arm has: use space = \"task\" or a joint-space trajectory",
        )),
        _ => Ok(traj),
    }
}

/// The axes of a reference in `space`.
fn space_dim(space: Space, model: &dyn Robot) -> usize {
    match space {
        Space::Joint => model.dof(),
        Space::Task => model.task_dim(),
    }
}

/// The times and the points (row after row) of a waypoint list: inline `points` rows of
/// `[t, dim values]` or a CSV `file`, exactly one of them; each point's offset from the
/// first `scale`d.
fn waypoint_rows(
    points: Option<&[Vec<f64>]>,
    file: Option<&Path>,
    dim: usize,
    scale: f64,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    finite("trajectory.scale", scale)?;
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
fn trajectory_error(file: Option<&Path>, e: TrajectoryError) -> ConfigError {
    match e {
        TrajectoryError::Limit { what, axis, value } => {
            return ConfigError::new(
                format!("trajectory.{what}[{axis}]"),
                format!("must be finite and positive, got {value}"),
            )
        }
        TrajectoryError::LimitLength { what, .. } => {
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

/// `q0, q̇0`: given, or from the reference at t = 0 and the initial error.
fn initial_state(
    exp: &Experiment,
    arm: &Arm,
    reference: &dyn Trajectory,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    let space = exp.controller.space;
    if let Some(q) = &exp.initial.q {
        let dq = exp.initial.dq.clone().unwrap_or(vec![0.0; q.len()]);
        return Ok((q.clone(), dq));
    }
    let n = reference.dim();
    let (mut pos, mut vel, mut acc) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.sample(0.0, &mut pos, &mut vel, &mut acc);
    let e0 = Experiment::expand(&exp.initial.error, n);
    let de0 = Experiment::expand(&exp.initial.error_rate, n);
    let start: Vec<f64> = (0..n).map(|i| pos[i] - e0[i]).collect();
    let rate: Vec<f64> = (0..n).map(|i| vel[i] - de0[i]).collect();
    match (space, arm.two_link()) {
        (Space::Joint, _) => Ok((start, rate)),
        (Space::Task, Some(two_link)) => {
            let q = two_link
                .inverse_kinematics(start[0], start[1], ELBOW)
                .ok_or_else(|| {
                    ConfigError::new(
                        "initial.error",
                        format!(
                            "the initial tip position ({}, {}) is out of reach",
                            start[0], start[1]
                        ),
                    )
                })?;
            let j_inv = two_link.jacobian(&q).try_inverse().ok_or_else(|| {
                ConfigError::new("initial.error", "the initial posture is singular")
            })?;
            let dq = j_inv * nalgebra::Vector2::new(rate[0], rate[1]);
            Ok((q.to_vec(), dq.as_slice().to_vec()))
        }
        (Space::Task, None) => Err(ConfigError::new(
            "initial.q",
            "task-space control of a URDF robot needs the initial joint posture q",
        )),
    }
}

/// The joint postures a controller is built around.
#[derive(Clone, Copy, Debug)]
pub struct Postures<'a> {
    /// Where the independent-joint baselines take their nominal inertia.
    pub tuning: &'a [f64],
    /// Where a redundant arm's task-space null space pulls towards.
    pub start: &'a [f64],
}

/// The controller `c` names for `model`, with `axes` axes in its space, control period
/// `period` and `limits`. The values are checked already ([`ControllerConfig::validate`]).
pub fn controller(
    c: &ControllerConfig,
    period: f64,
    model: Box<dyn Robot>,
    axes: usize,
    postures: Postures,
    limits: &Limits,
) -> Result<Box<dyn Controller>, ConfigError> {
    let space = c.space;
    let name = c.kind.name();
    let (dof, task_dim) = (model.dof(), model.task_dim());
    let bad = |e: oaca_sim::SetupError| {
        let field = match e {
            oaca_sim::SetupError::Value { what: "alpha", .. }
            | oaca_sim::SetupError::Gain { .. } => "controller.alpha",
            _ => "controller",
        };
        ConfigError::new(field, e.to_string())
    };
    match c.kind {
        ControllerKind::Oaca | ControllerKind::Pd => {
            let law = if c.kind == ControllerKind::Oaca {
                let bounds =
                    Experiment::expand(c.accel_bound.as_deref().unwrap_or(&[f64::INFINITY]), axes);
                let axes: Result<Vec<Oaca>, _> = bounds
                    .iter()
                    .map(|&b| {
                        Oaca::new(c.alpha, period)
                            .and_then(|o| o.with_accel_bound(b))
                            .and_then(|o| o.with_position_tolerance(c.position_tolerance))
                            .and_then(|o| o.with_margin(c.margin))
                    })
                    .collect();
                ErrorLaw::oaca(
                    axes.map_err(|e| ConfigError::new(format!("controller.{}", e.name), e.reason))?,
                )
            } else {
                ErrorLaw::Pd { alpha: c.alpha }
            };
            let mut ct = ComputedTorque::new(name, model, space, law, period).map_err(bad)?;
            // OACA keeps the limits itself; PD, like an industrial drive, is only clipped.
            if c.kind == ControllerKind::Oaca && (limits.has_torque() || limits.has_motion()) {
                ct = ct
                    .with_limits(limits, c.margin)
                    .map_err(|e| ConfigError::new("limits.position", e.to_string()))?;
            }
            if space == Space::Task {
                let redundant = dof > task_dim;
                ct = ct.with_damping(c.damping.unwrap_or(if redundant {
                    REDUNDANT_DAMPING
                } else {
                    0.0
                }));
                if redundant {
                    // Critically damped pull towards the start posture, in the null space.
                    let posture = Posture {
                        q: postures.start.to_vec(),
                        kp: 0.25 * c.alpha * c.alpha,
                        kd: c.alpha,
                    };
                    ct = ct.with_posture(posture).map_err(bad)?;
                }
            }
            Ok(Box::new(ct))
        }
        ControllerKind::IjPd | ControllerKind::IjPid => {
            let integral = c.kind == ControllerKind::IjPid;
            let ij = IndependentJoint::new(
                name,
                model,
                c.alpha,
                period,
                integral,
                postures.tuning,
                &limits.torque,
            )
            .map_err(bad)?;
            Ok(Box::new(ij))
        }
    }
}

/// A controller alone, for a loop the caller runs (an external simulator or a robot): the
/// `period`, `[controller]` and `[limits]` of a config, checked as a config's are.
#[derive(Clone, Debug, serde::Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    pub period: f64,
    pub controller: ControllerConfig,
    /// Unset entries take the URDF's values, as in a config.
    #[serde(default)]
    pub limits: LimitsConfig,
}

impl ControllerSpec {
    /// Parses the table of a config's keys; an error names the key.
    pub fn from_table(table: toml::Table) -> Result<Self, ConfigError> {
        crate::config::parse_table(table)
    }

    /// The controller for `arm`, built around `posture`: the joint posture the
    /// independent-joint baselines are tuned at and a redundant arm's task-space null space
    /// pulls towards. Those two need one; the others ignore it.
    pub fn build(
        &self,
        arm: &Arm,
        posture: Option<&[f64]>,
    ) -> Result<Box<dyn Controller>, ConfigError> {
        positive("period", self.period)?;
        let c = &self.controller;
        c.validate(self.period)?;
        let limits = limits(arm, &self.limits)?;
        let model = arm.model();
        let (dof, axes) = (model.dof(), space_dim(c.space, model.as_ref()));
        check_accel_bound(c, axes)?;
        let needs_posture = !c.kind.is_model_based() || (c.space == Space::Task && dof > axes);
        let posture = match posture {
            Some(q) => {
                per_axis("posture", q, dof, false)?;
                for (i, &v) in q.iter().enumerate() {
                    finite(&format!("posture[{i}]"), v)?;
                }
                q.to_vec()
            }
            None if needs_posture => {
                return Err(ConfigError::new(
                    "posture",
                    format!(
                        "{} needs the joint posture it is built around ({dof} values)",
                        if c.kind.is_model_based() {
                            "task-space control of a redundant arm"
                        } else {
                            "an independent-joint controller"
                        }
                    ),
                ))
            }
            None => vec![0.0; dof],
        };
        let postures = Postures {
            tuning: &posture,
            start: &posture,
        };
        controller(c, self.period, model, axes, postures, &limits)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::Summary;
    use oaca_control::Law;
    use oaca_sim::{Input, Output};

    /// A step of both joints of the two-link arm, held from t = 0.
    fn step(kind: &str, extra: &str) -> Experiment {
        let text = format!(
            r#"
name = "step"
duration = 0.3
period = 2e-3
substeps = 5
[controller]
kind = "{kind}"
alpha = 20.0
[trajectory]
kind = "waypoints"
interpolation = "hold"
points = [[0.0, 0.4, 0.9]]
[initial]
error = [0.1, -0.05]
{extra}
"#
        );
        Experiment::from_toml(&text, Path::new(".")).unwrap()
    }

    #[test]
    fn the_conversion_gives_the_period_once_to_controller_and_plant() {
        let setup = Setup::try_from(&step("oaca", "")).unwrap();
        assert_eq!(setup.controller.period(), 2e-3);
        assert_eq!(setup.plant.timestep(), 2e-3 / 5.0);
        assert_eq!(setup.plant.substeps(2e-3), Ok(5));
        assert_eq!(setup.start.q, vec![0.4 - 0.1, 0.9 + 0.05]);
        assert!(setup.two_link.is_none(), "a joint-space run needs no IK");
    }

    #[test]
    fn the_runner_records_every_sample_and_the_law_each_controller_ran() {
        for (kind, law) in [
            ("oaca", None),
            ("ij-pd", Some(Law::Pd)),
            ("ij-pid", Some(Law::Pid)),
        ] {
            let out = Setup::try_from(&step(kind, "")).unwrap().run().unwrap();
            assert!(out.stop.is_none(), "{kind}: {:?}", out.stop);
            assert_eq!(
                out.record.len(),
                151,
                "{kind}: round(0.3 / 2e-3) + 1 samples"
            );
            assert_eq!(out.record.t[150], 150.0 * 2e-3);
            if let Some(law) = law {
                assert!(out.record.laws.iter().all(|&l| l == law), "{kind}");
                assert_eq!(out.metrics.share(law), 1.0, "{kind}");
            }
            let summary = Summary::of(&out);
            assert_eq!(summary.law_share.len(), Law::ALL.len());
            assert_eq!(summary.samples, 151);
            assert_eq!(summary.verdict, "within limits");
        }
    }

    #[test]
    fn a_start_outside_the_limits_is_refused_before_anything_runs() {
        let exp = step("oaca", "[limits]\nposition = [[0.35, 1.0], [0.0, 1.0]]");
        let e = Setup::try_from(&exp).err().expect("q1 starts at 0.3");
        assert_eq!(e.field, "initial");
        assert!(e.message.contains("outside its position limits"), "{e}");
    }

    #[test]
    fn a_diverging_run_keeps_its_samples_and_says_why() {
        // α h = 1.6 is a stable sampled PD on the model, but on a plant five times lighter
        // the same torque is five times the acceleration, and the loop diverges.
        let mut exp = step("pd", "[plant]\nmass_scale = 0.2");
        exp.controller.alpha = 800.0;
        exp.duration = 5.0;
        let out = run_or_stop(&exp);
        let stop = out.stop.as_ref().expect("the run diverges");
        assert!(matches!(stop, oaca_sim::Stop::Diverged { .. }), "{stop}");
        assert!(out.record.len() > 1 && out.record.len() < 2501);
        assert!(Summary::of(&out).stopped.unwrap().contains("diverged"));
    }

    #[test]
    fn a_controller_spec_builds_the_controller_a_config_runs() {
        let spec = |text: &str| ControllerSpec::from_table(toml::from_str(text).unwrap());
        let exp = step("oaca", "");
        let arm = Arm::load(&exp.robot).unwrap();
        let mut alone = spec("period = 2e-3\n[controller]\nkind = \"oaca\"\nalpha = 20.0")
            .unwrap()
            .build(&arm, None)
            .unwrap();
        let mut within = Setup::try_from(&exp).unwrap().controller;
        let input = Input {
            q: &[0.3, 0.95],
            dq: &[1.5, -0.2],
            ref_pos: &[0.4, 0.9],
            ref_vel: &[0.0; 2],
            ref_acc: &[0.0; 2],
        };
        let (mut a, mut b) = (
            Output::for_controller(alone.as_ref()),
            Output::for_controller(within.as_ref()),
        );
        alone.update(&input, &mut a).unwrap();
        within.update(&input, &mut b).unwrap();
        assert_eq!(a, b);
        assert!(a.laws.contains(&Law::Cea), "{a:?}");

        // Its checks are a config's, and name the key.
        let error = |text: &str, posture: Option<&[f64]>| {
            spec(text)
                .and_then(|s| s.build(&arm, posture))
                .err()
                .unwrap()
        };
        let base = "period = 2e-3\n[controller]\nalpha = 20.0\n";
        let e = error(&format!("{base}kind = \"oaca\"\ngain = 1.0"), None);
        assert_eq!(e.field, "controller.gain");
        let e = error(
            &format!("{base}kind = \"oaca\"\n[limits]\ntorque = \"urdf\""),
            None,
        );
        assert_eq!(e.field, "limits.torque");
        let e = error(&format!("{base}kind = \"ij-pd\""), None);
        assert_eq!(e.field, "posture");
        let e = error(&format!("{base}kind = \"ij-pd\""), Some(&[0.0, f64::NAN]));
        assert_eq!(e.field, "posture[1]");
    }

    fn run_or_stop(exp: &Experiment) -> crate::run::RunOutput {
        Setup::try_from(exp).unwrap().run().unwrap()
    }
}
