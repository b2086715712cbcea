//! Agreement with Pinocchio 4.1 on reference values it computed (see
//! ../pinocchio/generate.py): RNEA, CRBA, ABA, g, bias, link pose, Jacobian, J̇ v.

#[path = "../pinocchio/reference.rs"]
mod reference;

use crate::common::{load, rel_err};
use nalgebra::Vector3;
use oaca_dynamics::*;

#[test]
fn matches_pinocchio_on_all_reference_robots() {
    for robot in reference::ROBOTS {
        let model = load(robot.file);
        assert_eq!(
            model.joint_names(),
            robot.joints,
            "{}: joint order",
            robot.file
        );
        let mut data = Data::new(&model);
        let nv = model.nv();
        let link = model.find_link(robot.link).unwrap();
        let point = Vector3::from(robot.point);
        for (k, c) in robot.cases.iter().enumerate() {
            let ctx = format!("{} case {k}", robot.file);
            let tol = 1e-11;
            let e = rel_err(rnea(&model, &mut data, c.q, c.v, c.a).as_slice(), c.rnea);
            assert!(e < tol, "{ctx}: rnea error {e:e}");
            let m = crba(&model, &mut data, c.q).transpose(); // row-major reference
            let e = rel_err(m.as_slice(), c.m);
            assert!(e < tol, "{ctx}: crba error {e:e}");
            let e = rel_err(aba(&model, &mut data, c.q, c.v, c.tau).as_slice(), c.aba);
            assert!(e < 1e-9, "{ctx}: aba error {e:e}");
            let e = rel_err(gravity_torque(&model, &mut data, c.q).as_slice(), c.g);
            assert!(e < tol, "{ctx}: gravity error {e:e}");
            let e = rel_err(bias(&model, &mut data, c.q, c.v).as_slice(), c.nle);
            assert!(e < tol, "{ctx}: bias error {e:e}");
            let pose = link_pose(&model, &mut data, c.q, link);
            let mut p = pose.rot.transpose().as_slice().to_vec(); // row-major
            p.extend_from_slice(pose.trans.as_slice());
            let e = rel_err(&p, c.pose);
            assert!(e < tol, "{ctx}: pose error {e:e}");
            let j = frame_jacobian(&model, &mut data, c.q, link, &point).transpose();
            assert_eq!(j.len(), 6 * nv);
            let e = rel_err(j.as_slice(), c.jacobian);
            assert!(e < tol, "{ctx}: jacobian error {e:e}");
            let jdv = frame_jacobian_dot_v(&model, &mut data, c.q, c.v, link, &point);
            let e = rel_err(jdv.as_slice(), c.jdot_v);
            assert!(e < tol, "{ctx}: jdot_v error {e:e}");
        }
    }
}
