//! A robot's limits, shared by the plant and the controllers: torque, joint position and
//! joint velocity, one value per joint, infinite where there is none.

use crate::params::{Count, Field, ParamsError, Problem};
use crate::value::positive_or_infinite;

#[derive(Clone, Debug, PartialEq)]
pub struct Limits {
    /// `|τ_i| ≤ torque[i]` (N·m or N).
    pub torque: Vec<f64>,
    /// `lower[i] ≤ q_i ≤ upper[i]`.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// `|q̇_i| ≤ velocity[i]`.
    pub velocity: Vec<f64>,
}

impl Limits {
    /// No limit at all, for `dof` joints.
    pub fn none(dof: usize) -> Self {
        Self {
            torque: vec![f64::INFINITY; dof],
            lower: vec![f64::NEG_INFINITY; dof],
            upper: vec![f64::INFINITY; dof],
            velocity: vec![f64::INFINITY; dof],
        }
    }

    pub fn dof(&self) -> usize {
        self.torque.len()
    }

    pub fn has_torque(&self) -> bool {
        self.torque.iter().any(|t| t.is_finite())
    }

    pub fn has_motion(&self) -> bool {
        self.lower.iter().any(|l| l.is_finite())
            || self.upper.iter().any(|u| u.is_finite())
            || self.velocity.iter().any(|v| v.is_finite())
    }

    /// The first inconsistent value, on its field: one value per joint, torque and velocity
    /// limits positive (or infinite), and each position range not empty.
    pub fn check(&self, dof: usize) -> Result<(), ParamsError> {
        for (field, got) in [
            (Field::TorqueLimit, self.torque.len()),
            (Field::PositionLimit, self.lower.len()),
            (Field::PositionLimit, self.upper.len()),
            (Field::VelocityLimit, self.velocity.len()),
        ] {
            if got != dof {
                let expected = Count::Exactly(dof);
                return Err(ParamsError::new(field, Problem::Length { expected, got }));
            }
        }
        for joint in 0..dof {
            for (field, limit) in [
                (Field::TorqueLimit, self.torque[joint]),
                (Field::VelocityLimit, self.velocity[joint]),
            ] {
                positive_or_infinite(limit).map_err(|e| ParamsError::at(field, joint, e))?;
            }
            let (lower, upper) = (self.lower[joint], self.upper[joint]);
            if lower.is_nan() || upper.is_nan() || lower >= upper {
                let empty = Problem::EmptyRange { lower, upper };
                return Err(ParamsError::at(Field::PositionLimit, joint, empty));
            }
        }
        Ok(())
    }
}
