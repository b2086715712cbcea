//! The simulated robot: its dynamics integrated by classical RK4 steps, the damping the
//! controller does not know, and the integrator's own error by step doubling.

use crate::error::SetupError;
use oaca_controller::value::{non_negative, positive};
use oaca_controller::LengthError;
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
    pub(crate) robot: R,
    /// Viscous joint damping (N·m·s/rad), applied as `-d q̇` on top of the torque.
    damping: Vec<f64>,
    pub(crate) timestep: f64,
    k_q: [Vec<f64>; 4],
    k_dq: [Vec<f64>; 4],
    q_tmp: Vec<f64>,
    dq_tmp: Vec<f64>,
    tau_net: Vec<f64>,
}

impl<R: Robot> Plant<R> {
    /// A plant integrated by classical RK4 steps of `timestep` (s).
    pub fn new(robot: R, timestep: f64) -> Result<Self, SetupError> {
        positive(timestep).map_err(|error| SetupError::Value {
            what: "the plant's timestep",
            error,
        })?;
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
        LengthError::check("the plant's damping", damping.len(), self.damping.len())?;
        for &d in damping {
            non_negative(d).map_err(|error| SetupError::Value {
                what: "the plant's damping",
                error,
            })?;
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
            LengthError::check(what, v.len(), expected)?;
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
            LengthError::check(what, got, n)?;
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
