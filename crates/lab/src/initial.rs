//! The state a run starts from: the joint posture a config gives, or the reference at
//! t = 0 less the initial error (through the two-link arm's inverse kinematics for a tool
//! path).

use crate::config::Experiment;
use crate::error::ConfigError;
use crate::robot::LoadedRobot;
use crate::setup::ELBOW;
use oaca_controller::Space;
use oaca_sim::Trajectory;

/// `q0, q̇0`: given, or from the reference at t = 0 and the initial error.
pub(crate) fn initial_state(
    exp: &Experiment,
    arm: &LoadedRobot,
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
