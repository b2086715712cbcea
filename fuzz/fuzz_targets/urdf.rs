//! Fuzzes the URDF loader, `Model::from_urdf_str`, with arbitrary text, and evaluates
//! every model it accepts.
//!
//! Input: the bytes as UTF-8; inputs that are not valid UTF-8 are skipped. Asserts that
//! loading never panics, and that for an accepted model `UrdfRobot`'s inverse dynamics
//! (RNEA), mass matrix (CRBA), forward dynamics (ABA) and tool Jacobian at
//! `q = v = a = τ = 0` never panic either. Finite output is not asserted: the loader
//! checks that every number is finite, not that products of them are, so finite
//! extremes such as a mass of 1e200 at 1e200 m give NaN (see README.md).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nalgebra::DMatrix;
use oaca_dynamics::{Model, UrdfRobot};
use oaca_robot::Robot;
use std::hint::black_box;

fuzz_target!(|data: &[u8]| {
    let Ok(xml) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(model) = Model::from_urdf_str(xml) else {
        return;
    };
    let mut robot = UrdfRobot::new(model);
    let n = robot.dof();
    let zero = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut b = DMatrix::zeros(n, n);
    let mut jac = DMatrix::zeros(robot.task_dim(), n);
    robot.inverse_dynamics(&zero, &zero, &zero, &mut out);
    black_box(&out);
    robot.mass_matrix(&zero, &mut b);
    black_box(&b);
    robot.forward_dynamics(&zero, &zero, &zero, &mut out);
    black_box(&out);
    robot.tool_jacobian(&zero, &mut jac);
    black_box(&jac);
});
