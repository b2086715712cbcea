//! Computed-torque control (`docs/paper.md` §6): a per-axis error law picks `ë*`, the axis is
//! commanded with `ẍ* = ẍ_d - ë*`, and the model's inverse dynamics turns the joint
//! acceleration into torque, `τ = B(q) q̈* + C(q, q̇) q̇ + g(q)`.
//!
//! In task space `q̈* = J⁺ (ẍ* - J̇ q̇)` with `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹`, which is `J⁻¹` for
//! a square Jacobian and `λ = 0`. A redundant arm adds a null-space posture term.

use crate::controller::{check_finite, ControlError, Controller, Output, Reference, Space};
use nalgebra::{DMatrix, Matrix3, Vector3};
use oaca_control::{pd_error_acceleration, Law, Oaca, OacaAxis};
use oaca_robot::Robot;

/// The per-axis law that picks the error acceleration.
#[derive(Clone, Debug)]
pub enum ErrorLaw {
    /// OACA, one instance per axis (each with its own bound).
    Oaca(Vec<OacaAxis>),
    /// The critically damped PD with gain α on every axis, no overshoot logic.
    Pd { alpha: f64 },
}

impl ErrorLaw {
    /// OACA on every axis, each with one sample of memory.
    pub fn oaca(axes: impl IntoIterator<Item = Oaca>) -> Self {
        ErrorLaw::Oaca(axes.into_iter().map(OacaAxis::new).collect())
    }

    fn error_acceleration(&mut self, axis: usize, e: f64, de: f64) -> (f64, Law) {
        match self {
            ErrorLaw::Oaca(axes) => {
                let c = axes[axis].update(e, de);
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
}

impl<R: Robot> ComputedTorque<R> {
    /// `law` must have one OACA instance per axis of `space` (checked).
    pub fn new(
        name: impl Into<String>,
        model: R,
        space: Space,
        law: ErrorLaw,
    ) -> Result<Self, String> {
        let (dof, task) = (model.dof(), model.task_dim());
        let axes = match space {
            Space::Joint => dof,
            Space::Task => task,
        };
        if let ErrorLaw::Oaca(v) = &law {
            if v.len() != axes {
                return Err(format!(
                    "OACA needs {axes} axes in {} space, got {}",
                    space.name(),
                    v.len()
                ));
            }
        }
        if space == Space::Task && !(1..=3).contains(&task) {
            return Err(format!("task space of dimension {task} is not supported"));
        }
        if space == Space::Task && dof < task {
            return Err(format!(
                "task space needs at least {task} joints, the robot has {dof}"
            ));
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
            period: 0.0,
            q_mid: vec![0.0; dof],
            dq_mid: vec![0.0; dof],
        })
    }

    /// The control period `h` over which the torque will be held. With it the model is
    /// evaluated at the predicted mid-period state; without it (0) at the sampled state.
    pub fn with_period(mut self, period: f64) -> Self {
        self.period = period;
        self
    }

    /// Damped least squares with damping `lambda` (task space only).
    pub fn with_damping(mut self, lambda: f64) -> Self {
        self.damping2 = lambda * lambda;
        self
    }

    /// A null-space posture task for redundant arms (task space only).
    pub fn with_posture(mut self, posture: Posture) -> Result<Self, String> {
        if posture.q.len() != self.qdd.len() {
            return Err(format!(
                "posture needs {} joint values, got {}",
                self.qdd.len(),
                posture.q.len()
            ));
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
        for axis in 0..self.e.len() {
            let (dde, law) = self
                .law
                .error_acceleration(axis, self.e[axis], self.de[axis]);
            laws[axis] = law;
            self.axis_acc[axis] = acc[axis] - dde;
        }
        match self.space {
            Space::Joint => self.qdd.copy_from_slice(&self.axis_acc),
            Space::Task => self.task_space_qdd(q, dq)?,
        }
        Ok(())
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

    fn axes(&self) -> usize {
        self.axis_acc.len()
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
        self.errors(q, dq, reference.pos, reference.vel);
        self.accelerations(q, dq, reference.acc, &mut out.laws)?;
        self.held_torque(q, dq, &mut out.tau);
        check_finite(&out.tau, "computed torque")
    }
}
