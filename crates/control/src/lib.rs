//! Per-axis control laws in error space.
//!
//! Convention (`docs/paper.md` §1): the error is desired minus actual, `e = x_d - x`, so
//! `ė = ẋ_d - ẋ` and `ë = ẍ_d - ẍ`. Every law here returns an error acceleration
//! `ë*`; the caller commands the axis with `ẍ* = ẍ_d - ë*`.
//!
//! Everything in this crate is pure arithmetic on `f64`: no allocation, no I/O, no
//! panics on finite input. It is meant to run inside a real-time control loop.

mod grid;
mod limits;
mod oaca;
mod pd;
mod pid;
mod terminal;

pub use grid::ROUNDING_MARGIN;
pub use limits::{AccelRange, JointRange};
pub use oaca::{
    check_gain, check_period, Law, Oaca, OacaCommand, OacaParams, Param, ParamError, StatefulOaca,
    MAX_ALPHA_PERIOD, MAX_MARGIN,
};
pub use pd::{critically_damped_error, in_overshoot_region, pd_error_acceleration};
pub use pid::Pid;
