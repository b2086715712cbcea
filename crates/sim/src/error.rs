//! Typed errors: what is wrong before a run ([`SetupError`]) and why a run stopped early
//! ([`Halt`]).

use oaca_controller::{ControlError, LengthError, ParamsError, ValueError};

/// A plant or run that cannot be set up. Nothing has run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error("the plant's timestep {timestep:e} s does not divide the controller's period {period:e} s into 1 to {max} steps", max = crate::plant::MAX_SUBSTEPS)]
    Timestep { timestep: f64, period: f64 },
    #[error(transparent)]
    Length(#[from] LengthError),
    #[error("{what} {error}")]
    Value {
        what: &'static str,
        error: ValueError,
    },
    /// The run's limits.
    #[error(transparent)]
    Limits(#[from] ParamsError),
    #[error("the reference has {reference} axes but the {controller} controller in {space} space has {axes}")]
    ReferenceAxes {
        reference: usize,
        controller: String,
        space: &'static str,
        axes: usize,
    },
    #[error("the {what} is not finite")]
    NonFinite { what: &'static str },
    #[error(
        "{samples} samples of {width} values is more than the {max:e} values a run may record"
    )]
    TooManySamples {
        samples: f64,
        width: usize,
        max: f64,
    },
}

/// Why a run stopped before its end. The record up to that point is kept.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Halt {
    #[error("the run stopped at t = {t} s: the simulation diverged: joint {joint} reached q = {q:e}, q̇ = {dq:e}")]
    Diverged {
        t: f64,
        joint: String,
        q: f64,
        dq: f64,
    },
    #[error("the run stopped at t = {t} s: {error}")]
    Control { t: f64, error: ControlError },
}

impl Halt {
    /// The time of the sample the run stopped at (s).
    pub fn t(&self) -> f64 {
        match self {
            Halt::Diverged { t, .. } | Halt::Control { t, .. } => *t,
        }
    }
}
