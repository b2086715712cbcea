//! The Robot-trait adapter.

use crate::common::{load, urdf_path};
use nalgebra::{DMatrix, Vector3};
use oaca_dynamics::*;
use oaca_robot::Robot;

#[test]
fn adapter_reports_sizes_names_and_tool() {
    let robot = UrdfRobot::from_urdf_file(urdf_path("panda.urdf")).unwrap();
    assert_eq!(robot.dof(), 9);
    assert_eq!(robot.task_dim(), 3);
    assert_eq!(robot.joint_names()[0], "panda_joint1");
    assert_eq!(robot.joint_names().len(), 9);
    assert_eq!(robot.tool_link(), "panda_hand_tcp");
    let e = UrdfRobot::new(load("panda.urdf"))
        .with_tool("nope", Vector3::zeros())
        .unwrap_err();
    assert_eq!(e.to_string(), r#"no link named "nope""#);
    assert!(UrdfRobot::new(load("panda.urdf"))
        .with_tool("panda_link7", Vector3::new(f64::NAN, 0.0, 0.0))
        .is_err());
    fn is_send<T: Send>() {}
    is_send::<UrdfRobot>();
}

#[test]
fn adapter_matches_the_free_functions() {
    let offset = Vector3::new(0.0, 0.0, 0.1);
    let mut robot = UrdfRobot::new(load("ur5_robot.urdf"))
        .with_tool("wrist_3_link", offset)
        .unwrap();
    assert_eq!(robot.tool_offset(), offset);
    let model = load("ur5_robot.urdf");
    let mut data = Data::new(&model);
    let q = [0.3, -1.2, 1.5, -0.4, 0.8, 2.0];
    let v = [0.5, -0.3, 0.2, 1.0, -0.7, 0.1];
    let a = [1.0, 0.5, -0.5, 0.2, 0.3, -1.0];
    let mut out = [0.0; 6];
    robot.inverse_dynamics(&q, &v, &a, &mut out);
    assert_eq!(&out, rnea(&model, &mut data, &q, &v, &a).as_slice());
    robot.forward_dynamics(&q, &v, &out.clone(), &mut out);
    for (x, y) in out.iter().zip(&a) {
        assert!((x - y).abs() < 1e-9);
    }
    let mut b = DMatrix::zeros(6, 6);
    robot.mass_matrix(&q, &mut b);
    assert_eq!(&b, crba(&model, &mut data, &q));
    robot.bias(&q, &v, &mut out);
    assert_eq!(&out, bias(&model, &mut data, &q, &v).as_slice());
    robot.gravity(&q, &mut out);
    assert_eq!(&out, gravity_torque(&model, &mut data, &q).as_slice());
    let link = model.find_link("wrist_3_link").unwrap();
    let mut x = [0.0; 3];
    robot.tool_position(&q, &mut x);
    let p = point_position(&model, &mut data, &q, link, &offset);
    assert_eq!(&x, p.as_slice());
    let mut j = DMatrix::zeros(3, 6);
    robot.tool_jacobian(&q, &mut j);
    assert_eq!(
        j,
        frame_jacobian(&model, &mut data, &q, link, &offset).rows(0, 3)
    );
    robot.tool_jacobian_dot_v(&q, &v, &mut x);
    assert_eq!(
        &x,
        &frame_jacobian_dot_v(&model, &mut data, &q, &v, link, &offset).as_slice()[..3]
    );
    // Overrides through model_mut keep the workspace valid.
    robot
        .model_mut()
        .add_payload("wrist_3_link", Inertia::point_mass(1.0, offset))
        .unwrap();
    robot.gravity(&q, &mut out);
    assert_ne!(&out, gravity_torque(&model, &mut data, &q).as_slice());
    assert_eq!(robot.data().nv(), 6);
}

#[test]
fn a_robot_without_moving_joints_works() {
    let xml = r#"<robot name="statue"><link name="base"/><link name="head">
        <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="neck" type="fixed"><parent link="base"/><child link="head"/><origin xyz="0 0 1"/></joint></robot>"#;
    let model = Model::from_urdf_str(xml).unwrap();
    assert_eq!(model.nv(), 0);
    let mut data = Data::new(&model);
    assert_eq!(rnea(&model, &mut data, &[], &[], &[]).len(), 0);
    assert_eq!(crba(&model, &mut data, &[]).len(), 0);
    assert_eq!(aba(&model, &mut data, &[], &[], &[]).len(), 0);
    let head = model.find_link("head").unwrap();
    assert_eq!(
        link_pose(&model, &mut data, &[], head).trans,
        Vector3::new(0.0, 0.0, 1.0)
    );
    let mut robot = UrdfRobot::new(model);
    let mut x = [0.0; 3];
    robot.tool_position(&[], &mut x);
    assert_eq!(x, [0.0, 0.0, 1.0]);
}
