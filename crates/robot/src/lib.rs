//! Robot models behind one dynamics trait.
//!
//! [`Robot`] is what the controllers and the simulator see: inverse and forward dynamics,
//! the mass matrix, the bias and gravity torques, and the kinematics of one tool point.
//! [`TwoLinkArm`] is the closed-form planar arm of the paper (`docs/paper.md` §7).
//!
//! Every method writes into buffers the caller owns and allocates nothing, so a model can
//! sit inside a control loop. Implementations keep their scratch space inside `self`,
//! which is why the methods take `&mut self`. Argument lengths are the caller's
//! responsibility (`dof()` and `task_dim()`); they are checked in debug builds.

mod two_link;

pub use two_link::{Elbow, TwoLinkArm, TwoLinkParams};

/// The magnitude of gravity the models default to (m/s²), the paper's `g`: along -y for
/// [`TwoLinkArm`], along -z for URDF models (`oaca_dynamics::DEFAULT_GRAVITY`).
pub const GRAVITY: f64 = 9.81;

use nalgebra::DMatrix;

/// Rigid-body dynamics `τ = B(q) q̈ + C(q, q̇) q̇ + g(q)` and tool kinematics of a robot.
pub trait Robot: Send {
    /// Number of joints (and of generalised coordinates).
    fn dof(&self) -> usize;

    /// Joint names, in the order of every vector.
    fn joint_names(&self) -> &[String];

    /// Dimension of the tracked tool point: 2 (x, y) for a planar arm, 3 otherwise.
    fn task_dim(&self) -> usize;

    /// Inverse dynamics: `τ = B(q) a + C(q, v) v + g(q)`.
    fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64]);

    /// The joint-space mass (inertia) matrix `B(q)`, full and symmetric.
    fn mass_matrix(&mut self, q: &[f64], b: &mut DMatrix<f64>);

    /// The bias torque `C(q, v) v + g(q)`.
    fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]);

    /// The gravity torque `g(q)`.
    fn gravity(&mut self, q: &[f64], out: &mut [f64]);

    /// Forward dynamics: `q̈ = B(q)⁻¹ (τ - C(q, v) v - g(q))`.
    fn forward_dynamics(&mut self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64]);

    /// Position of the tool point, `task_dim()` long.
    fn tool_position(&mut self, q: &[f64], x: &mut [f64]);

    /// Jacobian of the tool point, `task_dim() × dof()`: `ẋ = J(q) q̇`.
    fn tool_jacobian(&mut self, q: &[f64], j: &mut DMatrix<f64>);

    /// The velocity product `J̇(q, q̇) q̇`, so that `ẍ = J q̈ + J̇ q̇`.
    fn tool_jacobian_dot_v(&mut self, q: &[f64], v: &[f64], out: &mut [f64]);
}

/// A boxed robot is a robot, so experiments can choose the model at run time.
impl<R: Robot + ?Sized> Robot for Box<R> {
    fn dof(&self) -> usize {
        (**self).dof()
    }
    fn joint_names(&self) -> &[String] {
        (**self).joint_names()
    }
    fn task_dim(&self) -> usize {
        (**self).task_dim()
    }
    fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64]) {
        (**self).inverse_dynamics(q, v, a, tau)
    }
    fn mass_matrix(&mut self, q: &[f64], b: &mut DMatrix<f64>) {
        (**self).mass_matrix(q, b)
    }
    fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        (**self).bias(q, v, out)
    }
    fn gravity(&mut self, q: &[f64], out: &mut [f64]) {
        (**self).gravity(q, out)
    }
    fn forward_dynamics(&mut self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64]) {
        (**self).forward_dynamics(q, v, tau, qdd)
    }
    fn tool_position(&mut self, q: &[f64], x: &mut [f64]) {
        (**self).tool_position(q, x)
    }
    fn tool_jacobian(&mut self, q: &[f64], j: &mut DMatrix<f64>) {
        (**self).tool_jacobian(q, j)
    }
    fn tool_jacobian_dot_v(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        (**self).tool_jacobian_dot_v(q, v, out)
    }
}
