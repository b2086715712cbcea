//! The closed-form two-link arm against `docs/paper.md` §7 and its own invariants.

use approx::assert_relative_eq;
use nalgebra::{DMatrix, Matrix2, Vector2};
use oaca_robot::{Elbow, Robot, TwoLinkArm, TwoLinkParams};
use proptest::prelude::*;

fn arm() -> TwoLinkArm {
    TwoLinkArm::default()
}

#[test]
fn matches_the_closed_form_numbers_of_the_notes() {
    // docs/paper.md §7: b11 = 200.01 + 50 c2, b12 = 23.5 + 25 c2, b22 = 122.5, h = -25 s2,
    // g1 = 784.8 c1 + 245.25 c12, g2 = 245.25 c12.
    let mut arm = arm();
    for &(q1, q2, v1, v2, a1, a2) in &[
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
        (0.3, 1.1, -0.7, 0.4, 2.0, -1.5),
        (-2.0, -0.5, 3.0, -2.0, 0.1, 0.2),
        (std::f64::consts::FRAC_PI_2, 3.1, 0.0, 1.0, -4.0, 0.0),
    ] {
        let (c1, c2, s2, c12) = (f64::cos(q1), f64::cos(q2), f64::sin(q2), f64::cos(q1 + q2));
        let (b11, b12, b22, h) = (200.01 + 50.0 * c2, 23.5 + 25.0 * c2, 122.5, -25.0 * s2);
        let (g1, g2) = (784.8 * c1 + 245.25 * c12, 245.25 * c12);
        let tau1 = b11 * a1 + b12 * a2 + 2.0 * h * v1 * v2 + h * v2 * v2 + g1;
        let tau2 = b12 * a1 + b22 * a2 - h * v1 * v1 + g2;
        let mut tau = [0.0; 2];
        arm.inverse_dynamics(&[q1, q2], &[v1, v2], &[a1, a2], &mut tau);
        assert_relative_eq!(tau[0], tau1, max_relative = 1e-12, epsilon = 1e-9);
        assert_relative_eq!(tau[1], tau2, max_relative = 1e-12, epsilon = 1e-9);
        let mut b = DMatrix::zeros(2, 2);
        arm.mass_matrix(&[q1, q2], &mut b);
        assert_relative_eq!(b[(0, 0)], b11, max_relative = 1e-12);
        assert_relative_eq!(b[(0, 1)], b12, max_relative = 1e-12, epsilon = 1e-12);
        assert_relative_eq!(b[(1, 1)], b22, max_relative = 1e-12);
        let mut g = [0.0; 2];
        arm.gravity(&[q1, q2], &mut g);
        assert_relative_eq!(g[0], g1, max_relative = 1e-12, epsilon = 1e-9);
        assert_relative_eq!(g[1], g2, max_relative = 1e-12, epsilon = 1e-9);
    }
}

#[test]
fn tip_payload_moves_the_centre_of_mass_out() {
    let p = TwoLinkParams::default().with_tip_payload(10.0);
    assert_relative_eq!(p.m_l2, 60.0);
    assert_relative_eq!(p.l2, (50.0 * 0.5 + 10.0) / 60.0);
    // Inertia about the joint is conserved: I + m l² before = after.
    let before = 10.0 + 50.0 * 0.25 + 10.0 * 1.0;
    assert_relative_eq!(p.i_l2 + p.m_l2 * p.l2 * p.l2, before, max_relative = 1e-12);
}

#[test]
fn validation_names_the_bad_parameter() {
    let p = TwoLinkParams {
        m_l2: -1.0,
        ..Default::default()
    };
    assert!(p.validate().unwrap_err().contains("m_l2"));
    let p = TwoLinkParams {
        a1: f64::NAN,
        ..Default::default()
    };
    assert!(p.validate().unwrap_err().contains("a1"));
    assert!(TwoLinkParams::default().validate().is_ok());
}

fn state() -> impl Strategy<Value = ([f64; 2], [f64; 2], [f64; 2])> {
    let angle = -std::f64::consts::PI..std::f64::consts::PI;
    let rate = -5.0..5.0_f64;
    (
        [angle.clone(), angle],
        [rate.clone(), rate.clone()],
        [rate.clone(), rate],
    )
}

proptest! {
    #[test]
    fn mass_matrix_is_symmetric_positive_definite((q, _, _) in state()) {
        let mut b = DMatrix::zeros(2, 2);
        arm().mass_matrix(&q, &mut b);
        prop_assert_eq!(b[(0, 1)], b[(1, 0)]);
        prop_assert!(b[(0, 0)] > 0.0 && b.determinant() > 0.0);
    }

    #[test]
    fn inverse_then_forward_dynamics_round_trips((q, v, a) in state()) {
        let mut arm = arm();
        let (mut tau, mut qdd) = ([0.0; 2], [0.0; 2]);
        arm.inverse_dynamics(&q, &v, &a, &mut tau);
        arm.forward_dynamics(&q, &v, &tau, &mut qdd);
        prop_assert!((qdd[0] - a[0]).abs() < 1e-10 && (qdd[1] - a[1]).abs() < 1e-10, "{qdd:?} vs {a:?}");
    }

    #[test]
    fn bias_is_inverse_dynamics_at_zero_acceleration((q, v, _) in state()) {
        let mut arm = arm();
        let (mut tau, mut bias) = ([0.0; 2], [0.0; 2]);
        arm.inverse_dynamics(&q, &v, &[0.0, 0.0], &mut tau);
        arm.bias(&q, &v, &mut bias);
        prop_assert_eq!(tau, bias);
    }

    #[test]
    fn inverse_kinematics_inverts_forward_kinematics((q, _, _) in state()) {
        prop_assume!(q[1].sin().abs() > 1e-3);
        let arm = arm();
        let tip = arm.tip(&q);
        let elbow = if q[1] > 0.0 { Elbow::Down } else { Elbow::Up };
        let back = arm.inverse_kinematics(tip.x, tip.y, elbow).unwrap();
        // Same tip, same joint angles up to 2π.
        let wrap = |d: f64| (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        prop_assert!(wrap(back[0] - q[0]).abs() < 1e-9 && wrap(back[1] - q[1]).abs() < 1e-9, "{back:?} vs {q:?}");
        let other = arm.inverse_kinematics(tip.x, tip.y, if elbow == Elbow::Up { Elbow::Down } else { Elbow::Up }).unwrap();
        prop_assert!((arm.tip(&other) - tip).norm() < 1e-9);
    }

    #[test]
    fn jacobian_and_its_derivative_match_finite_differences((q, v, _) in state()) {
        let arm = arm();
        let eps = 1e-6;
        let mut fd = Matrix2::zeros();
        for k in 0..2 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += eps;
            qm[k] -= eps;
            fd.set_column(k, &((arm.tip(&qp) - arm.tip(&qm)) / (2.0 * eps)));
        }
        prop_assert!((fd - arm.jacobian(&q)).norm() < 1e-8);
        // d/dt (J q̇) at fixed q̇ along q(t) = q + v t is J̇ q̇.
        let vv = Vector2::new(v[0], v[1]);
        let qp = [q[0] + eps * v[0], q[1] + eps * v[1]];
        let qm = [q[0] - eps * v[0], q[1] - eps * v[1]];
        let fd_dot = (arm.jacobian(&qp) * vv - arm.jacobian(&qm) * vv) / (2.0 * eps);
        prop_assert!((fd_dot - arm.jacobian_dot_v(&q, &v)).norm() < 1e-6 * (1.0 + vv.norm_squared()));
    }

    #[test]
    fn out_of_reach_has_no_inverse_kinematics(r in 2.0001..10.0_f64, angle in 0.0..std::f64::consts::TAU) {
        prop_assert!(arm().inverse_kinematics(r * angle.cos(), r * angle.sin(), Elbow::Down).is_none());
    }
}
