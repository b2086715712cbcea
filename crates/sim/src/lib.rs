//! Controllers on robots, reference trajectories and a sampled-data simulator.
//!
//! * [`Controller`] is the one cycle API every controller implements: state and
//!   reference in, torque and the per-axis law out, errors as values.
//! * [`ComputedTorque`] turns a per-axis error law (OACA or plain PD) into torque with
//!   the robot's inverse dynamics, in joint or task space.
//! * [`IndependentJoint`] is the industrial baseline: per-joint PD or PID with gravity
//!   compensation, tuned from α through a nominal diagonal inertia.
//! * [`simulate`] holds each torque for one control period and integrates the plant with
//!   RK4 substeps, recording every sample; the plant keeps the robot's [`Limits`].

mod computed_torque;
mod controller;
mod independent;
mod limits;
mod record;
mod simulator;
pub mod trajectory;

pub use computed_torque::{ComputedTorque, ErrorLaw, Posture};
pub use computed_torque::{POSITION_RESERVE, VELOCITY_RESERVE};
pub use controller::{ControlError, Controller, Output, Reference, Space};
pub use independent::IndependentJoint;
pub use limits::{box_centre, Dynamics, Limits, TorqueBox, Violation, ViolationKind, CENTRE_SHARE};
pub use record::Record;
pub use simulator::{simulate, Plant, SimError, SimOptions};
pub use trajectory::Trajectory;
