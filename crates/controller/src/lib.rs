//! The deployable controller: what runs in a robot's control loop, and nothing else.
//!
//! * [`Controller`] is the one cycle API every controller implements:
//!   `update(&Input, &mut Output) -> Result<(), ControlError>`, state and reference in,
//!   torque and the per-axis law out, with [`Controller::validate`] first. Nothing in it
//!   allocates, locks or makes a system call.
//! * [`ControllerParams`] is what a controller is built from, checked once;
//!   [`ControllerParams::build`] gives the controller for a robot's model. Its errors name
//!   their [`Field`], so each caller words them in its own terms.
//! * [`ComputedTorque`] turns a per-axis error law (OACA or plain PD) into torque with
//!   the robot's inverse dynamics, in joint or task space, keeping the robot's [`Limits`]
//!   itself for OACA ([`TorqueBox`] and joint viability).
//! * [`IndependentJoint`] is the industrial baseline: per-joint PD or PID with gravity
//!   compensation, tuned from α through a nominal diagonal inertia.
//!
//! It depends on the laws (`oaca-control`) and the robot models (`oaca-robot`) only: no
//! I/O, no configs, no simulator.

mod build;
mod cholesky;
mod computed_torque;
mod cycle;
mod floor;
mod independent;
mod kept_limits;
mod limits;
mod params;
mod task_space;
mod torque_box;
pub mod value;

pub use computed_torque::{ComputedTorque, ErrorLaw};
pub use cycle::{ControlError, Controller, Input, Output, Signal, Space};
pub use independent::IndependentJoint;
pub use kept_limits::{POSITION_RESERVE, VELOCITY_RESERVE};
pub use limits::Limits;
pub use params::{
    ControllerParams, Count, Field, Kind, ParamsError, Problem, UnknownName, REDUNDANT_DAMPING,
};
pub use task_space::Posture;
pub use torque_box::{
    box_centre, centre_shrink, Dynamics, Need, TorqueBox, CENTRE_SHARE, FLOOR_SHARE,
};
pub use value::{LengthError, ValueError};
