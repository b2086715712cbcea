//! The cycle API shared by every controller.

use oaca_control::Law;

/// The space the controller's errors live in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Space {
    /// One axis per joint.
    Joint,
    /// One axis per coordinate of the tool point (x, y for the planar arm; x, y, z).
    Task,
}

impl Space {
    pub fn name(self) -> &'static str {
        match self {
            Space::Joint => "joint",
            Space::Task => "task",
        }
    }
}

/// The reference for one period, in the controller's space.
#[derive(Clone, Copy, Debug)]
pub struct Reference<'a> {
    /// Position and velocity at the sample.
    pub pos: &'a [f64],
    pub vel: &'a [f64],
    /// The feedforward acceleration to hold over the coming period: the reference's
    /// acceleration at mid-period. The sample's own would lag a curving reference by half a
    /// period, which a held torque turns into a tracking floor (1.4e-5 rad on the article's
    /// circle at α = 4, against 0 with the mid-period value).
    pub acc: &'a [f64],
}

/// What a controller writes each period. Allocated once, reused every cycle.
#[derive(Clone, Debug)]
pub struct Output {
    /// Joint torques to hold over the coming period.
    pub tau: Vec<f64>,
    /// The law applied on each axis of the controller's space.
    pub laws: Vec<Law>,
}

impl Output {
    pub fn new(dof: usize, axes: usize) -> Self {
        Self {
            tau: vec![0.0; dof],
            laws: vec![Law::Pd; axes],
        }
    }
}

/// Why a controller could not produce a torque this period.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("the {what} is not finite")]
    NonFinite { what: &'static str },
    #[error("the tool Jacobian is singular (det(J Jᵀ) = {det:e})")]
    SingularJacobian { det: f64 },
}

/// One controller: called once per control period.
pub trait Controller: Send {
    /// A short name for reports (`oaca`, `pd`, ...).
    fn name(&self) -> &str;

    fn space(&self) -> Space;

    /// Number of axes in the controller's space.
    fn axes(&self) -> usize;

    /// From the measured joint state `(q, dq)` and the reference, the torque to apply.
    fn update(
        &mut self,
        q: &[f64],
        dq: &[f64],
        reference: &Reference,
        out: &mut Output,
    ) -> Result<(), ControlError>;
}

pub(crate) fn check_finite(values: &[f64], what: &'static str) -> Result<(), ControlError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ControlError::NonFinite { what })
    }
}
