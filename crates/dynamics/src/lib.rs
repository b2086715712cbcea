//! Rigid-body dynamics of serial and tree robots loaded from URDF.
//!
//! The layout follows Pinocchio: a [`Model`] describes the robot and does not change
//! during a computation; a [`Data`] is the workspace, allocated once by
//! [`Data::new`]; every algorithm is a free function over both that allocates nothing:
//!
//! | function | computes | writes |
//! | --- | --- | --- |
//! | [`rnea`] | `τ = M(q) q̈ + C(q, v) v + g(q)` | `data.tau` |
//! | [`crba`] | `M(q)`, full and symmetric | `data.m` |
//! | [`aba`] | `q̈ = M⁻¹ (τ − C v − g)` | `data.qdd` |
//! | [`gravity_torque`], [`coriolis`], [`bias`] | `g`, `C v`, `C v + g` | `data.g`, `data.cv`, `data.nle` |
//! | [`forward_kinematics`], [`link_pose`], [`point_position`] | body and link placements | `data.o_m_i` |
//! | [`frame_jacobian`], [`frame_jacobian_dot_v`] | `J` and `J̇ v` of a link point | `data.jacobian` |
//! | [`kinetic_energy`], [`potential_energy`] | energies | |
//!
//! `M` includes the joint armature (`k_r² I_m`) and, where set with
//! [`Model::set_rotor`], the exact gyroscopic coupling of a geared rotor; damping and
//! friction from `<dynamics>` are kept in the model but not applied.
//!
//! Argument lengths are checked with `debug_assert!` only; [`checked`] has the same
//! functions returning a [`SizeError`]. [`UrdfRobot`] puts a model behind the project's
//! [`oaca_robot::Robot`] trait. [`robots`] carries the UR5 and Panda URDFs as text.
//!
//! Internally each body frame has its `z` axis along its joint axis; see [`model`].
//!
//! ```
//! use oaca_dynamics::{aba, crba, rnea, Data, Model, DEFAULT_GRAVITY};
//!
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="bob">
//!     <inertial><origin xyz="0 0 -1"/><mass value="2"/>
//!       <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>
//!   </link>
//!   <joint name="hinge" type="continuous">
//!     <parent link="base"/><child link="bob"/><axis xyz="1 0 0"/>
//!   </joint>
//! </robot>"#;
//! let model = Model::from_urdf_str(urdf).unwrap();
//! let mut data = Data::new(&model);
//! let q = [0.5];
//! let m = crba(&model, &mut data, &q)[(0, 0)]; // m l² = 2
//! assert!((m - 2.0).abs() < 1e-12);
//! let g = -DEFAULT_GRAVITY.z; // 9.81
//! let tau = rnea(&model, &mut data, &q, &[0.0], &[0.0])[0]; // m g l sin q
//! assert!((tau - 2.0 * g * q[0].sin()).abs() < 1e-12);
//! let qdd = aba(&model, &mut data, &q, &[0.0], &[0.0])[0];
//! assert!((qdd + g * q[0].sin()).abs() < 1e-12);
//! ```

mod aba;
mod bias;
pub mod checked;
mod crba;
mod data;
mod energy;
mod error;
mod jacobian;
mod joint;
mod kinematics;
pub mod model;
mod rnea;
mod robot;
pub mod robots;
pub mod spatial;
mod urdf;

pub use aba::aba;
pub use bias::{bias, coriolis, gravity_torque};
pub use crba::crba;
pub use data::Data;
pub use energy::{kinetic_energy, potential_energy};
pub use error::{ModelError, SizeError};
pub use jacobian::{frame_jacobian, frame_jacobian_dot_v};
pub use kinematics::{forward_kinematics, link_placement, link_pose, point_position};
pub use model::{
    ChildOrder, Joint, JointLimits, JointType, Link, Mimic, Model, UrdfOptions, DEFAULT_GRAVITY,
};
pub use rnea::rnea;
pub use robot::UrdfRobot;
pub use spatial::{Force, Inertia, Motion, Se3};
