//! Computed-torque control (`docs/paper.md` §6): a per-axis error law picks `ë*`, the axis is
//! commanded with `ẍ* = ẍ_d - ë*`, and the model's inverse dynamics turns the joint
//! acceleration into torque, `τ = B(q) q̈* + C(q, q̇) q̇ + g(q)`.
//!
//! In task space `q̈* = J⁺ (ẍ* - J̇ q̇)` with `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹`, which is `J⁻¹` for
//! a square Jacobian and `λ = 0`. A redundant arm adds a null-space posture term.

use crate::controller::{check_finite, ControlError, Controller, Input, Output, Space};
use crate::error::{check_alpha, check_period, SetupError};
use crate::limits::{box_centre, centre_shrink, Dynamics, Limits, TorqueBox};
use nalgebra::{DMatrix, Matrix3, Vector3};
use oaca_control::{pd_error_acceleration, JointRange, Law, Oaca, Reach, StatefulOaca};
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
    fn error_acceleration(&mut self, axis: usize, e: f64, de: f64, reach: Reach) -> (f64, Law) {
        match self {
            ErrorLaw::Oaca(axes) => {
                let c = axes[axis].update_within(e, de, reach);
                (c.error_acceleration, c.law)
            }
            ErrorLaw::Pd { alpha } => (pd_error_acceleration(*alpha, e, de), Law::Pd),
        }
    }
}

/// A joint posture that a redundant arm is drawn to in the Jacobian's null space.
#[derive(Clone, Debug)]
pub struct Posture {
    pub q: Vec<f64>,
    pub kp: f64,
    pub kd: f64,
}

/// How far inside its position limits (rad or m) and what share inside its velocity limit
/// OACA aims a joint: the held torque does not give exactly the planned acceleration while
/// the dynamics change within the period (the arm's floor, `docs/guarantee.md` §10).
pub const POSITION_RESERVE: f64 = 1e-5;
pub const VELOCITY_RESERVE: f64 = 1e-4;

/// The limits a controller keeps itself, with their scratch space (see
/// [`ComputedTorque::with_limits`]).
#[derive(Clone, Debug)]
struct Keeper {
    /// Finite torque limits, or `None`.
    torque: Option<Vec<f64>>,
    ranges: Vec<JointRange>,
    b: DMatrix<f64>,
    bias: Vec<f64>,
    free: Vec<f64>,
    zero: Vec<f64>,
    centre: Vec<f64>,
    q_ahead: Vec<f64>,
    /// What each joint's law asks for this period (the box's shape).
    need: Vec<f64>,
    torque_box: TorqueBox,
    /// Per joint, the accelerations the torque box allows this period (what OACA plans
    /// its stops with), and those of them that keep the joint viable (what is commanded).
    reach: Vec<Reach>,
    viable: Vec<Reach>,
}

/// Computed torque on the controller's own model of the robot (which may differ from
/// the simulated plant).
pub struct ComputedTorque<R: Robot> {
    name: String,
    model: R,
    space: Space,
    law: ErrorLaw,
    /// Squared damping of the task-space pseudo-inverse.
    damping2: f64,
    posture: Option<Posture>,
    j: DMatrix<f64>,
    x: Vec<f64>,
    jdv: Vec<f64>,
    /// J z for the null-space projection.
    jz: Vec<f64>,
    axis_acc: Vec<f64>,
    /// The axes' errors and rates, as the law sees them.
    e: Vec<f64>,
    de: Vec<f64>,
    qdd: Vec<f64>,
    null: Vec<f64>,
    projected: Vec<f64>,
    period: f64,
    q_mid: Vec<f64>,
    dq_mid: Vec<f64>,
    keeper: Option<Keeper>,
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
    ) -> Result<Self, SetupError> {
        let (dof, task) = (model.dof(), model.task_dim());
        let axes = match space {
            Space::Joint => dof,
            Space::Task => task,
        };
        check_period(period)?;
        if let ErrorLaw::Pd { alpha } = law {
            check_alpha(alpha)?;
        }
        if let ErrorLaw::Oaca(v) = &law {
            if v.len() != axes {
                return Err(SetupError::Length {
                    what: "OACA (one instance per axis)",
                    expected: axes,
                    got: v.len(),
                });
            }
            if let Some((axis, a)) = v
                .iter()
                .enumerate()
                .find(|(_, a)| a.law().period() != period)
            {
                return Err(SetupError::PeriodMismatch {
                    axis,
                    law: a.law().period(),
                    controller: period,
                });
            }
        }
        if space == Space::Task && !(1..=3).contains(&task) {
            return Err(SetupError::TaskDimension(task));
        }
        if space == Space::Task && dof < task {
            return Err(SetupError::TooFewJoints { task, dof });
        }
        Ok(Self {
            name: name.into(),
            model,
            space,
            law,
            damping2: 0.0,
            posture: None,
            j: DMatrix::zeros(task, dof),
            x: vec![0.0; task],
            jdv: vec![0.0; task],
            jz: vec![0.0; task],
            axis_acc: vec![0.0; axes],
            e: vec![0.0; axes],
            de: vec![0.0; axes],
            qdd: vec![0.0; dof],
            null: vec![0.0; dof],
            projected: vec![0.0; dof],
            period,
            q_mid: vec![0.0; dof],
            dq_mid: vec![0.0; dof],
            keeper: None,
        })
    }

    /// Keep the robot's limits in the controller (OACA's way, `docs/guarantee.md` §11):
    /// - the torque command never exceeds the torque limits: each period the joint
    ///   accelerations are kept in a box whose torques are within them ([`TorqueBox`],
    ///   on the model at the state predicted for mid-period), and the torque is clipped
    ///   to them for what the prediction leaves out;
    /// - each joint stays able to stop before its position limits within its velocity
    ///   limit ([`JointRange::viable`]), braking with what the box allows less `margin`.
    ///
    /// In joint space OACA plans its stops with the box, and its command is then clamped
    /// to the viable accelerations; from a state both can keep, the clamp stays within
    /// the accelerations that keep the target's guarantee (`docs/guarantee.md` §11). In
    /// task space the joint accelerations are clamped after the task law, which keeps the
    /// limits but not the task's guarantee.
    /// Torque limits must be all finite or all infinite.
    pub fn with_limits(mut self, limits: &Limits, margin: f64) -> Result<Self, SetupError> {
        let dof = self.qdd.len();
        limits.check(dof)?;
        let torque = match limits.torque.iter().filter(|t| t.is_finite()).count() {
            0 => None,
            n if n == dof => Some(limits.torque.clone()),
            _ => return Err(SetupError::PartialTorqueLimits),
        };
        let reserve = 2.0 * POSITION_RESERVE;
        if let Some(joint) = (0..dof).find(|&i| limits.upper[i] - limits.lower[i] <= reserve) {
            return Err(SetupError::NarrowRange {
                joint,
                lower: limits.lower[joint],
                upper: limits.upper[joint],
                reserve,
            });
        }
        let ranges = (0..dof)
            .map(|i| {
                JointRange::new(
                    limits.lower[i] + POSITION_RESERVE,
                    limits.upper[i] - POSITION_RESERVE,
                    limits.velocity[i] * (1.0 - VELOCITY_RESERVE),
                    self.period,
                    margin,
                )
                .map_err(|error| SetupError::JointRange { joint: i, error })
            })
            .collect::<Result<_, _>>()?;
        self.keeper = Some(Keeper {
            torque,
            ranges,
            b: DMatrix::zeros(dof, dof),
            bias: vec![0.0; dof],
            free: vec![0.0; dof],
            zero: vec![0.0; dof],
            centre: vec![0.0; dof],
            q_ahead: vec![0.0; dof],
            need: vec![0.0; dof],
            torque_box: TorqueBox::new(dof, self.period),
            reach: vec![Reach::UNBOUNDED; dof],
            viable: vec![Reach::UNBOUNDED; dof],
        });
        Ok(self)
    }

    /// Damped least squares with damping `lambda` (task space only).
    pub fn with_damping(mut self, lambda: f64) -> Self {
        self.damping2 = lambda * lambda;
        self
    }

    /// A null-space posture task for redundant arms (task space only).
    pub fn with_posture(mut self, posture: Posture) -> Result<Self, SetupError> {
        if posture.q.len() != self.qdd.len() {
            return Err(SetupError::Length {
                what: "the posture",
                expected: self.qdd.len(),
                got: posture.q.len(),
            });
        }
        self.posture = Some(posture);
        Ok(self)
    }

    /// The axes' errors and rates at `(q, dq)` against the reference `(pos, vel)`.
    fn errors(&mut self, q: &[f64], dq: &[f64], pos: &[f64], vel: &[f64]) {
        match self.space {
            Space::Joint => {
                for i in 0..q.len() {
                    self.e[i] = pos[i] - q[i];
                    self.de[i] = vel[i] - dq[i];
                }
            }
            Space::Task => {
                let robot = &mut self.model;
                robot.tool_position(q, &mut self.x);
                robot.tool_jacobian(q, &mut self.j);
                for axis in 0..self.x.len() {
                    let dx: f64 = (0..dq.len()).map(|k| self.j[(axis, k)] * dq[k]).sum();
                    self.e[axis] = pos[axis] - self.x[axis];
                    self.de[axis] = vel[axis] - dx;
                }
            }
        }
    }

    /// The joint accelerations `q̈*` from the law on the errors `self.e, self.de`.
    fn accelerations(
        &mut self,
        q: &[f64],
        dq: &[f64],
        acc: &[f64],
        laws: &mut [Law],
    ) -> Result<(), ControlError> {
        let reach = |axis: usize| match (&self.keeper, self.space) {
            (Some(k), Space::Joint) => k.reach[axis].mirrored(acc[axis]),
            _ => Reach::UNBOUNDED,
        };
        for axis in 0..self.e.len() {
            let within = reach(axis);
            let (dde, law) = self
                .law
                .error_acceleration(axis, self.e[axis], self.de[axis], within);
            laws[axis] = law;
            self.axis_acc[axis] = acc[axis] - dde;
        }
        match self.space {
            Space::Joint => self.qdd.copy_from_slice(&self.axis_acc),
            Space::Task => self.task_space_qdd(q, dq)?,
        }
        if let Some(k) = &self.keeper {
            for (qdd, viable) in self.qdd.iter_mut().zip(&k.viable) {
                *qdd = viable.clamp(*qdd);
            }
        }
        Ok(())
    }

    /// The joint accelerations this period may command: the torque box, and within it
    /// what keeps each joint viable. The box is shaped by what the law asks for: in joint space
    /// the stateless law's command on each axis, in task space the last joint
    /// accelerations.
    fn reach(&mut self, q: &[f64], dq: &[f64], acc: &[f64]) {
        let Some(k) = &mut self.keeper else {
            return;
        };
        match (&self.law, self.space) {
            (ErrorLaw::Oaca(axes), Space::Joint) => {
                for (i, axis) in axes.iter().enumerate() {
                    let c = axis.law().update(self.e[i], self.de[i]);
                    k.need[i] = acc[i] - c.error_acceleration;
                }
            }
            _ => k.need.copy_from_slice(&self.qdd),
        }
        match &k.torque {
            Some(torque) => {
                // The model near where the torque will be computed, at mid-period. (With
                // the rates the law asks for, predicted from a need the box then cuts, the
                // prediction was worse where the limits bind hardest.)
                for i in 0..q.len() {
                    k.q_ahead[i] = q[i] + 0.5 * self.period * dq[i];
                }
                self.model.mass_matrix(&k.q_ahead, &mut k.b);
                self.model.bias(&k.q_ahead, dq, &mut k.bias);
                if centre_shrink(&k.bias, torque) < 1.0 {
                    self.model
                        .forward_dynamics(&k.q_ahead, dq, &k.zero, &mut k.free);
                    box_centre(&k.bias, &k.free, torque, &mut k.centre);
                } else {
                    // Every bias is within CENTRE_SHARE of its limit: the centre is m = 0,
                    // and the free acceleration (a forward dynamics) is not needed.
                    k.centre.fill(0.0);
                }
                let arm = Dynamics {
                    mass: &k.b,
                    bias: &k.bias,
                    centre: &k.centre,
                    velocity: dq,
                };
                k.torque_box.compute(&arm, &k.need, torque, &mut k.reach);
            }
            None => k.reach.fill(Reach::UNBOUNDED),
        }
        for i in 0..q.len() {
            k.viable[i] = k.ranges[i].viable(q[i], dq[i], k.reach[i]);
        }
    }

    /// `q̈* = J⁺ (ẍ* - J̇ q̇)`, plus the posture term, with `J` at `q` (set by `errors`).
    fn task_space_qdd(&mut self, q: &[f64], dq: &[f64]) -> Result<(), ControlError> {
        self.model.tool_jacobian_dot_v(q, dq, &mut self.jdv);
        for axis in 0..self.x.len() {
            self.axis_acc[axis] -= self.jdv[axis];
        }
        damped_pseudo_inverse(&self.j, self.damping2, &self.axis_acc, &mut self.qdd)?;
        if let Some(p) = &self.posture {
            // Add (I - J⁺J) z: the posture acceleration z less what the task would see of it.
            for k in 0..q.len() {
                self.null[k] = p.kp * (p.q[k] - q[k]) - p.kd * dq[k];
            }
            for a in 0..self.x.len() {
                self.jz[a] = (0..q.len()).map(|k| self.j[(a, k)] * self.null[k]).sum();
            }
            damped_pseudo_inverse(&self.j, self.damping2, &self.jz, &mut self.projected)?;
            for k in 0..q.len() {
                self.qdd[k] += self.null[k] - self.projected[k];
            }
        }
        Ok(())
    }

    /// The torque that holds `q̈*` over the period: the model at the state predicted for
    /// mid-period, so the average acceleration over the period is `q̈*` to O(h²).
    fn held_torque(&mut self, q: &[f64], dq: &[f64], tau: &mut [f64]) {
        let half = 0.5 * self.period;
        for k in 0..q.len() {
            self.q_mid[k] = q[k] + half * dq[k] + 0.5 * half * half * self.qdd[k];
            self.dq_mid[k] = dq[k] + half * self.qdd[k];
        }
        self.model
            .inverse_dynamics(&self.q_mid, &self.dq_mid, &self.qdd, tau);
        if let Some(torque) = self.keeper.as_ref().and_then(|k| k.torque.as_ref()) {
            for (tau, limit) in tau.iter_mut().zip(torque) {
                *tau = tau.clamp(-limit, *limit);
            }
        }
    }
}

/// `out = Jᵀ (J Jᵀ + λ² I)⁻¹ r` for a Jacobian of at most three rows, without allocating.
fn damped_pseudo_inverse(
    j: &DMatrix<f64>,
    damping2: f64,
    r: &[f64],
    out: &mut [f64],
) -> Result<(), ControlError> {
    let (rows, cols) = j.shape();
    let mut jjt = Matrix3::identity();
    for a in 0..rows {
        for b in 0..rows {
            let dot: f64 = (0..cols).map(|k| j[(a, k)] * j[(b, k)]).sum();
            jjt[(a, b)] = dot + if a == b { damping2 } else { 0.0 };
        }
    }
    // Relative to the scale of the rows×rows block, so the test does not depend on units.
    let block = jjt.view((0, 0), (rows, rows));
    let det = block.determinant();
    let scale = block.trace() / rows as f64;
    if det.is_nan() || det.abs() <= 1e-12 * scale.powi(rows as i32) {
        return Err(ControlError::SingularJacobian { det });
    }
    let inv = jjt
        .try_inverse()
        .ok_or(ControlError::SingularJacobian { det })?;
    let mut rv = Vector3::zeros();
    rv.as_mut_slice()[..rows].copy_from_slice(r);
    let y = inv * rv;
    for (k, o) in out.iter_mut().enumerate() {
        *o = (0..rows).map(|a| j[(a, k)] * y[a]).sum();
    }
    Ok(())
}

impl<R: Robot> Controller for ComputedTorque<R> {
    fn name(&self) -> &str {
        &self.name
    }

    fn space(&self) -> Space {
        self.space
    }

    fn dof(&self) -> usize {
        self.qdd.len()
    }

    fn axes(&self) -> usize {
        self.axis_acc.len()
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn update(&mut self, input: &Input, out: &mut Output) -> Result<(), ControlError> {
        self.validate(input, out)?;
        let (q, dq) = (input.q, input.dq);
        self.errors(q, dq, input.ref_pos, input.ref_vel);
        self.reach(q, dq, input.ref_acc);
        self.accelerations(q, dq, input.ref_acc, &mut out.laws)?;
        self.held_torque(q, dq, &mut out.tau);
        check_finite(&out.tau, "computed torque")
    }
}
