//! Computed-torque control (`docs/paper.md` §6): a per-axis error law picks `ë*`, the axis is
//! commanded with `ẍ* = ẍ_d - ë*`, and the model's inverse dynamics turns the joint
//! acceleration into torque, `τ = B(q) q̈* + C(q, q̇) q̇ + g(q)`.
//!
//! As Pinocchio splits Model from Data, [`ComputedTorque`] keeps what it was built with
//! ([`Settings`]) apart from its scratch space ([`Workspace`]), which every period rewrites.

use crate::cycle::{ControlError, Controller, Input, Output, Signal, Space};
use crate::floor::Floor;
use crate::kept_limits::{KeptLimits, LimitsWork};
use crate::limits::Limits;
use crate::params::{Count, Field, ParamsError, Problem};
use crate::task_space::{Posture, TaskWork};
use crate::torque_box::Need;
use oaca_control::StatefulOaca;
use oaca_control::{check_gain, check_period, pd_error_acceleration, AccelRange, Law, Oaca};
use oaca_robot::Robot;

/// The per-axis law that picks the error acceleration.
#[derive(Clone, Debug)]
pub enum ErrorLaw {
    /// OACA, one instance per axis (each with its own bound).
    Oaca(Vec<StatefulOaca>),
    /// The critically damped PD with gain α on every axis, no overshoot logic.
    Pd { alpha: f64 },
}

impl ErrorLaw {
    /// OACA on every axis, each with one sample of memory.
    pub fn oaca(axes: impl IntoIterator<Item = Oaca>) -> Self {
        ErrorLaw::Oaca(axes.into_iter().map(StatefulOaca::new).collect())
    }

    /// The law's error acceleration; OACA keeps it within `reach`, PD ignores it.
    fn error_acceleration(
        &mut self,
        axis: usize,
        e: f64,
        de: f64,
        reach: AccelRange,
    ) -> (f64, Law) {
        match self {
            ErrorLaw::Oaca(axes) => {
                let c = axes[axis].update_within(e, de, reach);
                (c.error_acceleration, c.law)
            }
            ErrorLaw::Pd { alpha } => (pd_error_acceleration(*alpha, e, de), Law::Pd),
        }
    }

    fn reset(&mut self) {
        if let ErrorLaw::Oaca(axes) = self {
            axes.iter_mut().for_each(StatefulOaca::reset);
        }
    }
}

/// What a computed-torque controller was built with: fixed once built.
#[derive(Clone, Debug)]
struct Settings {
    name: String,
    space: Space,
    period: f64,
    /// Squared damping of the task-space pseudo-inverse.
    damping2: f64,
    posture: Option<Posture>,
    limits: Option<KeptLimits>,
}

/// The scratch space of one period, sized once for the robot.
#[derive(Clone, Debug)]
struct Workspace {
    /// The axes' errors and rates, as the law sees them, and their commanded accelerations.
    e: Vec<f64>,
    de: Vec<f64>,
    axis_acc: Vec<f64>,
    /// The joint accelerations `q̈*`, and the state predicted for mid-period.
    qdd: Vec<f64>,
    q_mid: Vec<f64>,
    dq_mid: Vec<f64>,
    task: TaskWork,
    limits: Option<LimitsWork>,
    /// The arm's floor, where it is planned for.
    floor: Option<Floor>,
}

/// Computed torque on the controller's own model of the robot (which may differ from
/// the simulated plant).
pub struct ComputedTorque<R: Robot> {
    model: R,
    settings: Settings,
    /// The law on each axis, with its memory of the last period.
    law: ErrorLaw,
    work: Workspace,
}

impl<R: Robot> ComputedTorque<R> {
    /// Computed torque at the control period `period`, over which each torque is held: the
    /// model is evaluated at the state predicted for mid-period. `law` has one OACA instance
    /// per axis of `space`, each built for the same period (both checked).
    pub fn new(
        name: impl Into<String>,
        model: R,
        space: Space,
        law: ErrorLaw,
        period: f64,
    ) -> Result<Self, ParamsError> {
        let (dof, task) = (model.dof(), model.task_dim());
        let axes = match space {
            Space::Joint => dof,
            Space::Task => task,
        };
        check_period(period).map_err(ParamsError::law)?;
        match &law {
            ErrorLaw::Pd { alpha } => check_gain(*alpha).map_err(ParamsError::law)?,
            ErrorLaw::Oaca(v) => {
                if v.len() != axes {
                    let expected = Count::Exactly(axes);
                    let got = v.len();
                    return Err(ParamsError::new(
                        Field::Kind,
                        Problem::Length { expected, got },
                    ));
                }
                if let Some((axis, a)) = v
                    .iter()
                    .enumerate()
                    .find(|(_, a)| a.law().period() != period)
                {
                    let mismatch = Problem::PeriodMismatch {
                        law: a.law().period(),
                        controller: period,
                    };
                    return Err(ParamsError::at(Field::Period, axis, mismatch));
                }
            }
        }
        if space == Space::Task && !(1..=3).contains(&task) {
            return Err(ParamsError::new(Field::Space, Problem::TaskDimension(task)));
        }
        if space == Space::Task && dof < task {
            return Err(ParamsError::new(
                Field::Space,
                Problem::TooFewJoints { task, dof },
            ));
        }
        Ok(Self {
            model,
            settings: Settings {
                name: name.into(),
                space,
                period,
                damping2: 0.0,
                posture: None,
                limits: None,
            },
            law,
            work: Workspace {
                e: vec![0.0; axes],
                de: vec![0.0; axes],
                axis_acc: vec![0.0; axes],
                qdd: vec![0.0; dof],
                q_mid: vec![0.0; dof],
                dq_mid: vec![0.0; dof],
                task: TaskWork::new(task, dof),
                limits: None,
                floor: None,
            },
        })
    }

    /// Plan each joint's stop for the arm's floor (`docs/guarantee.md` §10.1): the drift of
    /// its acceleration within a period, measured with two forward dynamics per period, on
    /// top of the axis's own disturbance. Joint-space OACA only.
    pub fn with_floor_planning(mut self) -> Result<Self, ParamsError> {
        match (&self.law, self.settings.space) {
            (ErrorLaw::Oaca(axes), Space::Joint) => {
                self.work.floor = Some(Floor::new(axes));
                Ok(self)
            }
            _ => Err(ParamsError::new(
                Field::PlanFloor,
                Problem::AppliesTo("joint-space OACA"),
            )),
        }
    }

    /// The drift of each joint's acceleration over the last period, which the next stop is
    /// planned for ([`with_floor_planning`](Self::with_floor_planning)); `None` without it.
    pub fn floor_drift(&self) -> Option<&[f64]> {
        self.work.floor.as_ref().map(Floor::drift)
    }

    /// Keep the robot's limits in the controller (OACA's way, `docs/guarantee.md` §11):
    /// - the torque command never exceeds the torque limits: each period the joint
    ///   accelerations are kept in a box whose torques are within them
    ///   ([`TorqueBox`](crate::TorqueBox), on the model at the state predicted for
    ///   mid-period), and the torque is clipped to them for what the prediction leaves out;
    /// - each joint stays able to stop before its position limits within its velocity
    ///   limit ([`JointRange::viable`](oaca_control::JointRange::viable)), braking with what
    ///   the box allows less `margin`.
    ///
    /// In joint space OACA plans its stops with the box, and its command is then clamped
    /// to the viable accelerations; from a state both can keep, the clamp stays within
    /// the accelerations that keep the target's guarantee (`docs/guarantee.md` §11). In
    /// task space the joint accelerations are clamped after the task law, which keeps the
    /// limits but not the task's guarantee.
    /// Torque limits must be all finite or all infinite.
    pub fn with_limits(mut self, limits: &Limits, margin: f64) -> Result<Self, ParamsError> {
        let dof = self.work.qdd.len();
        // In joint space a joint's range is kept against its law's disturbance too.
        let disturbance: Vec<f64> = match (&self.law, self.settings.space) {
            (ErrorLaw::Oaca(axes), Space::Joint) => {
                axes.iter().map(|a| a.law().disturbance()).collect()
            }
            _ => vec![0.0; dof],
        };
        let period = self.settings.period;
        let (kept, work) = KeptLimits::new(limits, dof, period, (margin, &disturbance))?;
        self.settings.limits = Some(kept);
        self.work.limits = Some(work);
        Ok(self)
    }

    /// Damped least squares with damping `lambda` (task space only).
    pub fn with_damping(mut self, lambda: f64) -> Self {
        self.settings.damping2 = lambda * lambda;
        self
    }

    /// A null-space posture task for redundant arms (task space only).
    pub fn with_posture(mut self, posture: Posture) -> Result<Self, ParamsError> {
        let (expected, got) = (self.work.qdd.len(), posture.q.len());
        if got != expected {
            let expected = Count::Exactly(expected);
            return Err(ParamsError::new(
                Field::Posture,
                Problem::Length { expected, got },
            ));
        }
        self.settings.posture = Some(posture);
        Ok(self)
    }

    /// The axes' errors and rates at `(q, dq)` against the reference `(pos, vel)`.
    fn errors(&mut self, q: &[f64], dq: &[f64], pos: &[f64], vel: &[f64]) {
        let w = &mut self.work;
        match self.settings.space {
            Space::Joint => {
                for i in 0..q.len() {
                    w.e[i] = pos[i] - q[i];
                    w.de[i] = vel[i] - dq[i];
                }
            }
            Space::Task => {
                let t = &mut w.task;
                self.model.tool_position(q, &mut t.x);
                self.model.tool_jacobian(q, &mut t.j);
                for axis in 0..t.x.len() {
                    let dx: f64 = (0..dq.len()).map(|k| t.j[(axis, k)] * dq[k]).sum();
                    w.e[axis] = pos[axis] - t.x[axis];
                    w.de[axis] = vel[axis] - dx;
                }
            }
        }
    }

    /// The joint accelerations this period may command: the torque box, and within it
    /// what keeps each joint viable. The box is shaped by what the law asks for: in joint
    /// space the law's unbounded command on each axis, with its memory (a stop where the
    /// law is one), in task space the last joint accelerations.
    fn reach(&mut self, q: &[f64], dq: &[f64], acc: &[f64]) {
        let (Some(kept), Some(k)) = (&self.settings.limits, &mut self.work.limits) else {
            return;
        };
        match (&self.law, self.settings.space) {
            (ErrorLaw::Oaca(axes), Space::Joint) => {
                for (i, axis) in axes.iter().enumerate() {
                    // The law with its memory, on a copy: finishing a crossing it brakes
                    // as hard as allowed, which the stateless law (PD there) does not ask.
                    let c = { *axis }.update(self.work.e[i], self.work.de[i]);
                    k.need[i] = Need {
                        acceleration: acc[i] - c.error_acceleration,
                        stop: matches!(c.law, Law::Cea | Law::Stop | Law::Saturated | Law::Band),
                    };
                }
            }
            _ => {
                for (need, &qdd) in k.need.iter_mut().zip(&self.work.qdd) {
                    *need = Need {
                        acceleration: qdd,
                        stop: false,
                    };
                }
            }
        }
        kept.reach(&mut self.model, self.settings.period, q, dq, k);
    }

    /// The joint accelerations `q̈*` from the law on the errors in the workspace.
    fn accelerations(
        &mut self,
        q: &[f64],
        dq: &[f64],
        acc: &[f64],
        laws: &mut [Law],
    ) -> Result<(), ControlError> {
        let w = &mut self.work;
        let space = self.settings.space;
        for axis in 0..w.e.len() {
            let within = match (&w.limits, space) {
                (Some(k), Space::Joint) => k.reach[axis].mirrored(acc[axis]),
                _ => AccelRange::UNBOUNDED,
            };
            let (dde, law) = self
                .law
                .error_acceleration(axis, w.e[axis], w.de[axis], within);
            laws[axis] = law;
            w.axis_acc[axis] = acc[axis] - dde;
        }
        match space {
            Space::Joint => w.qdd.copy_from_slice(&w.axis_acc),
            Space::Task => {
                self.model.tool_jacobian_dot_v(q, dq, &mut w.task.jdv);
                for axis in 0..w.axis_acc.len() {
                    w.axis_acc[axis] -= w.task.jdv[axis];
                }
                let s = &self.settings;
                w.task.joint_accelerations(
                    s.damping2,
                    s.posture.as_ref(),
                    q,
                    dq,
                    &w.axis_acc,
                    &mut w.qdd,
                )?;
            }
        }
        if let Some(k) = &w.limits {
            for (qdd, viable) in w.qdd.iter_mut().zip(&k.viable) {
                *qdd = viable.clamp(*qdd);
            }
        }
        Ok(())
    }

    /// The torque that holds `q̈*` over the period: the model at the state predicted for
    /// mid-period, so the average acceleration over the period is `q̈*` to O(h²).
    fn held_torque(&mut self, q: &[f64], dq: &[f64], tau: &mut [f64]) {
        let w = &mut self.work;
        let half = 0.5 * self.settings.period;
        for k in 0..q.len() {
            w.q_mid[k] = q[k] + half * dq[k] + 0.5 * half * half * w.qdd[k];
            w.dq_mid[k] = dq[k] + half * w.qdd[k];
        }
        self.model
            .inverse_dynamics(&w.q_mid, &w.dq_mid, &w.qdd, tau);
        if let Some(torque) = self.settings.limits.as_ref().and_then(KeptLimits::torque) {
            for (tau, limit) in tau.iter_mut().zip(torque) {
                *tau = tau.clamp(-limit, *limit);
            }
        }
        if let Some(floor) = &mut w.floor {
            let period = self.settings.period;
            floor.measure(&mut self.model, period, (q, dq), &w.qdd, tau);
        }
    }
}

impl<R: Robot> Controller for ComputedTorque<R> {
    fn name(&self) -> &str {
        &self.settings.name
    }

    fn space(&self) -> Space {
        self.settings.space
    }

    fn dof(&self) -> usize {
        self.work.qdd.len()
    }

    fn axes(&self) -> usize {
        self.work.axis_acc.len()
    }

    fn period(&self) -> f64 {
        self.settings.period
    }

    fn update(&mut self, input: &Input, out: &mut Output) -> Result<(), ControlError> {
        self.validate(input, out)?;
        let (q, dq) = (input.q, input.dq);
        self.errors(q, dq, input.ref_pos, input.ref_vel);
        if let (Some(floor), ErrorLaw::Oaca(axes)) = (&self.work.floor, &mut self.law) {
            floor.plan(axes);
        }
        self.reach(q, dq, input.ref_acc);
        self.accelerations(q, dq, input.ref_acc, &mut out.laws)?;
        self.held_torque(q, dq, &mut out.tau);
        Signal::Torque.check_finite(&out.tau)
    }

    fn reset(&mut self) {
        self.law.reset();
        if let Some(floor) = &mut self.work.floor {
            floor.reset();
        }
    }
}
