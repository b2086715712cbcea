//! Parameter overrides for model-mismatch studies.

use crate::common::{load, rel_err};
use nalgebra::{Matrix3, Vector3};
use oaca_dynamics::*;
use oaca_robot::{TwoLinkArm, TwoLinkParams, GRAVITY};

fn two_link() -> Model {
    let mut m = load("two_link.urdf");
    m.set_gravity(Vector3::new(0.0, -GRAVITY, 0.0)).unwrap();
    m.set_armature(0, 100.0).unwrap();
    m.set_rotor(1, 0.01, 100.0).unwrap();
    m
}

#[test]
fn tip_payload_matches_the_closed_form() {
    let mut model = two_link();
    model
        .add_payload("tip", Inertia::point_mass(7.0, Vector3::zeros()))
        .unwrap();
    let mut arm = TwoLinkArm::new(TwoLinkParams::default().with_tip_payload(7.0));
    let mut data = Data::new(&model);
    let q = [0.7, -0.3];
    let b = crba(&model, &mut data, &q).clone();
    let bc = arm.b(&q);
    for i in 0..2 {
        for j in 0..2 {
            assert!(
                (b[(i, j)] - bc[(i, j)]).abs() < 1e-10,
                "B[{i},{j}] {} vs {}",
                b[(i, j)],
                bc[(i, j)]
            );
        }
    }
    let mut g = [0.0; 2];
    oaca_robot::Robot::gravity(&mut arm, &q, &mut g);
    assert!(rel_err(gravity_torque(&model, &mut data, &q).as_slice(), &g) < 1e-12);
    assert!((model.total_mass() - 112.0).abs() < 1e-12);
    // A payload with its own inertia at an offset, then removed.
    model
        .add_payload(
            "link2",
            Inertia::new(2.0, Vector3::new(0.2, 0.1, 0.0), Matrix3::identity() * 0.01),
        )
        .unwrap();
    assert!((model.total_mass() - 114.0).abs() < 1e-12);
    assert_eq!(
        model.links()[model.find_link("link2").unwrap()]
            .payload()
            .mass(),
        2.0
    );
    model.clear_payload("tip").unwrap();
    model.clear_payload("link2").unwrap();
    assert!((model.total_mass() - 105.0).abs() < 1e-12);
}

#[test]
fn link_mass_com_and_inertia_overrides() {
    let mut model = load("three_dof.urdf");
    let original = model.link_inertia("forearm").unwrap();
    model.scale_link_mass("forearm", 1.5).unwrap();
    let scaled = model.link_inertia("forearm").unwrap();
    assert!((scaled.mass() - 3.0).abs() < 1e-15);
    assert!((scaled.com() - original.com()).norm() < 1e-15);
    assert!(
        (scaled.inertia_about_com() - original.inertia_about_com() * 1.5)
            .abs()
            .max()
            < 1e-15
    );
    model.set_link_mass("forearm", 2.0).unwrap();
    let back = model.link_inertia("forearm").unwrap();
    assert!(
        (back.inertia_about_com() - original.inertia_about_com() * 1.5)
            .abs()
            .max()
            < 1e-15
    );
    model
        .set_link_com("forearm", Vector3::new(0.1, 0.0, 0.0))
        .unwrap();
    assert!(
        (model.link_inertia("forearm").unwrap().com() - Vector3::new(0.1, 0.0, 0.0)).norm() < 1e-15
    );
    let i = Matrix3::new(0.01, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0, 0.025);
    model.set_link_rotational_inertia("forearm", i).unwrap();
    assert!(
        (model.link_inertia("forearm").unwrap().inertia_about_com() - i)
            .abs()
            .max()
            < 1e-15
    );
    // The merged body follows: forearm (2 kg) + tool (0.5 kg).
    assert!((model.body_inertia(2).mass() - 2.5).abs() < 1e-15);
    model.set_link_inertia("forearm", original).unwrap();
    let fresh = load("three_dof.urdf");
    let (mut d0, mut d1) = (Data::new(&model), Data::new(&fresh));
    let q = [0.3, 0.2, 0.1];
    assert!(
        (crba(&model, &mut d0, &q) - crba(&fresh, &mut d1, &q))
            .abs()
            .max()
            < 1e-14
    );
}

#[test]
fn scaling_every_link_scales_the_dynamics() {
    let mut model = load("ur5_robot.urdf");
    let fresh = model.clone();
    let names: Vec<String> = model.links().iter().map(|l| l.name.clone()).collect();
    for n in &names {
        model.scale_link_mass(n, 2.0).unwrap();
    }
    let (mut d0, mut d1) = (Data::new(&model), Data::new(&fresh));
    let (q, v, a) = ([0.1, -0.5, 1.0, 0.3, -0.2, 0.7], [0.5; 6], [-1.0; 6]);
    let t0 = rnea(&model, &mut d0, &q, &v, &a).clone();
    let t1 = rnea(&fresh, &mut d1, &q, &v, &a).clone();
    assert!(rel_err(t0.as_slice(), (t1 * 2.0).as_slice()) < 1e-13);
}

#[test]
fn gravity_can_be_set() {
    let mut model = load("three_dof.urdf");
    let mut data = Data::new(&model);
    let q = [0.3, -0.4, 1.2];
    let g0 = gravity_torque(&model, &mut data, &q).clone();
    model.set_gravity(2.0 * DEFAULT_GRAVITY).unwrap();
    assert!(
        rel_err(
            gravity_torque(&model, &mut data, &q).as_slice(),
            (&g0 * 2.0).as_slice()
        ) < 1e-13
    );
    model.set_gravity(Vector3::zeros()).unwrap();
    assert_eq!(gravity_torque(&model, &mut data, &q).abs().max(), 0.0);
    assert!(model.set_gravity(Vector3::new(0.0, f64::NAN, 0.0)).is_err());
}

#[test]
fn bad_overrides_are_errors_and_change_nothing() {
    let mut model = load("three_dof.urdf");
    let before = model.link_inertia("forearm").unwrap();
    assert_eq!(
        model.set_link_mass("nope", 1.0).unwrap_err().to_string(),
        r#"no link named "nope""#
    );
    assert_eq!(
        model
            .add_payload("nope", Inertia::point_mass(1.0, Vector3::zeros()))
            .unwrap_err(),
        ModelError::UnknownLink("nope".into())
    );
    assert_eq!(
        model
            .set_link_mass("forearm", -1.0)
            .unwrap_err()
            .to_string(),
        r#"link "forearm": mass -1 is negative"#
    );
    assert!(model.set_link_mass("forearm", f64::NAN).is_err());
    assert!(model
        .add_payload("tool", Inertia::point_mass(-3.0, Vector3::zeros()))
        .is_err());
    let bad = Matrix3::new(0.01, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.05);
    assert!(model
        .set_link_rotational_inertia("forearm", bad)
        .unwrap_err()
        .to_string()
        .contains("triangle"));
    let asym = Matrix3::new(0.01, 0.001, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.01);
    assert!(model
        .set_link_rotational_inertia("forearm", asym)
        .unwrap_err()
        .to_string()
        .contains("symmetric"));
    assert!(model
        .set_link_com("forearm", Vector3::new(f64::INFINITY, 0.0, 0.0))
        .is_err());
    assert_eq!(model.link_inertia("forearm").unwrap(), before);
    assert_eq!(
        model.set_armature(3, 1.0).unwrap_err(),
        ModelError::JointIndex { index: 3, nv: 3 }
    );
    assert_eq!(
        model.set_armature(0, -1.0).unwrap_err().to_string(),
        r#"joint "yaw": armature -1 is negative"#
    );
    assert!(model.set_rotor(1, 0.01, f64::NAN).is_err());
    assert_eq!(
        model.find_joint("nope").unwrap_err().to_string(),
        r#"no moving joint named "nope""#
    );
}

#[test]
fn checked_api_reports_sizes() {
    let model = load("three_dof.urdf");
    let mut data = Data::new(&model);
    let e = checked::rnea(&model, &mut data, &[0.0; 3], &[0.0; 2], &[0.0; 3]).unwrap_err();
    assert_eq!(e.to_string(), "v has length 2, expected 3");
    assert!(checked::aba(&model, &mut data, &[0.0; 3], &[0.0; 3], &[0.0; 4]).is_err());
    assert!(checked::crba(&model, &mut data, &[0.0; 3]).is_ok());
    let other = load("ur5_robot.urdf");
    let mut wrong = Data::new(&other);
    assert!(checked::gravity_torque(&model, &mut wrong, &[0.0; 3]).is_err());
    assert!(checked::bias(&model, &mut data, &[0.0; 3], &[0.0; 3]).is_ok());
    assert!(checked::coriolis(&model, &mut data, &[0.0; 3], &[0.0; 1]).is_err());
}
