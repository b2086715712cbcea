//! Controllers refuse what they cannot use, naming the field, and their cycle refuses bad
//! input with a typed error: never a panic.

use oaca_control::Oaca;
use oaca_controller::{
    ComputedTorque, ControlError, Controller, ErrorLaw, Field, IndependentJoint, Input, Output,
    ParamsError, Problem, Signal, Space,
};
use oaca_robot::TwoLinkArm;

fn oaca(alpha: f64, h: f64, axes: usize) -> ErrorLaw {
    ErrorLaw::oaca(vec![Oaca::new(alpha, h).unwrap(); axes])
}

#[test]
fn a_period_given_twice_must_agree() {
    let arm = TwoLinkArm::default();
    // OACA built for 1 ms in a controller of 2 ms.
    let err = ComputedTorque::new("oaca", arm.clone(), Space::Joint, oaca(10.0, 1e-3, 2), 2e-3)
        .err()
        .expect("a mismatch");
    assert!(
        matches!(err, ParamsError { field: Field::Period, index: Some(0), problem: Problem::PeriodMismatch { law, controller } } if law == 1e-3 && controller == 2e-3),
        "{err}"
    );
    for period in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let err = ComputedTorque::new(
            "pd",
            TwoLinkArm::default(),
            Space::Joint,
            ErrorLaw::Pd { alpha: 1.0 },
            period,
        )
        .err()
        .expect("a bad period");
        assert!(matches!(err.field, Field::Period), "{period}: {err}");
    }
}

#[test]
fn an_independent_joint_controller_needs_one_torque_limit_per_joint() {
    let arm = TwoLinkArm::default();
    let err = IndependentJoint::new("ij", arm, 10.0, 1e-3, true, &[0.4, 0.9], &[1e3])
        .err()
        .expect("one limit per joint");
    assert!(
        matches!(
            err.problem,
            Problem::Length {
                expected: oaca_controller::Count::Exactly(2),
                got: 1,
            }
        ),
        "{err}"
    );
}

#[test]
fn wrong_lengths_and_non_finite_input_are_errors_not_panics() {
    let arm = TwoLinkArm::default();
    let mut ctl =
        ComputedTorque::new("oaca", arm, Space::Joint, oaca(10.0, 1e-3, 2), 1e-3).unwrap();
    let mut out = Output::for_controller(&ctl);
    let (two, one) = ([0.1, 0.2], [0.1]);
    let good = Input {
        q: &two,
        dq: &two,
        ref_pos: &two,
        ref_vel: &two,
        ref_acc: &two,
    };
    assert_eq!(ctl.update(&good, &mut out), Ok(()));
    let short = [
        Input { q: &one, ..good },
        Input { dq: &one, ..good },
        Input {
            ref_pos: &one,
            ..good
        },
        Input {
            ref_vel: &one,
            ..good
        },
        Input {
            ref_acc: &one,
            ..good
        },
    ];
    for input in short {
        let err = ctl.update(&input, &mut out).unwrap_err();
        assert!(
            matches!(
                err,
                ControlError::Length {
                    expected: 2,
                    got: 1,
                    ..
                }
            ),
            "{err}"
        );
    }
    let mut small = Output {
        tau: vec![0.0],
        laws: out.laws.clone(),
    };
    assert!(matches!(
        ctl.update(&good, &mut small),
        Err(ControlError::Length {
            signal: Signal::TorqueOutput,
            ..
        })
    ));
    let nan = [f64::NAN, 0.0];
    let err = ctl
        .update(
            &Input {
                ref_acc: &nan,
                ..good
            },
            &mut out,
        )
        .unwrap_err();
    assert_eq!(
        err,
        ControlError::NonFinite {
            signal: Signal::ReferenceAcceleration
        }
    );
}

#[test]
fn gains_and_limits_a_controller_cannot_use_are_refused() {
    let arm = TwoLinkArm::default();
    for alpha in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let pd = ComputedTorque::new(
            "pd",
            arm.clone(),
            Space::Joint,
            ErrorLaw::Pd { alpha },
            1e-3,
        );
        assert!(
            matches!(
                pd.err(),
                Some(ParamsError {
                    field: Field::Alpha,
                    ..
                })
            ),
            "{alpha}"
        );
        let ij =
            IndependentJoint::new("ij", arm.clone(), alpha, 1e-3, true, &[0.4, 0.9], &[1e3; 2]);
        assert!(
            matches!(
                ij.err(),
                Some(ParamsError {
                    field: Field::Alpha,
                    ..
                })
            ),
            "{alpha}"
        );
    }
    for limit in [0.0, -1.0, f64::NAN] {
        let ij = IndependentJoint::new(
            "ij",
            arm.clone(),
            10.0,
            1e-3,
            true,
            &[0.4, 0.9],
            &[1e3, limit],
        );
        assert!(
            matches!(
                ij.err(),
                Some(ParamsError {
                    field: Field::TorqueLimit,
                    index: Some(1),
                    problem: Problem::Value(_),
                })
            ),
            "{limit}"
        );
    }
    // A gain that underflows is α's fault, not the inertia's.
    let ij = IndependentJoint::new("ij", arm, 1e-300, 1e-3, false, &[0.4, 0.9], &[1e3; 2]);
    assert!(matches!(
        ij.err(),
        Some(ParamsError {
            field: Field::Alpha,
            index: None,
            problem: Problem::Gain { joint: 0, .. },
        })
    ));
}
