//! The industrial baseline: independent-joint PD or PID with gravity compensation,
//! `τ_i = g_i(q) + PID_i(e_i, ė_i)`, with no model of the inertia coupling and no
//! acceleration feedforward.
//!
//! Gains come from α through a nominal diagonal inertia `b_ii` (the mass matrix at a
//! nominal posture), as a drive would be tuned per axis: PD uses `kp = b_ii α²/4`,
//! `kd = b_ii α` (the critically damped double pole at -α/2 for a decoupled unit), PID
//! places a triple pole at -α/2 (see [`Pid::critically_damped`]).

use crate::cycle::{ControlError, Controller, Input, Output, Signal, Space};
use crate::params::{Count, Field, ParamsError, Problem};
use crate::value::positive_or_infinite;
use nalgebra::DMatrix;
use oaca_control::{check_gain, check_period, Law, Pid};
use oaca_robot::Robot;

pub struct IndependentJoint<R: Robot> {
    name: String,
    model: R,
    pids: Vec<Pid>,
    /// `Law::Pid` with an integral term, `Law::Pd` without.
    law: Law,
    period: f64,
    gravity: Vec<f64>,
    limit: Vec<f64>,
}

impl<R: Robot> IndependentJoint<R> {
    /// PD (`integral = false`) or PID on every joint at the control period `period`, tuned
    /// at the posture `nominal_q`. `torque_limit` bounds each joint's total torque (and
    /// drives the anti-windup).
    pub fn new(
        name: impl Into<String>,
        mut model: R,
        alpha: f64,
        period: f64,
        integral: bool,
        nominal_q: &[f64],
        torque_limit: &[f64],
    ) -> Result<Self, ParamsError> {
        let n = model.dof();
        check_period(period).map_err(ParamsError::law)?;
        check_gain(alpha).map_err(ParamsError::law)?;
        for (field, got) in [
            (Field::Posture, nominal_q.len()),
            (Field::TorqueLimit, torque_limit.len()),
        ] {
            if got != n {
                let expected = Count::Exactly(n);
                return Err(ParamsError::new(field, Problem::Length { expected, got }));
            }
        }
        for (joint, &limit) in torque_limit.iter().enumerate() {
            positive_or_infinite(limit)
                .map_err(|e| ParamsError::at(Field::TorqueLimit, joint, e))?;
        }
        let mut b = DMatrix::zeros(n, n);
        model.mass_matrix(nominal_q, &mut b);
        if let Some(joint) = (0..n).find(|&i| !(b[(i, i)].is_finite() && b[(i, i)] > 0.0)) {
            return Err(ParamsError::at(
                Field::Posture,
                joint,
                Problem::NoInertia { joint },
            ));
        }
        let pids: Vec<Pid> = (0..n)
            .map(|i| {
                let (m, limit) = (b[(i, i)], torque_limit[i]);
                if integral {
                    Pid::critically_damped(alpha, m, limit)
                } else {
                    Pid::new(0.25 * alpha * alpha * m, 0.0, alpha * m, limit)
                }
            })
            .collect();
        if let Some((joint, g)) = pids
            .iter()
            .enumerate()
            .find(|(_, g)| !(g.kp.is_finite() && g.kp > 0.0))
        {
            // α is one value for every joint: the joint is in the message, not the key.
            let gain = Problem::Gain {
                joint,
                alpha,
                kp: g.kp,
            };
            return Err(ParamsError::new(Field::Alpha, gain));
        }
        Ok(Self {
            name: name.into(),
            model,
            pids,
            law: if integral { Law::Pid } else { Law::Pd },
            period,
            gravity: vec![0.0; n],
            limit: torque_limit.to_vec(),
        })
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

    fn dof(&self) -> usize {
        self.pids.len()
    }

    fn axes(&self) -> usize {
        self.pids.len()
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn update(&mut self, input: &Input, out: &mut Output) -> Result<(), ControlError> {
        self.validate(input, out)?;
        self.model.gravity(input.q, &mut self.gravity);
        for (i, pid) in self.pids.iter_mut().enumerate() {
            // The drive's bound applies to gravity plus feedback: the feedback gets what is left.
            let (g, l) = (self.gravity[i], self.limit[i]);
            let u = pid.update_within(
                input.ref_pos[i] - input.q[i],
                input.ref_vel[i] - input.dq[i],
                self.period,
                -l - g,
                l - g,
            );
            out.tau[i] = g + u;
            out.laws[i] = self.law;
        }
        Signal::Torque.check_finite(&out.tau)
    }

    fn reset(&mut self) {
        self.pids.iter_mut().for_each(Pid::reset);
    }
}
