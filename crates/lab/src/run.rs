//! Builds the robot, plant, controller and reference of an [`Experiment`] and runs it.

use crate::config::{
    ConfigError, ControllerKind, Experiment, InterpolationConfig, LimitSource, SpaceConfig,
    TrajectoryConfig,
};
use crate::metrics::RunMetrics;
use nalgebra::Vector3;
use oaca_control::Oaca;
use oaca_dynamics::{Inertia, Model, UrdfRobot};
use oaca_robot::{Elbow, Robot, TwoLinkArm, TwoLinkParams};
use oaca_sim::trajectory::{Ellipse, Interpolation, TwoLinkJointPath, Waypoints};
use oaca_sim::{
    simulate, ComputedTorque, Controller, ErrorLaw, IndependentJoint, Limits, Plant, Posture,
    Record, SimError, SimOptions, Space, Trajectory,
};
use std::path::Path;
use std::time::Instant;

/// One finished run (it may have stopped early: see `failure`).
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub experiment: Experiment,
    pub record: Record,
    pub metrics: RunMetrics,
    pub failure: Option<SimError>,
    /// Wall time of the simulation alone (s).
    pub seconds: f64,
}

/// The elbow branch used for every inverse-kinematics call of the two-link arm.
pub const ELBOW: Elbow = Elbow::Down;

/// Damping of the task-space pseudo-inverse for a redundant arm, unless configured.
pub const REDUNDANT_DAMPING: f64 = 1e-3;

/// The robot an experiment names, before its copies for controller and plant are made.
enum Arm {
    TwoLink(TwoLinkParams),
    Urdf(Box<UrdfRobot>),
}

impl Arm {
    fn load(exp: &Experiment) -> Result<Self, ConfigError> {
        let r = &exp.robot;
        match &r.urdf {
            None => {
                let mut p = TwoLinkParams::default();
                if let Some(g) = &r.gravity {
                    p.g = -g[1];
                }
                Ok(Arm::TwoLink(p))
            }
            Some(path) => {
                let bad = |e: oaca_dynamics::ModelError| {
                    ConfigError::new("robot.urdf", format!("{}: {e}", path.display()))
                };
                let mut model = match r.urdf_text {
                    Some(text) => Model::from_urdf_str(text),
                    None => Model::from_urdf_file(path),
                }
                .map_err(bad)?;
                model
                    .set_gravity(
                        r.gravity
                            .as_ref()
                            .map_or(Vector3::new(0.0, 0.0, -9.81), |g| {
                                Vector3::new(g[0], g[1], g[2])
                            }),
                    )
                    .map_err(bad)?;
                let mut robot = UrdfRobot::new(model);
                if r.tool.is_some() || r.tool_offset.is_some() {
                    let link = r
                        .tool
                        .clone()
                        .unwrap_or_else(|| robot.tool_link().to_string());
                    let o = r.tool_offset.as_deref().unwrap_or(&[0.0; 3]);
                    robot
                        .set_tool(&link, Vector3::new(o[0], o[1], o[2]))
                        .map_err(|e| ConfigError::new("robot.tool", e.to_string()))?;
                }
                Ok(Arm::Urdf(Box::new(robot)))
            }
        }
    }

    fn model(&self) -> Box<dyn Robot> {
        match self {
            Arm::TwoLink(p) => Box::new(TwoLinkArm::new(*p)),
            Arm::Urdf(r) => r.clone(),
        }
    }

    /// The limits `[limits]` names, URDF values filled in.
    fn limits(&self, exp: &Experiment, dof: usize) -> Result<Limits, ConfigError> {
        let l = &exp.limits;
        let urdf: &[oaca_dynamics::Joint] = match self {
            Arm::TwoLink(_) => &[],
            Arm::Urdf(r) => r.model().joints(),
        };
        // Unset entries take the URDF's values; the two-link arm has none.
        let by_default = !urdf.is_empty();
        let mut out = Limits::none(dof);
        let from_urdf = |field: &str, pick: &dyn Fn(&oaca_dynamics::JointLimits) -> f64| {
            urdf.iter()
                .map(|j| {
                    let v = pick(&j.limits);
                    if v.is_finite() && v > 0.0 {
                        Ok(v)
                    } else {
                        Err(ConfigError::new(
                            field,
                            format!("joint {} has no usable <limit> in the URDF ({v}): give a list or \"none\"", j.name),
                        ))
                    }
                })
                .collect::<Result<Vec<f64>, _>>()
        };
        match &l.torque {
            Some(LimitSource::Values(v)) => out.torque.clone_from(v),
            Some(LimitSource::Urdf) => out.torque = from_urdf("limits.torque", &|l| l.effort)?,
            None if by_default => out.torque = from_urdf("limits.torque", &|l| l.effort)?,
            _ => {}
        }
        match &l.velocity {
            Some(LimitSource::Values(v)) => out.velocity.clone_from(v),
            Some(LimitSource::Urdf) => {
                out.velocity = from_urdf("limits.velocity", &|l| l.velocity)?
            }
            None if by_default => out.velocity = from_urdf("limits.velocity", &|l| l.velocity)?,
            _ => {}
        }
        let urdf_position =
            matches!(l.position, Some(LimitSource::Urdf)) || (l.position.is_none() && by_default);
        if let Some(LimitSource::Values(v)) = &l.position {
            for (i, [lo, hi]) in v.iter().enumerate() {
                (out.lower[i], out.upper[i]) = (*lo, *hi);
            }
        } else if urdf_position {
            for (i, j) in urdf.iter().enumerate() {
                // A continuous joint has none (infinite); an empty range counts as none.
                if j.limits.lower < j.limits.upper {
                    (out.lower[i], out.upper[i]) = (j.limits.lower, j.limits.upper);
                }
            }
        }
        Ok(out)
    }

    fn two_link(&self) -> Option<TwoLinkArm> {
        match self {
            Arm::TwoLink(p) => Some(TwoLinkArm::new(*p)),
            Arm::Urdf(_) => None,
        }
    }

    /// The simulated plant: the model with the mismatch the controller does not know.
    fn plant(&self, exp: &Experiment) -> Result<Box<dyn Robot>, ConfigError> {
        let pc = &exp.plant;
        match self {
            Arm::TwoLink(p) => {
                let mut p = *p;
                if let Some(s) = pc.mass_scale {
                    for v in [
                        &mut p.m_l1,
                        &mut p.m_l2,
                        &mut p.i_l1,
                        &mut p.i_l2,
                        &mut p.m_m1,
                        &mut p.m_m2,
                        &mut p.i_m1,
                        &mut p.i_m2,
                    ] {
                        *v *= s;
                    }
                }
                Ok(Box::new(TwoLinkArm::new(p.with_tip_payload(pc.payload))))
            }
            Arm::Urdf(r) => {
                let mut r = r.clone();
                let bad = |field: &'static str| {
                    move |e: oaca_dynamics::ModelError| ConfigError::new(field, e.to_string())
                };
                if let Some(s) = pc.mass_scale {
                    let links: Vec<String> =
                        r.model().links().iter().map(|l| l.name.clone()).collect();
                    for link in links {
                        r.model_mut()
                            .scale_link_mass(&link, s)
                            .map_err(bad("plant.mass_scale"))?;
                    }
                }
                if pc.payload > 0.0 {
                    let (link, offset) = (r.tool_link().to_string(), r.tool_offset());
                    r.model_mut()
                        .add_payload(&link, Inertia::point_mass(pc.payload, offset))
                        .map_err(bad("plant.payload"))?;
                }
                Ok(r)
            }
        }
    }
}

pub fn run(exp: &Experiment) -> Result<RunOutput, ConfigError> {
    exp.validate()?;
    let arm = Arm::load(exp)?;
    let model = arm.model();
    exp.check_sizes(model.dof(), model.task_dim())?;
    let space = match exp.controller.space {
        SpaceConfig::Joint => Space::Joint,
        SpaceConfig::Task => Space::Task,
    };
    let limits = arm.limits(exp, model.dof())?;
    let reference = reference(exp, &arm, model.as_ref(), space)?;
    let (q0, dq0) = initial_state(exp, &arm, space, reference.as_ref())?;
    check_start(&limits, &q0, &dq0, model.joint_names())?;
    let mut controller = controller(exp, arm.model(), space, reference.as_ref(), &q0, &limits)?;
    let mut plant = Plant::new(arm.plant(exp)?);
    if let Some(d) = &exp.plant.damping {
        plant.damping.copy_from_slice(d);
    }
    let opts = SimOptions {
        period: exp.period,
        substeps: exp.substeps,
        duration: exp.duration,
        limits: Some(limits),
    };
    let start = Instant::now();
    let (mut record, failure) = simulate(
        &mut plant,
        controller.as_mut(),
        reference.as_ref(),
        &q0,
        &dq0,
        &opts,
    )
    .map_err(|m| ConfigError::new("experiment", m))?;
    let seconds = start.elapsed().as_secs_f64();
    if let (Space::Task, Some(two_link)) = (space, arm.two_link()) {
        fill_joint_reference(&mut record, &two_link);
    }
    let metrics = RunMetrics::of(&record);
    Ok(RunOutput {
        experiment: exp.clone(),
        record,
        metrics,
        failure,
        seconds,
    })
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
    space: Space,
) -> Result<Box<dyn Trajectory>, ConfigError> {
    let (traj, traj_space): (Box<dyn Trajectory>, SpaceConfig) = match &exp.trajectory {
        TrajectoryConfig::Circle {
            center,
            radius,
            period,
            phase,
        } => {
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
                SpaceConfig::Task,
            )
        }
        TrajectoryConfig::Waypoints {
            space,
            interpolation,
            points,
            file,
        } => {
            let dim = match space {
                SpaceConfig::Joint => model.dof(),
                SpaceConfig::Task => model.task_dim(),
            };
            let rows = match (points, file) {
                (Some(p), _) => p.clone(),
                (None, Some(f)) => read_waypoints(f, dim)?,
                (None, None) => {
                    return Err(ConfigError::new(
                        "trajectory",
                        "waypoints need points or a file",
                    ))
                }
            };
            let interpolation = match interpolation {
                InterpolationConfig::Hold => Interpolation::Hold,
                InterpolationConfig::Linear => Interpolation::Linear,
                InterpolationConfig::Smooth => Interpolation::Smooth,
            };
            let times = rows.iter().map(|r| r[0]).collect();
            let values = rows.iter().flat_map(|r| r[1..].iter().copied()).collect();
            let w = Waypoints::new(times, values, dim, interpolation)
                .map_err(|m| ConfigError::new("trajectory.points", m))?;
            (Box::new(w), *space)
        }
    };
    match (space, traj_space, arm.two_link()) {
        (Space::Joint, SpaceConfig::Task, Some(two_link)) => {
            let path = TwoLinkJointPath::new(traj, two_link, ELBOW, exp.duration, exp.period.max(1e-3))
                .map_err(|m| ConfigError::new("trajectory", m))?;
            Ok(Box::new(path))
        }
        (Space::Joint, SpaceConfig::Task, None) => Err(ConfigError::new(
            "controller.space",
            "joint-space control of a tool path needs inverse kinematics, which only the two-link arm has: use space = \"task\" or a joint-space trajectory",
        )),
        _ => Ok(traj),
    }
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
    space: Space,
    reference: &dyn Trajectory,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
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

fn controller(
    exp: &Experiment,
    model: Box<dyn Robot>,
    space: Space,
    reference: &dyn Trajectory,
    q0: &[f64],
    limits: &Limits,
) -> Result<Box<dyn Controller>, ConfigError> {
    let c = &exp.controller;
    let name = c.kind.name();
    let (dof, task_dim) = (model.dof(), model.task_dim());
    let bad = |m: String| ConfigError::new("controller", m);
    match c.kind {
        ControllerKind::Oaca | ControllerKind::Pd => {
            let law = if c.kind == ControllerKind::Oaca {
                let bounds = Experiment::expand(
                    c.accel_bound.as_deref().unwrap_or(&[f64::INFINITY]),
                    reference.dim(),
                );
                let axes: Result<Vec<Oaca>, _> = bounds
                    .iter()
                    .map(|&b| {
                        Oaca::new(c.alpha, exp.period)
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
            let mut ct = ComputedTorque::new(name, model, space, law)
                .map_err(bad)?
                .with_period(exp.period);
            // OACA keeps the limits itself; PD, like an industrial drive, is only clipped.
            if c.kind == ControllerKind::Oaca && (limits.has_torque() || limits.has_motion()) {
                ct = ct
                    .with_limits(limits, c.margin)
                    .map_err(|m| ConfigError::new("limits.position", m))?;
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
                        q: q0.to_vec(),
                        kp: 0.25 * c.alpha * c.alpha,
                        kd: c.alpha,
                    };
                    ct = ct.with_posture(posture).map_err(bad)?;
                }
            }
            Ok(Box::new(ct))
        }
        ControllerKind::IjPd | ControllerKind::IjPid => {
            // Tuned at the reference posture at t = 0.
            let (mut q, mut v, mut a) = (vec![0.0; dof], vec![0.0; dof], vec![0.0; dof]);
            reference.sample(0.0, &mut q, &mut v, &mut a);
            let integral = c.kind == ControllerKind::IjPid;
            let ij = IndependentJoint::new(
                name,
                model,
                c.alpha,
                exp.period,
                integral,
                &q,
                &limits.torque,
            );
            if let Some((i, _)) = ij
                .gains()
                .iter()
                .enumerate()
                .find(|(_, g)| g.kp.is_nan() || g.kp <= 0.0)
            {
                return Err(bad(format!("joint {i} has no inertia at the start posture, so no gain can be tuned from alpha")));
            }
            Ok(Box::new(ij))
        }
    }
}

/// For a task-space run of the two-link arm, the joint reference by inverse kinematics.
fn fill_joint_reference(record: &mut Record, arm: &TwoLinkArm) {
    for k in 0..record.len() {
        let (x, y) = (record.x_ref[2 * k], record.x_ref[2 * k + 1]);
        let q = arm.inverse_kinematics(x, y, ELBOW).unwrap_or([f64::NAN; 2]);
        record.q_ref[2 * k..2 * k + 2].copy_from_slice(&q);
    }
}

/// Per joint, the largest gravity torque `|g(q)|` over the postures of a joint-space
/// waypoint reference (N·m): below it no controller holds the arm there.
pub fn posture_gravity(exp: &Experiment) -> Result<Vec<f64>, ConfigError> {
    let arm = Arm::load(exp)?;
    let mut model = arm.model();
    let n = model.dof();
    let TrajectoryConfig::Waypoints {
        points: Some(points),
        space: SpaceConfig::Joint,
        ..
    } = &exp.trajectory
    else {
        return Err(ConfigError::new(
            "trajectory",
            "needs inline joint-space waypoints",
        ));
    };
    let mut worst = vec![0.0_f64; n];
    let mut g = vec![0.0; n];
    for row in points {
        model.gravity(&row[1..], &mut g);
        for (w, gi) in worst.iter_mut().zip(&g) {
            *w = w.max(gi.abs());
        }
    }
    Ok(worst)
}
