//! Controllers on robots, reference trajectories and a sampled-data simulator.
//!
//! * [`Controller`] is the one cycle API every controller implements:
//!   `update(&Input, &mut Output) -> Result<(), ControlError>`, state and reference in,
//!   torque and the per-axis law out, with [`Controller::validate`] first.
//! * [`ComputedTorque`] turns a per-axis error law (OACA or plain PD) into torque with
//!   the robot's inverse dynamics, in joint or task space.
//! * [`IndependentJoint`] is the industrial baseline: per-joint PD or PID with gravity
//!   compensation, tuned from α through a nominal diagonal inertia.
//! * [`Plant::step`] is the plant's transition, one RK4 step of its timestep; [`simulate`]
//!   holds each torque for one control period over those steps and records every sample
//!   beside them. The plant keeps the robot's [`Limits`].

mod computed_torque;
mod controller;
mod error;
mod independent;
mod limits;
mod record;
mod shaped;
mod simulator;
pub mod trajectory;

pub use computed_torque::{ComputedTorque, ErrorLaw, Posture};
pub use computed_torque::{POSITION_RESERVE, VELOCITY_RESERVE};
pub use controller::{ControlError, Controller, Input, Output, Space};
pub use error::{LimitsError, SetupError, Stop};
pub use independent::IndependentJoint;
pub use limits::{
    box_centre, centre_shrink, Dynamics, Limits, TorqueBox, Violation, ViolationKind, CENTRE_SHARE,
};
pub use record::{Record, Target};
pub use simulator::{
    samples, simulate, PeriodError, Plant, Run, SimOptions, State, DEFAULT_SUBSTEPS, MAX_SUBSTEPS,
    MAX_VALUES,
};
pub use trajectory::Trajectory;
