//! The reference a config names, in the controller's space: the article's circle,
//! waypoints, or Ruckig-shaped targets, and for the two-link arm a tool path followed in
//! joint space through its inverse kinematics.

use crate::config::{Experiment, PerAxis, TrajectoryConfig};
use crate::error::{check, ConfigError};
use crate::robot::LoadedRobot;
use crate::setup::{per_axis, ELBOW};
use crate::waypoints::{trajectory_error, waypoint_rows};
use oaca_controller::value::{finite, positive};
use oaca_controller::{Limits, Space};
use oaca_robot::Robot;
use oaca_sim::trajectory::{Ellipse, MotionLimits, Shaped, TwoLinkJointPath, Waypoints};
use oaca_sim::Trajectory;

/// The reference in the controller's space.
pub(crate) fn reference(
    exp: &Experiment,
    arm: &LoadedRobot,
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
                check(&format!("trajectory.center[{i}]"), finite, v)?;
            }
            check("trajectory.radius", positive, *radius)?;
            check("trajectory.period", positive, *period)?;
            check("trajectory.phase", finite, *phase)?;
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
pub(crate) fn space_dim(space: Space, model: &dyn Robot) -> usize {
    match space {
        Space::Joint => model.dof(),
        Space::Task => model.task_dim(),
    }
}
