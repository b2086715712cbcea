//! Nothing allocates after `Data::new`: a counting global allocator (per thread) around
//! every algorithm and the Robot adapter.

use crate::common::{load, ALL};
use nalgebra::{DMatrix, Vector3};
use oaca_dynamics::*;
use oaca_robot::Robot;
use oaca_testkit::allocations;

#[test]
fn algorithms_do_not_allocate() {
    let start = allocations();
    drop(std::hint::black_box(vec![1u8; 3]));
    assert_eq!(allocations(), start + 1, "the counter counts");
    for file in ALL {
        let mut model = load(file);
        for j in 0..model.nv() {
            model.set_rotor(j, 1e-3, 50.0).unwrap();
        }
        let nv = model.nv();
        let mut data = Data::new(&model);
        let q: Vec<f64> = (0..nv).map(|k| 0.1 * k as f64 - 0.2).collect();
        let v: Vec<f64> = (0..nv).map(|k| 0.3 - 0.05 * k as f64).collect();
        let a = vec![0.5; nv];
        let link = model.last_link();
        let p = Vector3::new(0.01, 0.02, 0.03);
        let mut robot = UrdfRobot::new(model.clone());
        let mut out = vec![0.0; nv];
        let mut b = DMatrix::zeros(nv, nv);
        let mut j = DMatrix::zeros(3, nv);
        let mut x = [0.0; 3];
        let before = allocations();
        for _ in 0..3 {
            rnea(&model, &mut data, &q, &v, &a);
            crba(&model, &mut data, &q);
            aba(&model, &mut data, &q, &v, &a);
            gravity_torque(&model, &mut data, &q);
            coriolis(&model, &mut data, &q, &v);
            bias(&model, &mut data, &q, &v);
            forward_kinematics(&model, &mut data, &q);
            link_pose(&model, &mut data, &q, link);
            frame_jacobian(&model, &mut data, &q, link, &p);
            frame_jacobian_dot_v(&model, &mut data, &q, &v, link, &p);
            kinetic_energy(&model, &mut data, &q, &v);
            potential_energy(&model, &mut data, &q);
            robot.inverse_dynamics(&q, &v, &a, &mut out);
            robot.mass_matrix(&q, &mut b);
            robot.bias(&q, &v, &mut out);
            robot.gravity(&q, &mut out);
            robot.forward_dynamics(&q, &v, &a, &mut out);
            robot.tool_position(&q, &mut x);
            robot.tool_jacobian(&q, &mut j);
            robot.tool_jacobian_dot_v(&q, &v, &mut x);
        }
        assert_eq!(allocations() - before, 0, "{file}: allocated");
    }
}
