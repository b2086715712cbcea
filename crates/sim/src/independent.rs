//! The industrial baseline: independent-joint PD or PID with gravity compensation,
//! `τ_i = g_i(q) + PID_i(e_i, ė_i)`, with no model of the inertia coupling and no
//! acceleration feedforward.
//!
//! Gains come from α through a nominal diagonal inertia `b_ii` (the mass matrix at a
//! nominal posture), as a drive would be tuned per axis: PD uses `kp = b_ii α²/4`,
//! `kd = b_ii α` (the critically damped double pole at -α/2 for a decoupled unit), PID
//! places a triple pole at -α/2 (see [`Pid::critically_damped`]).

use crate::controller::{check_finite, ControlError, Controller, Output, Reference, Space};
use nalgebra::DMatrix;
use oaca_control::{Law, Pid};
use oaca_robot::Robot;

pub struct IndependentJoint<R: Robot> {
    name: String,
    model: R,
    pids: Vec<Pid>,
    period: f64,
    gravity: Vec<f64>,
    limit: Vec<f64>,
}

impl<R: Robot> IndependentJoint<R> {
    /// PD (`integral = false`) or PID on every joint, tuned at the posture `nominal_q`.
    /// `torque_limit` bounds each joint's total torque (and drives the anti-windup).
    pub fn new(
        name: impl Into<String>,
        mut model: R,
        alpha: f64,
        period: f64,
        integral: bool,
        nominal_q: &[f64],
        torque_limit: &[f64],
    ) -> Self {
        let n = model.dof();
        let mut b = DMatrix::zeros(n, n);
        model.mass_matrix(nominal_q, &mut b);
        let pids = (0..n)
            .map(|i| {
                let (m, limit) = (b[(i, i)], torque_limit[i]);
                if integral {
                    Pid::critically_damped(alpha, m, limit)
                } else {
                    Pid::new(0.25 * alpha * alpha * m, 0.0, alpha * m, limit)
                }
            })
            .collect();
        Self {
            name: name.into(),
            model,
            pids,
            period,
            gravity: vec![0.0; n],
            limit: torque_limit.to_vec(),
        }
    }

    pub fn gains(&self) -> &[Pid] {
        &self.pids
    }
}

impl<R: Robot> Controller for IndependentJoint<R> {
    fn name(&self) -> &str {
        &self.name
    }

    fn space(&self) -> Space {
        Space::Joint
    }

    fn axes(&self) -> usize {
        self.pids.len()
    }

    fn update(
        &mut self,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        out: &mut Output,
    ) -> Result<(), ControlError> {
        check_finite(q, "joint position")?;
        check_finite(dq, "joint velocity")?;
        self.model.gravity(q, &mut self.gravity);
        for (i, pid) in self.pids.iter_mut().enumerate() {
            // The drive's bound applies to gravity plus feedback: the feedback gets what is left.
            let (g, l) = (self.gravity[i], self.limit[i]);
            let u = pid.update_within(
                reference.pos[i] - q[i],
                reference.vel[i] - dq[i],
                self.period,
                -l - g,
                l - g,
            );
            out.tau[i] = g + u;
            out.laws[i] = Law::Pd;
        }
        check_finite(&out.tau, "torque")
    }
}
