//! [`ControllerParams::build`]: the one place a controller is put together from its
//! parameters.

use crate::computed_torque::{ComputedTorque, ErrorLaw};
use crate::cycle::{Controller, Space};
use crate::independent::IndependentJoint;
use crate::limits::Limits;
use crate::params::REDUNDANT_DAMPING;
use crate::params::{ControllerParams, Count, Field, Kind, ParamsError, Problem};
use crate::task_space::Posture;
use crate::value::finite;
use oaca_robot::Robot;

impl ControllerParams {
    /// The controller for `model`, its own model of the robot: the parameters checked
    /// ([`validate`](Self::validate)), then against the robot's joints and axes.
    pub fn build<R: Robot + 'static>(&self, model: R) -> Result<Box<dyn Controller>, ParamsError> {
        self.validate()?;
        let (dof, task_dim) = (model.dof(), model.task_dim());
        let axes = match self.space {
            Space::Joint => dof,
            Space::Task => task_dim,
        };
        let posture = self.checked_posture(dof, axes)?;
        let none = Limits::none(dof);
        let limits = self.limits.as_ref().unwrap_or(&none);
        limits.check(dof)?;
        let name = self.kind.name();
        match self.kind {
            Kind::Oaca | Kind::Pd => {
                let law = if self.kind == Kind::Oaca {
                    ErrorLaw::oaca(self.axis_laws(axes)?)
                } else {
                    ErrorLaw::Pd { alpha: self.alpha }
                };
                let mut ct = ComputedTorque::new(name, model, self.space, law, self.period)?;
                // OACA keeps the limits itself; PD, like an industrial drive, is only clipped.
                if self.kind == Kind::Oaca && (limits.has_torque() || limits.has_motion()) {
                    ct = ct.with_limits(limits, self.margin)?;
                }
                if self.plan_floor {
                    ct = ct.with_floor_planning()?;
                }
                if self.space == Space::Task {
                    let redundant = dof > task_dim;
                    let default = if redundant { REDUNDANT_DAMPING } else { 0.0 };
                    ct = ct.with_damping(self.damping.unwrap_or(default));
                    if let Some(q) = posture {
                        // Critically damped pull towards the posture, in the null space.
                        ct = ct.with_posture(Posture {
                            q,
                            kp: 0.25 * self.alpha * self.alpha,
                            kd: self.alpha,
                        })?;
                    }
                }
                Ok(Box::new(ct))
            }
            Kind::IjPd | Kind::IjPid => {
                let integral = self.kind == Kind::IjPid;
                // `checked_posture` gave one: an independent-joint controller needs it.
                let posture = posture.unwrap_or_default();
                let ij = IndependentJoint::new(
                    name,
                    model,
                    self.alpha,
                    self.period,
                    integral,
                    &posture,
                    &limits.torque,
                )?;
                Ok(Box::new(ij))
            }
        }
    }

    /// The posture, checked, where the controller needs one; `None` where it does not.
    fn checked_posture(&self, dof: usize, axes: usize) -> Result<Option<Vec<f64>>, ParamsError> {
        let Some(why) = self.needs_posture(dof, axes) else {
            return Ok(None);
        };
        let q = self.posture.as_ref().ok_or(ParamsError::new(
            Field::Posture,
            Problem::PostureNeeded { why, dof },
        ))?;
        if q.len() != dof {
            let (expected, got) = (Count::Exactly(dof), q.len());
            return Err(ParamsError::new(
                Field::Posture,
                Problem::Length { expected, got },
            ));
        }
        for (i, &v) in q.iter().enumerate() {
            finite(v).map_err(|e| ParamsError::at(Field::Posture, i, e))?;
        }
        Ok(Some(q.clone()))
    }
}
