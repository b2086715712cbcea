//! Loading the test URDFs: sizes, joint order, fixed-joint merging, limits, dynamics
//! elements, mimic joints; the prismatic joint's gravity force.

use crate::common::{load, urdf_path};
use oaca_dynamics::*;
use oaca_robot::GRAVITY;

#[test]
fn real_robots_load_with_pinocchio_sizes() {
    let ur5 = load("ur5_robot.urdf");
    assert_eq!(ur5.nv(), 6);
    assert_eq!(ur5.nq(), 6);
    assert_eq!(
        ur5.joint_names(),
        [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint"
        ]
    );
    assert_eq!(ur5.links()[ur5.last_link()].name, "tool0");
    assert_eq!(ur5.joints()[0].limits.effort, 150.0);
    assert_eq!(ur5.joints()[5].limits.velocity, 3.2);

    let panda = load("panda.urdf");
    assert_eq!(
        panda.nv(),
        9,
        "7 arm joints and 2 finger joints, the mimic one independent"
    );
    let j2 = &panda.joints()[panda.find_joint("panda_finger_joint2").unwrap()];
    assert_eq!(j2.kind, JointType::Prismatic);
    let mimic = j2.mimic.as_ref().expect("mimic element kept");
    assert_eq!(
        (mimic.joint.as_str(), mimic.multiplier, mimic.offset),
        ("panda_finger_joint1", 1.0, 0.0)
    );
    assert_eq!(panda.joints()[0].damping, 0.003);
    assert_eq!(panda.links()[panda.last_link()].name, "panda_hand_tcp");
    let total: f64 = panda
        .links()
        .iter()
        .skip(1)
        .map(|l| l.inertia().mass())
        .sum();
    assert!(
        (panda.total_mass() - total).abs() < 1e-12,
        "every link but the base link0 moves"
    );
}

#[test]
fn loading_from_a_string_equals_loading_the_file() {
    let xml = std::fs::read_to_string(urdf_path("three_dof.urdf")).unwrap();
    let a = Model::from_urdf_str(&xml).unwrap();
    let b = load("three_dof.urdf");
    let mut da = Data::new(&a);
    let mut db = Data::new(&b);
    let q = [0.1, 0.2, 0.3];
    assert_eq!(crba(&a, &mut da, &q), crba(&b, &mut db, &q));
}

#[test]
fn joint_types_limits_and_dynamics_are_read() {
    let m = load("three_dof.urdf");
    let kinds: Vec<JointType> = m.joints().iter().map(|j| j.kind).collect();
    assert_eq!(
        kinds,
        [
            JointType::Revolute,
            JointType::Revolute,
            JointType::Continuous
        ]
    );
    let elbow = &m.joints()[2];
    assert_eq!(
        (elbow.limits.lower, elbow.limits.upper),
        (f64::NEG_INFINITY, f64::INFINITY)
    );
    assert_eq!((elbow.damping, elbow.friction), (0.3, 0.0));
    assert!((elbow.axis - nalgebra::Vector3::new(0.0, 0.6, 0.8)).norm() < 1e-15);
    let yaw = &m.joints()[0];
    assert_eq!(
        (
            yaw.limits.lower,
            yaw.limits.upper,
            yaw.limits.velocity,
            yaw.limits.effort
        ),
        (-2.9, 2.9, 2.0, 100.0)
    );
    assert_eq!((yaw.damping, yaw.friction), (0.5, 0.1));
    assert_eq!(m.joints()[1].axis, nalgebra::Vector3::new(0.0, -1.0, 0.0));
    // The welded tool is carried by the elbow's body; the base link's mass is not counted.
    let tool = &m.links()[m.find_link("tool").unwrap()];
    assert_eq!(tool.joint, Some(2));
    assert_eq!(tool.parent_joint_name.as_deref(), Some("tool_mount"));
    assert!((m.body_inertia(2).mass() - 2.5).abs() < 1e-15);
    assert!((m.total_mass() - 9.5).abs() < 1e-12);
}

#[test]
fn fixed_joints_merge_inertia_into_the_parent_body() {
    let m = load("two_link.urdf");
    assert_eq!(m.nv(), 2);
    assert_eq!(m.joint_names(), ["theta1", "theta2"]);
    assert_eq!(m.body_inertia(0).mass(), 55.0, "link 1 and motor 2");
    assert_eq!(m.body_inertia(1).mass(), 50.0);
    // Link 1 + motor 2 about joint 1: I_l1 + m_l1 l1² + I_m2 + m_m2 a1².
    let i = m.body_inertia(0).inertia_about_origin();
    assert!((i[(2, 2)] - (10.0 + 12.5 + 0.01 + 5.0)).abs() < 1e-12);
    let links: Vec<(&str, Option<usize>)> = m
        .links()
        .iter()
        .map(|l| (l.name.as_str(), l.joint))
        .collect();
    assert_eq!(
        links,
        [
            ("base", None),
            ("link1", Some(0)),
            ("motor2", Some(0)),
            ("link2", Some(1)),
            ("tip", Some(1))
        ]
    );
}

#[test]
fn branched_tree_is_numbered_depth_first() {
    let by_name = load("branched.urdf");
    assert_eq!(
        by_name.joint_names(),
        [
            "b_mast",
            "waist",
            "a_right_shoulder",
            "a_right_slide",
            "z_left_shoulder",
            "z_left_elbow"
        ]
    );
    let parents: Vec<Option<usize>> = (0..6).map(|j| by_name.parent_joint(j)).collect();
    assert_eq!(parents, [None, None, Some(1), Some(2), Some(1), Some(4)]);

    let options = UrdfOptions {
        child_order: ChildOrder::Document,
    };
    let by_doc = Model::from_urdf_file_with(urdf_path("branched.urdf"), &options).unwrap();
    assert_eq!(
        by_doc.joint_names(),
        [
            "waist",
            "z_left_shoulder",
            "z_left_elbow",
            "a_right_shoulder",
            "a_right_slide",
            "b_mast"
        ]
    );
    let parents: Vec<Option<usize>> = (0..6).map(|j| by_doc.parent_joint(j)).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(0), Some(3), None]);
    // Links too are depth-first; the head is welded to the torso.
    let names: Vec<&str> = by_doc.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "base",
            "torso",
            "left_upper",
            "left_fore",
            "head",
            "right_upper",
            "right_fore",
            "mast"
        ]
    );
    assert_eq!(by_doc.links()[4].joint, Some(0));

    // The same robot either way: M is the same up to the permutation.
    let perm = [5usize, 0, 3, 4, 1, 2]; // by_name index → by_doc index
    let q_name = [0.1, 0.2, 0.3, 0.05, -0.4, 0.6];
    let mut q_doc = [0.0; 6];
    for (i, &p) in perm.iter().enumerate() {
        q_doc[p] = q_name[i];
    }
    let mut d1 = Data::new(&by_name);
    let mut d2 = Data::new(&by_doc);
    let m1 = crba(&by_name, &mut d1, &q_name).clone();
    let m2 = crba(&by_doc, &mut d2, &q_doc).clone();
    for i in 0..6 {
        for j in 0..6 {
            assert!((m1[(i, j)] - m2[(perm[i], perm[j])]).abs() < 1e-13);
        }
    }
}

#[test]
fn prismatic_lift_holds_the_total_weight() {
    let m = load("prismatic.urdf");
    let mut data = Data::new(&m);
    for q in [[0.0, 0.0], [0.4, 1.0], [0.9, -2.5]] {
        let g = gravity_torque(&m, &mut data, &q);
        assert!((g[0] - 3.5 * GRAVITY).abs() < 1e-12, "lift force {}", g[0]);
        // The pendulum: m g l sin(θ) about x, COM at (0, 0, -0.3) in its frame.
        assert!(
            (g[1] - 1.0 * GRAVITY * 0.3 * q[1].sin()).abs() < 1e-12,
            "swing torque {}",
            g[1]
        );
    }
    // A vertical prismatic joint sees the total mass as its inertia.
    let b = crba(&m, &mut data, &[0.3, 0.7]);
    assert!((b[(0, 0)] - 3.5).abs() < 1e-12);
}
