//! The sampled-data loop: the controller runs every period `h`, its torque is held over
//! the period (zero-order hold), and the plant is integrated with RK4 substeps.

use crate::controller::{Controller, Input, Output, Space};
use crate::error::{SetupError, Stop};
use crate::limits::{Limits, Watch};
use crate::record::{Record, ToolOf};
use crate::trajectory::Trajectory;
use oaca_robot::Robot;

/// The joint state of the simulated robot.
#[derive(Clone, Debug, PartialEq)]
pub struct State {
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
}

/// The simulated robot: its dynamics, the damping the controller does not know, and the
/// timestep of its integrator, with the integrator's scratch space.
pub struct Plant<R: Robot> {
    robot: R,
    /// Viscous joint damping (N·m·s/rad), applied as `-d q̇` on top of the torque.
    damping: Vec<f64>,
    timestep: f64,
    k_q: [Vec<f64>; 4],
    k_dq: [Vec<f64>; 4],
    q_tmp: Vec<f64>,
    dq_tmp: Vec<f64>,
    tau_net: Vec<f64>,
}

impl<R: Robot> Plant<R> {
    /// A plant integrated by classical RK4 steps of `timestep` (s).
    pub fn new(robot: R, timestep: f64) -> Result<Self, SetupError> {
        if !(timestep.is_finite() && timestep > 0.0) {
            return Err(SetupError::Value {
                what: "the plant's timestep",
                sign: "positive",
                value: timestep,
            });
        }
        let n = robot.dof();
        let z = || vec![0.0; n];
        Ok(Self {
            robot,
            damping: z(),
            timestep,
            k_q: [z(), z(), z(), z()],
            k_dq: [z(), z(), z(), z()],
            q_tmp: z(),
            dq_tmp: z(),
            tau_net: z(),
        })
    }

    /// Viscous damping per joint (N·m·s/rad), finite and non-negative.
    pub fn with_damping(mut self, damping: &[f64]) -> Result<Self, SetupError> {
        let expected = self.damping.len();
        if damping.len() != expected {
            return Err(SetupError::Length {
                what: "the plant's damping",
                expected,
                got: damping.len(),
            });
        }
        if let Some(&value) = damping.iter().find(|d| !(d.is_finite() && **d >= 0.0)) {
            return Err(SetupError::Value {
                what: "the plant's damping",
                sign: "non-negative",
                value,
            });
        }
        self.damping.copy_from_slice(damping);
        Ok(self)
    }

    pub fn robot(&mut self) -> &mut R {
        &mut self.robot
    }

    pub fn timestep(&self) -> f64 {
        self.timestep
    }

    /// A fresh state for this plant, checked.
    pub fn state(&self, q: &[f64], dq: &[f64]) -> Result<State, SetupError> {
        let expected = self.damping.len();
        for (what, v) in [("the initial q", q), ("the initial q̇", dq)] {
            if v.len() != expected {
                return Err(SetupError::Length {
                    what,
                    expected,
                    got: v.len(),
                });
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(SetupError::NonFinite { what });
            }
        }
        Ok(State {
            q: q.to_vec(),
            dq: dq.to_vec(),
        })
    }

    fn derivative(&mut self, stage: usize, tau: &[f64]) {
        for i in 0..tau.len() {
            self.tau_net[i] = tau[i] - self.damping[i] * self.dq_tmp[i];
        }
        self.robot.forward_dynamics(
            &self.q_tmp,
            &self.dq_tmp,
            &self.tau_net,
            &mut self.k_dq[stage],
        );
        self.k_q[stage].copy_from_slice(&self.dq_tmp);
    }

    /// One classical RK4 step of the timestep with the torque `tau` held: the plant's
    /// transition, and nothing else. `state` and `tau` need one value per joint (a state
    /// from [`Plant::state`] has); otherwise nothing moves and the error says which.
    pub fn step(&mut self, state: &mut State, tau: &[f64]) -> Result<(), SetupError> {
        let n = self.damping.len();
        for (what, got) in [
            ("the state's q", state.q.len()),
            ("the state's q̇", state.dq.len()),
            ("the torque", tau.len()),
        ] {
            if got != n {
                return Err(SetupError::Length {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        let dt = self.timestep;
        let (q, dq) = (&mut state.q, &mut state.dq);
        for (stage, frac) in [(0, 0.0), (1, 0.5), (2, 0.5), (3, 1.0)] {
            for i in 0..n {
                let (kq, kdq) = if stage == 0 {
                    (0.0, 0.0)
                } else {
                    (self.k_q[stage - 1][i], self.k_dq[stage - 1][i])
                };
                self.q_tmp[i] = q[i] + frac * dt * kq;
                self.dq_tmp[i] = dq[i] + frac * dt * kdq;
            }
            self.derivative(stage, tau);
        }
        for i in 0..n {
            let [a, b, c, d] = [
                &self.k_q[0][i],
                &self.k_q[1][i],
                &self.k_q[2][i],
                &self.k_q[3][i],
            ];
            q[i] += dt / 6.0 * (a + 2.0 * b + 2.0 * c + d);
            let [a, b, c, d] = [
                &self.k_dq[0][i],
                &self.k_dq[1][i],
                &self.k_dq[2][i],
                &self.k_dq[3][i],
            ];
            dq[i] += dt / 6.0 * (a + 2.0 * b + 2.0 * c + d);
        }
        Ok(())
    }

    /// The integrator's error over one period `period` from `start` with `tau` held,
    /// estimated by step doubling: the state after `substeps` RK4 steps of
    /// `period / substeps` less the state after `2 substeps` steps of half that, largest
    /// over joints. RK4's error falls 16-fold when the step halves, so this is 15/16 of
    /// the error of the `substeps` integration. The plant's own timestep is kept.
    pub fn step_doubling(
        &mut self,
        start: &State,
        tau: &[f64],
        period: f64,
        substeps: usize,
    ) -> Result<PeriodError, SetupError> {
        let timestep = self.timestep;
        let mut ends = [start.clone(), start.clone()];
        let mut result = Ok(());
        for (end, steps) in ends.iter_mut().zip([substeps, 2 * substeps]) {
            self.timestep = period / steps as f64;
            for _ in 0..steps {
                result = result.and_then(|()| self.step(end, tau));
            }
        }
        self.timestep = timestep;
        result?;
        let [a, b] = &ends;
        let largest = |x: &[f64], y: &[f64]| {
            x.iter()
                .zip(y)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
        };
        Ok(PeriodError {
            q: largest(&a.q, &b.q),
            dq: largest(&a.dq, &b.dq),
        })
    }

    /// The RK4 steps in one control period `period`: a whole number up to
    /// [`MAX_SUBSTEPS`], or an error.
    pub fn substeps(&self, period: f64) -> Result<usize, SetupError> {
        let n = (period / self.timestep).round();
        if (1.0..=MAX_SUBSTEPS as f64).contains(&n)
            && (n * self.timestep - period).abs() <= 1e-9 * period
        {
            Ok(n as usize)
        } else {
            Err(SetupError::Timestep {
                timestep: self.timestep,
                period,
            })
        }
    }
}

/// Most RK4 steps per control period.
pub const MAX_SUBSTEPS: usize = 1000;

/// RK4 steps per control period unless a config says otherwise (`oaca_lab`'s `substeps`):
/// the fewest whose error per period, measured by step doubling ([`Plant::step_doubling`]),
/// stays within 1e-10 rad on motions within the robots' limits (docs/dynamics.md, "The
/// simulated plant"; `crates/lab/tests/substeps.rs`).
pub const DEFAULT_SUBSTEPS: usize = 1;

/// The integrator's error over one period ([`Plant::step_doubling`]): the largest over
/// joints, in position (rad or m) and in velocity (rad/s or m/s).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PeriodError {
    pub q: f64,
    pub dq: f64,
}

impl PeriodError {
    /// The larger of each.
    pub fn max(self, other: Self) -> Self {
        Self {
            q: self.q.max(other.q),
            dq: self.dq.max(other.dq),
        }
    }
}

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
    pub stop: Option<Stop>,
}

/// Most values one run may record (about 400 MB): a typo like `period = 1e-9` is refused
/// before anything runs.
pub const MAX_VALUES: f64 = 5e7;

/// The samples of a run of `duration` at `period` whose rows hold `width` values, checked
/// against [`MAX_VALUES`].
pub fn samples(duration: f64, period: f64, width: usize) -> Result<usize, SetupError> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(SetupError::Value {
            what: "the duration",
            sign: "non-negative",
            value: duration,
        });
    }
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
    if plant.robot.joint_names().len() != dof {
        return Err(SetupError::Length {
            what: "the plant's joint names",
            expected: dof,
            got: plant.robot.joint_names().len(),
        });
    }
    if controller.dof() != dof {
        return Err(SetupError::Length {
            what: "the controller's model",
            expected: dof,
            got: controller.dof(),
        });
    }
    // The record's columns follow the plant: the controller's axes must be its joints or
    // its tool's coordinates.
    let plant_axes = match space {
        Space::Joint => dof,
        Space::Task => task_dim,
    };
    if axes != plant_axes {
        return Err(SetupError::Length {
            what: "the controller's axes",
            expected: plant_axes,
            got: axes,
        });
    }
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
                stop: Some(Stop::Control { t, error }),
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
            let stop = Stop::Diverged {
                t: t + period,
                joint: record.joint_names[i].clone(),
                q: q[i],
                dq: dq[i],
            };
            return Ok(Run {
                record,
                stop: Some(stop),
            });
        }
    }
    record.violations = watch.done;
    Ok(Run { record, stop: None })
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
