//! Typed errors: what is wrong before a run ([`SetupError`], [`LimitsError`]) and why a run
//! stopped early ([`Stop`]).

use crate::controller::ControlError;
use oaca_control::ParamError;

/// A limit that cannot be kept: the robot's limits are checked once, before anything runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LimitsError {
    #[error("{what} limits need {expected} values, got {got}")]
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("joint {joint}: torque and velocity limits must be positive")]
    NotPositive { joint: usize },
    #[error("joint {joint}: the lower limit must be below the upper")]
    EmptyRange { joint: usize },
}

/// A controller, plant or run that cannot be set up. Nothing has run.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    #[error("the control period must be finite and positive, got {0:e}")]
    Period(f64),
    #[error(
        "OACA on axis {axis} is built for a period of {law:e} s, the controller for {controller:e} s"
    )]
    PeriodMismatch {
        axis: usize,
        law: f64,
        controller: f64,
    },
    #[error("the plant's timestep {timestep:e} s does not divide the controller's period {period:e} s into 1 to {max} steps", max = crate::simulator::MAX_SUBSTEPS)]
    Timestep { timestep: f64, period: f64 },
    #[error("{what} needs {expected} values, got {got}")]
    Length {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{what} must be finite and {sign}, got {value:e}")]
    Value {
        what: &'static str,
        sign: &'static str,
        value: f64,
    },
    #[error("task space of dimension {0} is not supported")]
    TaskDimension(usize),
    #[error("task space needs at least {task} joints, the robot has {dof}")]
    TooFewJoints { task: usize, dof: usize },
    #[error(transparent)]
    Limits(#[from] LimitsError),
    #[error("torque limits must be given for every joint or for none")]
    PartialTorqueLimits,
    #[error("joint {joint}: the position range [{lower}, {upper}] is narrower than the {reserve:e} OACA keeps inside it")]
    NarrowRange {
        joint: usize,
        lower: f64,
        upper: f64,
        reserve: f64,
    },
    #[error("joint {joint}: {error}")]
    JointRange { joint: usize, error: ParamError },
    #[error(
        "joint {joint} has no inertia at the start posture, so no gain can be tuned from alpha"
    )]
    NoInertia { joint: usize },
    #[error("joint {joint}: alpha = {alpha:e} gives no usable gain (kp = {kp:e})")]
    Gain { joint: usize, alpha: f64, kp: f64 },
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
pub enum Stop {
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

impl Stop {
    /// The time of the sample the run stopped at (s).
    pub fn t(&self) -> f64 {
        match self {
            Stop::Diverged { t, .. } | Stop::Control { t, .. } => *t,
        }
    }
}

/// A control period as `oaca_control::check_period` has it.
pub(crate) fn check_period(period: f64) -> Result<(), SetupError> {
    oaca_control::check_period(period).map_err(|_| SetupError::Period(period))
}

/// A gain α as `oaca_control::check_gain` has it.
pub(crate) fn check_alpha(alpha: f64) -> Result<(), SetupError> {
    oaca_control::check_gain(alpha).map_err(|_| SetupError::Value {
        what: "alpha",
        sign: "positive",
        value: alpha,
    })
}
