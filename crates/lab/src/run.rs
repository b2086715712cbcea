//! Runs a [`Setup`] and measures it.

use crate::config::{Experiment, TrajectoryConfig};
use crate::error::ConfigError;
use crate::metrics::RunMetrics;
use crate::robot::LoadedRobot;
use crate::setup::{Setup, ELBOW};
use oaca_controller::Space;
use oaca_robot::TwoLinkArm;
use oaca_sim::{simulate, Halt, PeriodError, Record, State};
use std::time::Instant;

/// One finished run (it may have stopped early: see `halt`).
#[derive(Clone, Debug)]
pub struct RunOutput {
    pub experiment: Experiment,
    pub record: Record,
    pub metrics: RunMetrics,
    pub halt: Option<Halt>,
    /// Wall time of the simulation alone (s).
    pub seconds: f64,
}

/// Checks and builds `exp`, then runs it.
pub fn run(exp: &Experiment) -> Result<RunOutput, ConfigError> {
    Setup::try_from(exp)?.run()
}

impl Setup {
    /// Simulates the experiment and measures the record.
    pub fn run(mut self) -> Result<RunOutput, ConfigError> {
        let start = Instant::now();
        let run = simulate(
            &mut self.plant,
            self.controller.as_mut(),
            self.reference.as_ref(),
            &self.start,
            &self.options,
        )
        .map_err(|e| ConfigError::new("experiment", e.to_string()))?;
        let seconds = start.elapsed().as_secs_f64();
        let mut record = run.record;
        if let Some(two_link) = &self.two_link {
            fill_joint_reference(&mut record, two_link);
        }
        let metrics = RunMetrics::of(&record);
        Ok(RunOutput {
            experiment: self.experiment,
            record,
            metrics,
            halt: run.halt,
            seconds,
        })
    }
}

/// The plant's integration error per period over a run of `exp`, by step doubling
/// ([`oaca_sim::Plant::step_doubling`]): from the state at the start of every period and
/// the torque held over it, the period integrated with `s` RK4 steps against `2 s`. The
/// largest over the run, for each `s` of `substeps`. The run itself uses `exp.substeps`;
/// one that stops early is an error.
pub fn integration_error(
    exp: &Experiment,
    substeps: &[usize],
) -> Result<Vec<PeriodError>, ConfigError> {
    let out = run(exp)?;
    if let Some(halt) = &out.halt {
        return Err(ConfigError::new(
            "experiment",
            format!("the run stopped early: {halt}"),
        ));
    }
    let mut plant = Setup::try_from(exp)?.plant;
    let (r, n) = (&out.record, out.record.dof);
    let bad = |e: oaca_sim::SetupError| ConfigError::new("substeps", e.to_string());
    let mut worst = vec![PeriodError::default(); substeps.len()];
    let mut start = State {
        q: vec![0.0; n],
        dq: vec![0.0; n],
    };
    for k in 0..r.len().saturating_sub(1) {
        start.q.copy_from_slice(&r.q[k * n..(k + 1) * n]);
        start.dq.copy_from_slice(&r.dq[k * n..(k + 1) * n]);
        let tau = &r.tau[k * n..(k + 1) * n];
        for (w, &s) in worst.iter_mut().zip(substeps) {
            *w = w.max(plant.step_doubling(&start, tau, r.period, s).map_err(bad)?);
        }
    }
    Ok(worst)
}

/// For a task-space run of the two-link arm, the joint reference (and the target of a
/// shaped one) by inverse kinematics.
fn fill_joint_reference(record: &mut Record, arm: &TwoLinkArm) {
    let fill = |q_of: &mut [f64], x_of: &[f64]| {
        for k in 0..x_of.len() / 2 {
            let (x, y) = (x_of[2 * k], x_of[2 * k + 1]);
            let q = arm.inverse_kinematics(x, y, ELBOW).unwrap_or([f64::NAN; 2]);
            q_of[2 * k..2 * k + 2].copy_from_slice(&q);
        }
    };
    fill(&mut record.q_ref, &record.x_ref);
    if let Some(target) = &mut record.target {
        fill(&mut target.q, &target.x);
    }
}

/// Per joint, the largest gravity torque `|g(q)|` over the postures of a joint-space
/// waypoint reference (N·m): below it no controller holds the arm there.
pub fn posture_gravity(exp: &Experiment) -> Result<Vec<f64>, ConfigError> {
    let arm = LoadedRobot::load(&exp.robot)?;
    let mut model = arm.model();
    let n = model.dof();
    let TrajectoryConfig::Waypoints {
        points: Some(points),
        space: Space::Joint,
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
