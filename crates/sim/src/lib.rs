//! The simulated robot, the sampled-data loop, its record, and reference trajectories.
//!
//! * [`Plant::step`] is the plant's transition, one RK4 step of its timestep; [`simulate`]
//!   runs any [`Controller`](oaca_controller::Controller) on it, holds each torque for one
//!   control period over those steps and records every sample beside them ([`Record`]).
//!   The plant keeps the robot's limits: it clips the torque and watches every excursion
//!   ([`Violation`]).
//! * [`trajectory`]: the references, from waypoints, the article's ellipse, the two-link
//!   arm's joint path of a tip path, and Ruckig's time-optimal shaping.

mod error;
mod plant;
mod record;
mod shaped;
mod simulate;
pub mod trajectory;
mod watch;

pub use error::{Halt, SetupError};
pub use plant::{PeriodError, Plant, State, DEFAULT_SUBSTEPS, MAX_SUBSTEPS};
pub use record::{Record, Target};
pub use simulate::{samples, simulate, Run, SimOptions, MAX_VALUES};
pub use trajectory::Trajectory;
pub use watch::{Violation, ViolationKind};
