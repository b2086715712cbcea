//! The URDFs of real arms this crate is checked on (against Pinocchio, `tests/pinocchio`),
//! as text, for programs that must run without the repository beside them (`oaca paper`).
//! Copied unchanged from `example-robot-data`: `tests/urdf/README.md` gives their origin
//! and licenses.

/// The UR5 (`tests/urdf/ur5_robot.urdf`, BSD).
pub const UR5_URDF: &str = include_str!("../tests/urdf/ur5_robot.urdf");

/// The Franka Emika Panda (`tests/urdf/panda.urdf`, Apache-2.0).
pub const PANDA_URDF: &str = include_str!("../tests/urdf/panda.urdf");
