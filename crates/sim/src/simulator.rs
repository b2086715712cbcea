//! The sampled-data loop: the controller runs every period `h`, its torque is held over
//! the period (zero-order hold), and the plant is integrated with RK4 substeps.

use crate::controller::{Controller, Output, Reference, Space};
use crate::limits::{Limits, Watch};
use crate::record::Record;
use crate::trajectory::Trajectory;
use oaca_robot::Robot;

/// The simulated robot with the scratch space of its integrator.
pub struct Plant<R: Robot> {
    pub robot: R,
    /// Viscous joint damping (N·m·s/rad), applied as `-d q̇` on top of the torque.
    pub damping: Vec<f64>,
    k_q: [Vec<f64>; 4],
    k_dq: [Vec<f64>; 4],
    q_tmp: Vec<f64>,
    dq_tmp: Vec<f64>,
    tau_net: Vec<f64>,
}

impl<R: Robot> Plant<R> {
    pub fn new(robot: R) -> Self {
        let n = robot.dof();
        let z = || vec![0.0; n];
        Self {
            robot,
            damping: z(),
            k_q: [z(), z(), z(), z()],
            k_dq: [z(), z(), z(), z()],
            q_tmp: z(),
            dq_tmp: z(),
            tau_net: z(),
        }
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

    /// One classical RK4 step of length `dt` with the torque `tau` held.
    pub fn step(&mut self, q: &mut [f64], dq: &mut [f64], tau: &[f64], dt: f64) {
        let n = q.len();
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
    }
}

/// Timing and actuator options of a run.
#[derive(Clone, Debug)]
pub struct SimOptions {
    /// Control period `h` (s).
    pub period: f64,
    /// RK4 steps per control period.
    pub substeps: usize,
    /// Simulated time (s); the run has `round(duration / h) + 1` samples.
    pub duration: f64,
    /// The robot's limits: the plant clips the torque to them, records every position or
    /// velocity violation, and a joint-space reference is clamped to the position limits.
    pub limits: Option<Limits>,
}

/// A run that stopped early, and why. The record up to that point is kept.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the run stopped at t = {t} s: {reason}")]
pub struct SimError {
    pub t: f64,
    pub reason: String,
}

/// Most samples one run may record (each holds a few rows of joint values).
pub const MAX_SAMPLES: f64 = 1e8;

/// Beyond this the state is taken as diverged, before it overflows.
const DIVERGED: f64 = 1e8;

/// Runs `controller` on `plant` from `(q0, dq0)` against `reference` (in the controller's
/// space). Returns the record and, if the run stopped early, why.
pub fn simulate<R: Robot, C: Controller + ?Sized>(
    plant: &mut Plant<R>,
    controller: &mut C,
    reference: &dyn Trajectory,
    q0: &[f64],
    dq0: &[f64],
    opts: &SimOptions,
) -> Result<(Record, Option<SimError>), String> {
    let robot = &mut plant.robot;
    let (dof, task_dim) = (robot.dof(), robot.task_dim());
    let space = controller.space();
    let axes = controller.axes();
    if reference.dim() != axes {
        return Err(format!(
            "the reference has {} axes but the {} controller in {} space has {axes}",
            reference.dim(),
            controller.name(),
            space.name()
        ));
    }
    if q0.len() != dof || dq0.len() != dof {
        return Err(format!("the initial state needs {dof} joint values"));
    }
    if let Some(limits) = &opts.limits {
        limits.check(dof)?;
    }
    if !(opts.period > 0.0
        && opts.duration >= 0.0
        && opts.duration.is_finite()
        && opts.substeps > 0)
    {
        return Err("the period and substeps must be positive and the duration finite".into());
    }
    if opts.duration / opts.period > MAX_SAMPLES {
        return Err(format!(
            "{} samples is more than the {MAX_SAMPLES:e} a run may record",
            opts.duration / opts.period
        ));
    }
    let samples = (opts.duration / opts.period).round() as usize + 1;
    let mut record = Record::with_capacity(
        robot.joint_names().to_vec(),
        task_dim,
        space,
        opts.period,
        samples,
        opts.limits.clone().unwrap_or_else(|| Limits::none(dof)),
    );
    // The plant's limits, if any: the loop clamps, clips and watches only with them.
    let limits = &opts.limits;
    let mut watch = Watch::new(dof);
    record.discontinuities = reference.discontinuities().to_vec();

    let (mut q, mut dq) = (q0.to_vec(), dq0.to_vec());
    let (mut pos, mut vel, mut acc) = (vec![0.0; axes], vec![0.0; axes], vec![0.0; axes]);
    let (mut pos_mid, mut vel_mid) = (vec![0.0; axes], vec![0.0; axes]);
    let (mut x, mut x_ref) = (vec![0.0; task_dim], vec![0.0; task_dim]);
    let mut out = Output::new(dof, axes);
    let dt = opts.period / opts.substeps as f64;

    for k in 0..samples {
        let t = k as f64 * opts.period;
        reference.sample(t, &mut pos, &mut vel, &mut acc);
        // The feedforward held over the period is the reference's at mid-period.
        reference.sample(t + 0.5 * opts.period, &mut pos_mid, &mut vel_mid, &mut acc);
        if let (Some(limits), Space::Joint) = (limits, space) {
            clamp_reference(limits, &mut pos, &mut vel, &mut acc, &pos_mid, &mut record);
        }
        let robot = &mut plant.robot;
        robot.tool_position(&q, &mut x);
        record.t.push(t);
        record.q.extend_from_slice(&q);
        record.dq.extend_from_slice(&dq);
        record.x.extend_from_slice(&x);
        match space {
            Space::Joint => {
                robot.tool_position(&pos, &mut x_ref);
                record.q_ref.extend_from_slice(&pos);
                record.x_ref.extend_from_slice(&x_ref);
            }
            Space::Task => {
                record.q_ref.extend(std::iter::repeat_n(f64::NAN, dof));
                record.x_ref.extend_from_slice(&pos);
            }
        }
        let failure = |reason: String| SimError { t, reason };
        if let Err(e) = controller.update(
            &q,
            &dq,
            &Reference {
                pos: &pos,
                vel: &vel,
                acc: &acc,
            },
            &mut out,
        ) {
            record.truncate_to(k);
            record.violations = watch.done;
            return Ok((record, Some(failure(e.to_string()))));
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
        for s in 0..opts.substeps {
            plant.step(&mut q, &mut dq, &out.tau, dt);
            if let Some(limits) = limits {
                watch.observe(t + (s + 1) as f64 * dt, &q, &dq, limits);
            }
        }

        if let Some(i) = (0..dof).find(|&i| !(q[i].abs() < DIVERGED && dq[i].abs() < DIVERGED)) {
            let reason = format!(
                "the simulation diverged: joint {} reached q = {:e}, q̇ = {:e}",
                record.joint_names[i], q[i], dq[i]
            );
            record.violations = watch.done;
            return Ok((
                record,
                Some(SimError {
                    t: t + opts.period,
                    reason,
                }),
            ));
        }
    }
    record.violations = watch.done;
    Ok((record, None))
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
