//! The general engine against the paper's closed-form two-link arm (`docs/paper.md` §7, Siciliano
//! eq. 7.82), on tests/urdf/two_link.urdf. See docs/dynamics.md for the rotor coupling.

use crate::common::{load, seeded, uniform};
use nalgebra::{DMatrix, Vector3};
use oaca_dynamics::*;
use oaca_robot::{Robot, TwoLinkArm, TwoLinkParams};

/// The URDF with gravity along −y and the reflected rotor inertias as armature.
fn armature_model() -> Model {
    let p = TwoLinkParams::default();
    let mut m = load("two_link.urdf");
    m.set_gravity(Vector3::new(0.0, -p.g, 0.0)).unwrap();
    m.set_armature(0, p.k_r1 * p.k_r1 * p.i_m1).unwrap();
    m.set_armature(1, p.k_r2 * p.k_r2 * p.i_m2).unwrap();
    m
}

/// The same with motor 2 as a geared rotor on link 1: exact.
fn rotor_model() -> Model {
    let p = TwoLinkParams::default();
    let mut m = armature_model();
    m.set_rotor(1, p.i_m2, p.k_r2).unwrap();
    m
}

fn states() -> Vec<([f64; 2], [f64; 2], [f64; 2])> {
    let mut rng = seeded(2);
    let mut r = || uniform(&mut rng, -3.0, 3.0);
    (0..50)
        .map(|_| ([r(), r()], [r(), r()], [r(), r()]))
        .collect()
}

#[test]
fn armature_model_differs_from_the_closed_form_by_k_r2_i_m2_in_b12_only() {
    let p = TwoLinkParams::default();
    let coupling = p.k_r2 * p.i_m2;
    assert_eq!(coupling, 1.0);
    let model = armature_model();
    let mut data = Data::new(&model);
    let arm = TwoLinkArm::default();
    for (q, v, a) in states() {
        let b = crba(&model, &mut data, &q).clone();
        let bc = arm.b(&q);
        assert!(
            (b[(0, 0)] - bc[(0, 0)]).abs() < 1e-10,
            "b11 (I_m2 comes from the motor link's izz)"
        );
        assert!((b[(1, 1)] - bc[(1, 1)]).abs() < 1e-10, "b22");
        assert!(
            (b[(0, 1)] - (bc[(0, 1)] - coupling)).abs() < 1e-10,
            "b12 lacks exactly k_r2 I_m2"
        );
        assert!((b[(1, 0)] - (bc[(1, 0)] - coupling)).abs() < 1e-10);
        // The missing term is constant: no Coriolis or gravity difference.
        let cv = coriolis(&model, &mut data, &q, &v).clone();
        let cvc = arm.coriolis(&q, &v);
        assert!(
            (cv[0] - cvc.x).abs() < 1e-10 && (cv[1] - cvc.y).abs() < 1e-10,
            "C v"
        );
        let g = gravity_torque(&model, &mut data, &q).clone();
        let gc = arm.g(&q);
        assert!(
            (g[0] - gc.x).abs() < 1e-10 && (g[1] - gc.y).abs() < 1e-10,
            "g"
        );
        // τ differs by k_r2 I_m2 (q̈2, q̈1).
        let tau = rnea(&model, &mut data, &q, &v, &a).clone();
        let mut tc = [0.0; 2];
        TwoLinkArm::default().inverse_dynamics(&q, &v, &a, &mut tc);
        assert!((tau[0] - (tc[0] - coupling * a[1])).abs() < 1e-9);
        assert!((tau[1] - (tc[1] - coupling * a[0])).abs() < 1e-9);
    }
}

#[test]
fn rotor_model_equals_the_closed_form() {
    let model = rotor_model();
    let mut robot = UrdfRobot::new(model);
    assert_eq!(robot.tool_link(), "tip");
    let mut arm = TwoLinkArm::default();
    assert_eq!(robot.joint_names(), arm.joint_names());
    let (mut b, mut bc) = (DMatrix::zeros(2, 2), DMatrix::zeros(2, 2));
    let (mut j, mut jc) = (DMatrix::zeros(3, 2), DMatrix::zeros(2, 2));
    for (q, v, a) in states() {
        let close = |x: &[f64], y: &[f64], what: &str| {
            for (p, r) in x.iter().zip(y) {
                assert!(
                    (p - r).abs() < 1e-10 * (1.0 + r.abs()),
                    "{what}: {x:?} vs {y:?} at q = {q:?}"
                );
            }
        };
        let (mut t, mut tc) = ([0.0; 2], [0.0; 2]);
        robot.inverse_dynamics(&q, &v, &a, &mut t);
        arm.inverse_dynamics(&q, &v, &a, &mut tc);
        close(&t, &tc, "inverse dynamics");
        robot.mass_matrix(&q, &mut b);
        arm.mass_matrix(&q, &mut bc);
        close(b.as_slice(), bc.as_slice(), "B");
        let c2 = q[1].cos();
        close(
            b.as_slice(),
            &[
                200.01 + 50.0 * c2,
                23.5 + 25.0 * c2,
                23.5 + 25.0 * c2,
                122.5,
            ],
            "Table I numbers",
        );
        robot.bias(&q, &v, &mut t);
        arm.bias(&q, &v, &mut tc);
        close(&t, &tc, "bias");
        robot.gravity(&q, &mut t);
        arm.gravity(&q, &mut tc);
        close(&t, &tc, "gravity");
        close(
            &t,
            &[
                784.8 * q[0].cos() + 245.25 * (q[0] + q[1]).cos(),
                245.25 * (q[0] + q[1]).cos(),
            ],
            "g numbers",
        );
        robot.forward_dynamics(&q, &v, &a, &mut t);
        arm.forward_dynamics(&q, &v, &a, &mut tc);
        close(&t, &tc, "forward dynamics");
        let (mut x, mut xc) = ([0.0; 3], [0.0; 2]);
        robot.tool_position(&q, &mut x);
        arm.tool_position(&q, &mut xc);
        close(&x, &[xc[0], xc[1], 0.0], "tool position");
        robot.tool_jacobian(&q, &mut j);
        arm.tool_jacobian(&q, &mut jc);
        for c in 0..2 {
            close(
                &[j[(0, c)], j[(1, c)], j[(2, c)]],
                &[jc[(0, c)], jc[(1, c)], 0.0],
                "tool Jacobian",
            );
        }
        robot.tool_jacobian_dot_v(&q, &v, &mut x);
        arm.tool_jacobian_dot_v(&q, &v, &mut xc);
        close(&x, &[xc[0], xc[1], 0.0], "J̇ v");
        let e = kinetic_energy(robot.model(), &mut Data::new(robot.model()), &q, &v)
            + potential_energy(robot.model(), &mut Data::new(robot.model()), &q);
        close(&[e], &[arm.energy(&q, &v)], "energy");
    }
}
