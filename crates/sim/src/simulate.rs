//! The sampled-data loop: the controller runs every period `h`, its torque is held over
//! the period (zero-order hold), and the plant is integrated with RK4 substeps.

use crate::error::{Halt, SetupError};
use crate::plant::{Plant, State};
use crate::record::{Record, ToolOf};
use crate::trajectory::Trajectory;
use crate::watch::Watch;
use oaca_controller::value::non_negative;
use oaca_controller::{Controller, Input, LengthError, Limits, Output, Space};
use oaca_robot::Robot;

/// What a run records beside the plant's transition.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Simulated time (s); the run has `round(duration / h) + 1` samples at the
    /// controller's period `h`.
    pub duration: f64,
    /// The robot's limits: the plant clips the torque to them, records every position or
    /// velocity violation, and a joint-space reference is clamped to the position limits.
    pub limits: Option<Limits>,
}

/// A finished run: every sample, and why it stopped early if it did.
#[derive(Clone, Debug)]
pub struct Run {
    pub record: Record,
    pub halt: Option<Halt>,
}

/// Most values one run may record (about 400 MB): a typo like `period = 1e-9` is refused
/// before anything runs.
pub const MAX_VALUES: f64 = 5e7;

/// The samples of a run of `duration` at `period` whose rows hold `width` values, checked
/// against [`MAX_VALUES`].
pub fn samples(duration: f64, period: f64, width: usize) -> Result<usize, SetupError> {
    non_negative(duration).map_err(|error| SetupError::Value {
        what: "the duration",
        error,
    })?;
    let samples = (duration / period).round() + 1.0;
    if samples * width as f64 > MAX_VALUES {
        return Err(SetupError::TooManySamples {
            samples,
            width,
            max: MAX_VALUES,
        });
    }
    Ok(samples as usize)
}

/// Beyond this the state is taken as diverged, before it overflows.
const DIVERGED: f64 = 1e8;

/// Runs `controller` on `plant` from `start` against `reference` (in the controller's
/// space), sampling every controller period and holding each torque over it.
pub fn simulate<R: Robot, C: Controller + ?Sized>(
    plant: &mut Plant<R>,
    controller: &mut C,
    reference: &dyn Trajectory,
    start: &State,
    opts: &SimOptions,
) -> Result<Run, SetupError> {
    let (dof, task_dim) = (plant.robot.dof(), plant.robot.task_dim());
    let space = controller.space();
    let axes = controller.axes();
    let period = controller.period();
    let names = plant.robot.joint_names().len();
    LengthError::check("the plant's joint names", names, dof)?;
    LengthError::check("the controller's model", controller.dof(), dof)?;
    // The record's columns follow the plant: the controller's axes must be its joints or
    // its tool's coordinates.
    let plant_axes = match space {
        Space::Joint => dof,
        Space::Task => task_dim,
    };
    LengthError::check("the controller's axes", axes, plant_axes)?;
    if reference.dim() != axes {
        return Err(SetupError::ReferenceAxes {
            reference: reference.dim(),
            controller: controller.name().to_string(),
            space: space.name(),
            axes,
        });
    }
    let mut state = plant.state(&start.q, &start.dq)?;
    if let Some(limits) = &opts.limits {
        limits.check(dof)?;
    }
    let substeps = plant.substeps(period)?;
    // A shaped reference's target is recorded beside it.
    let mut target = vec![0.0; axes];
    let shaped = reference.target(0.0, &mut target);
    let width = Record::width(dof, task_dim, axes)
        + if shaped {
            Record::target_width(dof, task_dim)
        } else {
            0
        };
    let samples = samples(opts.duration, period, width)?;
    let mut record = Record::with_capacity(
        plant.robot.joint_names().to_vec(),
        task_dim,
        space,
        period,
        samples,
        shaped,
        opts.limits.clone().unwrap_or_else(|| Limits::none(dof)),
    );
    // The plant's limits, if any: the loop clamps, clips and watches only with them.
    let limits = &opts.limits;
    let mut watch = Watch::new(dof);
    record.discontinuities = reference.discontinuities().to_vec();

    let (mut pos, mut vel, mut acc) = (vec![0.0; axes], vec![0.0; axes], vec![0.0; axes]);
    let (mut pos_mid, mut vel_mid) = (vec![0.0; axes], vec![0.0; axes]);
    let (mut x, mut x_ref) = (vec![0.0; task_dim], ToolOf::new(dof, task_dim));
    let mut x_target = ToolOf::new(dof, task_dim);
    let mut out = Output::for_controller(controller);
    let dt = plant.timestep;

    for k in 0..samples {
        let t = k as f64 * period;
        reference.sample(t, &mut pos, &mut vel, &mut acc);
        // The feedforward held over the period is the reference's at mid-period.
        reference.sample(t + 0.5 * period, &mut pos_mid, &mut vel_mid, &mut acc);
        if let (Some(limits), Space::Joint) = (limits, space) {
            clamp_reference(limits, &mut pos, &mut vel, &mut acc, &pos_mid, &mut record);
        }
        record.sample(plant.robot(), t, &state, &pos, &mut x, &mut x_ref);
        if shaped {
            reference.target(t, &mut target);
            if let (Some(limits), Space::Joint) = (limits, space) {
                for (v, (lower, upper)) in target
                    .iter_mut()
                    .zip(limits.lower.iter().zip(&limits.upper))
                {
                    *v = v.clamp(*lower, *upper);
                }
            }
            record.sample_target(plant.robot(), &target, &mut x_target);
        }
        let input = Input {
            q: &state.q,
            dq: &state.dq,
            ref_pos: &pos,
            ref_vel: &vel,
            ref_acc: &acc,
        };
        // A controller of the caller's may resize its output: the plant needs one torque
        // per joint and the record one law per axis.
        if let Err(error) = controller
            .update(&input, &mut out)
            .and_then(|()| out.check(dof, axes))
        {
            record.truncate_to(k);
            record.violations = watch.done;
            return Ok(Run {
                record,
                halt: Some(Halt::Control { t, error }),
            });
        }
        record.tau_cmd.extend_from_slice(&out.tau);
        if let Some(limits) = limits {
            for (tau, l) in out.tau.iter_mut().zip(&limits.torque) {
                *tau = tau.clamp(-l, *l);
            }
        }
        record.tau.extend_from_slice(&out.tau);
        record.laws.extend_from_slice(&out.laws);
        if k + 1 == samples {
            break;
        }
        for s in 0..substeps {
            // The state comes from `Plant::state` and the torque was checked: no error here.
            plant.step(&mut state, &out.tau)?;
            if let Some(limits) = limits {
                watch.observe(t + (s + 1) as f64 * dt, &state.q, &state.dq, limits);
            }
        }

        let (q, dq) = (&state.q, &state.dq);
        if let Some(i) = (0..dof).find(|&i| !(q[i].abs() < DIVERGED && dq[i].abs() < DIVERGED)) {
            record.violations = watch.done;
            let halt = Halt::Diverged {
                t: t + period,
                joint: record.joint_names[i].clone(),
                q: q[i],
                dq: dq[i],
            };
            return Ok(Run {
                record,
                halt: Some(halt),
            });
        }
    }
    record.violations = watch.done;
    Ok(Run { record, halt: None })
}

/// Clamps a joint-space reference to the position limits, at rest where it is clamped, and
/// notes how far beyond them it went. `pos_mid` is the mid-period sample `acc` came from.
fn clamp_reference(
    limits: &Limits,
    pos: &mut [f64],
    vel: &mut [f64],
    acc: &mut [f64],
    pos_mid: &[f64],
    record: &mut Record,
) {
    for i in 0..pos.len() {
        let (lower, upper) = (limits.lower[i], limits.upper[i]);
        let beyond = (lower - pos[i]).max(pos[i] - upper);
        if beyond > 0.0 {
            pos[i] = pos[i].clamp(lower, upper);
            vel[i] = 0.0;
            record.reference_beyond[i] = record.reference_beyond[i].max(beyond);
        }
        if beyond > 0.0 || !(lower..=upper).contains(&pos_mid[i]) {
            acc[i] = 0.0;
        }
    }
}
