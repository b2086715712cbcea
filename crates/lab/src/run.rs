//! Builds the robot, plant, controller and reference of an [`Experiment`] and runs it.

use crate::config::{
    ConfigError, ControllerKind, Experiment, InterpolationConfig, SpaceConfig, TrajectoryConfig,
};
use crate::metrics::RunMetrics;
use nalgebra::{Matrix2, Vector2};
use oaca_control::Oaca;
use oaca_robot::{Elbow, TwoLinkArm, TwoLinkParams};
use oaca_sim::trajectory::{Ellipse, Interpolation, TwoLinkJointPath, Waypoints};
use oaca_sim::{
    simulate, ComputedTorque, Controller, ErrorLaw, IndependentJoint, Plant, Record, SimError,
    SimOptions, Space, Trajectory,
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

pub fn run(exp: &Experiment) -> Result<RunOutput, ConfigError> {
    exp.validate()?;
    let mut params = TwoLinkParams::default();
    if let Some(g) = exp.robot.gravity {
        params.g = g;
    }
    let model = TwoLinkArm::new(params);
    let plant_arm = TwoLinkArm::new(plant_params(params, exp));
    let space = match exp.controller.space {
        SpaceConfig::Joint => Space::Joint,
        SpaceConfig::Task => Space::Task,
    };
    let reference = reference(exp, &model, space)?;
    let (q0, dq0) = initial_state(exp, &model, space, reference.as_ref())?;
    let mut controller = controller(exp, model.clone(), space, reference.as_ref())?;
    let mut plant = Plant::new(plant_arm);
    if let Some(d) = &exp.plant.damping {
        plant.damping.copy_from_slice(d);
    }
    let opts = SimOptions {
        period: exp.period,
        substeps: exp.substeps,
        duration: exp.duration,
        torque_limit: exp.plant.torque_limit.clone(),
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
    if space == Space::Task {
        fill_joint_reference(&mut record, &model);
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

fn plant_params(mut p: TwoLinkParams, exp: &Experiment) -> TwoLinkParams {
    if let Some(s) = exp.plant.mass_scale {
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
    p.with_tip_payload(exp.plant.payload)
}

/// The reference in the controller's space.
fn reference(
    exp: &Experiment,
    arm: &TwoLinkArm,
    space: Space,
) -> Result<Box<dyn Trajectory>, ConfigError> {
    let (traj, traj_space): (Box<dyn Trajectory>, SpaceConfig) = match &exp.trajectory {
        TrajectoryConfig::Circle {
            center,
            radius,
            period,
            phase,
        } => {
            let ellipse = Ellipse {
                center: center.clone(),
                u: vec![*radius, 0.0],
                v: vec![0.0, *radius],
                period: *period,
                phase: *phase,
            };
            (Box::new(ellipse), SpaceConfig::Task)
        }
        TrajectoryConfig::Waypoints {
            space,
            interpolation,
            points,
            file,
        } => {
            let rows = match (points, file) {
                (Some(p), _) => p.clone(),
                (None, Some(f)) => read_waypoints(f)?,
                (None, None) => unreachable!("validated"),
            };
            let interpolation = match interpolation {
                InterpolationConfig::Hold => Interpolation::Hold,
                InterpolationConfig::Linear => Interpolation::Linear,
                InterpolationConfig::Smooth => Interpolation::Smooth,
            };
            let times = rows.iter().map(|r| r[0]).collect();
            let values = rows.iter().flat_map(|r| r[1..].iter().copied()).collect();
            let w = Waypoints::new(times, values, 2, interpolation)
                .map_err(|m| ConfigError::new("trajectory.points", m))?;
            (Box::new(w), *space)
        }
    };
    match (space, traj_space) {
        (Space::Joint, SpaceConfig::Task) => {
            let path =
                TwoLinkJointPath::new(traj, arm.clone(), ELBOW, exp.duration, exp.period.max(1e-3))
                    .map_err(|m| ConfigError::new("trajectory", m))?;
            Ok(Box::new(path))
        }
        _ => Ok(traj),
    }
}

/// Reads `t, v1, v2` rows after a header line.
fn read_waypoints(path: &Path) -> Result<Vec<Vec<f64>>, ConfigError> {
    let field = "trajectory.file";
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| ConfigError::new(field, format!("cannot read {}: {e}", path.display())))?;
    let mut rows = Vec::new();
    for (i, record) in reader.records().enumerate() {
        let record =
            record.map_err(|e| ConfigError::new(field, format!("{}: {e}", path.display())))?;
        let row: Result<Vec<f64>, _> = record.iter().map(str::parse::<f64>).collect();
        let row = row.map_err(|e| {
            ConfigError::new(field, format!("{} line {}: {e}", path.display(), i + 2))
        })?;
        if row.len() != 3 {
            return Err(ConfigError::new(
                field,
                format!(
                    "{} line {}: needs t and 2 values, got {} columns",
                    path.display(),
                    i + 2,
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

/// `q0, q̇0` from the reference at t = 0 and the initial error in the controller's space.
fn initial_state(
    exp: &Experiment,
    arm: &TwoLinkArm,
    space: Space,
    reference: &dyn Trajectory,
) -> Result<(Vec<f64>, Vec<f64>), ConfigError> {
    let (mut pos, mut vel, mut acc) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    reference.sample(0.0, &mut pos, &mut vel, &mut acc);
    let e0 = Experiment::expand(&exp.initial.error, 2);
    let de0 = Experiment::expand(&exp.initial.error_rate, 2);
    let start: Vec<f64> = (0..2).map(|i| pos[i] - e0[i]).collect();
    let rate: Vec<f64> = (0..2).map(|i| vel[i] - de0[i]).collect();
    match space {
        Space::Joint => Ok((start, rate)),
        Space::Task => {
            let q = arm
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
            let j: Matrix2<f64> = arm.jacobian(&q);
            let dq = j.try_inverse().ok_or_else(|| {
                ConfigError::new("initial.error", "the initial posture is singular")
            })? * Vector2::new(rate[0], rate[1]);
            Ok((q.to_vec(), dq.as_slice().to_vec()))
        }
    }
}

fn controller(
    exp: &Experiment,
    model: TwoLinkArm,
    space: Space,
    reference: &dyn Trajectory,
) -> Result<Box<dyn Controller>, ConfigError> {
    let c = &exp.controller;
    let name = c.kind.name();
    let bad = |m: String| ConfigError::new("controller", m);
    match c.kind {
        ControllerKind::Oaca | ControllerKind::Pd => {
            let law = if c.kind == ControllerKind::Oaca {
                let bounds =
                    Experiment::expand(c.accel_bound.as_deref().unwrap_or(&[f64::INFINITY]), 2);
                let axes: Result<Vec<Oaca>, _> = bounds
                    .iter()
                    .map(|&b| {
                        Oaca::new(c.alpha, exp.period)
                            .and_then(|o| o.with_accel_bound(b))
                            .and_then(|o| o.with_position_tolerance(c.position_tolerance))
                    })
                    .collect();
                ErrorLaw::oaca(
                    axes.map_err(|e| ConfigError::new(format!("controller.{}", e.name), e.reason))?,
                )
            } else {
                ErrorLaw::Pd { alpha: c.alpha }
            };
            let ct = ComputedTorque::new(name, model, space, law)
                .map_err(bad)?
                .with_period(exp.period);
            Ok(Box::new(ct))
        }
        ControllerKind::IjPd | ControllerKind::IjPid => {
            // Tuned at the reference posture at t = 0.
            let (mut q, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
            reference.sample(0.0, &mut q, &mut v, &mut a);
            let limit = exp
                .plant
                .torque_limit
                .clone()
                .unwrap_or(vec![f64::INFINITY; 2]);
            let integral = c.kind == ControllerKind::IjPid;
            Ok(Box::new(IndependentJoint::new(
                name, model, c.alpha, exp.period, integral, &q, &limit,
            )))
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
