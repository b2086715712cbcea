//! The torque box: every acceleration in it gives a torque within the limits, on mass
//! matrices drawn to be hard (strong coupling, near-singular, wide spreads of inertia),
//! with biases up to and beyond what the limits can hold, and any need or velocity.

use nalgebra::{DMatrix, DVector};
use oaca_control::AccelRange;
use oaca_controller::{box_centre, Dynamics, Need, TorqueBox};
use proptest::prelude::*;

/// A symmetric positive definite `B = L Lᵀ + 1e-9 tr(L Lᵀ) I` from `n(n+1)/2` entries of
/// `L`, with rows scaled over six decades: coupled, and as near singular as 1e-9 allows.
fn mass_matrix(n: usize, entries: &[f64], spread: &[f64]) -> DMatrix<f64> {
    let mut l = DMatrix::zeros(n, n);
    let mut k = 0;
    for i in 0..n {
        for j in 0..=i {
            l[(i, j)] = entries[k % entries.len()];
            k += 1;
        }
        let scale = 10f64.powf(3.0 * spread[i % spread.len()]);
        for j in 0..=i {
            l[(i, j)] *= scale;
        }
    }
    let llt = &l * l.transpose();
    let ridge = 1e-9 * llt.trace().max(f64::MIN_POSITIVE);
    llt + DMatrix::identity(n, n) * ridge
}

/// Needs from accelerations, each a stop or not.
fn needs(acceleration: &[f64], stop: &[bool]) -> Vec<Need> {
    acceleration
        .iter()
        .zip(stop)
        .map(|(&acceleration, &stop)| Need { acceleration, stop })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    #[test]
    fn every_corner_is_within_the_torque_limits(
        n in 1usize..=7,
        entries in prop::collection::vec(-1.0f64..1.0, 28),
        spread in prop::collection::vec(-1.0f64..1.0, 7),
        bias_share in prop::collection::vec(-2.0f64..2.0, 7),
        limits in prop::collection::vec(0.01f64..500.0, 7),
        need in prop::collection::vec(-1e4f64..1e4, 7),
        stop in prop::collection::vec(any::<bool>(), 7),
        velocity in prop::collection::vec(-10.0f64..10.0, 7),
    ) {
        let need = needs(&need[..n], &stop[..n]);
        let b = mass_matrix(n, &entries, &spread);
        let torque = &limits[..n];
        // Biases from 0 to twice the limit, either sign: a box must hold the arm's weight,
        // or, where the limits cannot, move its centre.
        let bias: Vec<f64> = (0..n).map(|i| bias_share[i] * torque[i]).collect();
        // The centre as the controller finds it, from the free acceleration B c = −n, solved.
        let chol = b.clone().cholesky().expect("positive definite by construction");
        let free: Vec<f64> = chol.solve(&DVector::from_column_slice(&bias)).iter().map(|v| -v).collect();
        let mut centre = vec![0.0; n];
        box_centre(&bias, &free, torque, &mut centre);
        let arm = Dynamics { mass: &b, bias: &bias, centre: &centre, velocity: &velocity[..n] };
        let mut out = vec![AccelRange::UNBOUNDED; n];
        TorqueBox::new(n, 1e-3).compute(&arm, &need, torque, &mut out);
        for r in &out {
            prop_assert!(r.lower <= r.upper && r.lower.is_finite() && r.upper.is_finite(), "{out:?}");
        }
        // Nothing is left unchecked: the box holds its centre.
        for j in 0..n {
            prop_assert!(out[j].lower <= centre[j] && centre[j] <= out[j].upper);
        }
        for corner in 0..(1usize << n) {
            for i in 0..n {
                let tau: f64 = (0..n)
                    .map(|j| {
                        let qdd = if corner >> j & 1 == 1 { out[j].upper } else { out[j].lower };
                        b[(i, j)] * qdd
                    })
                    .sum::<f64>()
                    + bias[i];
                // Rounding of the row sums: a relative 1e-9 of the torque in play.
                let scale: f64 = torque[i] + bias[i].abs()
                    + (0..n).map(|j| b[(i, j)].abs() * out[j].lower.abs().max(out[j].upper.abs())).sum::<f64>();
                prop_assert!(tau.abs() <= torque[i] + 1e-9 * scale, "corner {corner} row {i}: {tau} > {}", torque[i]);
            }
        }
    }
}

/// `B` row by row, the bias, the torque limits and the need.
type Extreme = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

#[test]
fn extreme_magnitudes_give_finite_boxes_within_the_limits() {
    // Inertias far below the slack (shares that overflow), a near-singular B with a bias
    // beyond the limits, and an infinite need.
    let cases: [Extreme; 4] = [
        (vec![1e-300], vec![0.0], vec![1e10], vec![0.0]),
        (
            vec![1e-160, 0.0, 0.0, 1e-160],
            vec![0.0; 2],
            vec![1e160; 2],
            vec![0.0; 2],
        ),
        (
            vec![1.0, 0.5, 0.5, 1.0],
            vec![0.0; 2],
            vec![10.0; 2],
            vec![f64::INFINITY, 0.0],
        ),
        (
            vec![1.0, 1.0 - 1e-15, 1.0 - 1e-15, 1.0],
            vec![15.0, -15.0],
            vec![10.0; 2],
            vec![0.0; 2],
        ),
    ];
    for (entries, bias, torque, need) in cases {
        let n = bias.len();
        let b = DMatrix::from_row_slice(n, n, &entries);
        let free: Vec<f64> = b
            .clone()
            .lu()
            .solve(&DVector::from_column_slice(&bias))
            .unwrap()
            .iter()
            .map(|v| -v)
            .collect();
        let mut centre = vec![0.0; n];
        box_centre(&bias, &free, &torque, &mut centre);
        let arm = Dynamics {
            mass: &b,
            bias: &bias,
            centre: &centre,
            velocity: &vec![0.0; n],
        };
        let mut out = vec![AccelRange::UNBOUNDED; n];
        let need = needs(&need, &vec![true; n]);
        TorqueBox::new(n, 1e-3).compute(&arm, &need, &torque, &mut out);
        for (j, r) in out.iter().enumerate() {
            assert!(
                r.lower.is_finite() && r.upper.is_finite() && r.lower <= r.upper,
                "{j}: {out:?}"
            );
        }
        for corner in 0..(1usize << n) {
            for i in 0..n {
                let tau: f64 = (0..n)
                    .map(|j| {
                        b[(i, j)]
                            * if corner >> j & 1 == 1 {
                                out[j].upper
                            } else {
                                out[j].lower
                            }
                    })
                    .sum::<f64>()
                    + bias[i];
                assert!(
                    tau.abs() <= torque[i] * (1.0 + 1e-6),
                    "{entries:?}: corner {corner} row {i}: {tau}"
                );
            }
        }
    }
}

#[test]
fn a_need_within_reach_is_granted_and_a_joint_at_rest_may_start() {
    // Two weakly coupled joints with room to spare: joint 0 asks for 80 rad/s², beyond the
    // floor, from rest; joint 1 moving up may brake (down) beyond the floor but not speed up.
    let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.1, 1.0]);
    let torque = [100.0, 100.0];
    let mut out = [AccelRange::UNBOUNDED; 2];
    let mut boxed = TorqueBox::new(2, 1e-3);
    let arm = Dynamics {
        mass: &b,
        bias: &[0.0, 0.0],
        centre: &[0.0, 0.0],
        velocity: &[0.0, 1.0],
    };
    boxed.compute(&arm, &needs(&[80.0, 80.0], &[false; 2]), &torque, &mut out);
    assert!(out[0].upper >= 80.0 - 1e-9, "{out:?}");
    let floor = out[0].lower.abs();
    assert!((out[1].upper - floor).abs() < 1e-9, "{out:?}");
    boxed.compute(&arm, &needs(&[80.0, -80.0], &[false; 2]), &torque, &mut out);
    assert!(out[1].lower <= -80.0 + 1e-9, "{out:?}");
}

/// Each row's torque at the box's worst corners, upwards and downwards.
fn worst_corners(b: &DMatrix<f64>, bias: &[f64], r: &[AccelRange], i: usize) -> (f64, f64) {
    let n = bias.len();
    let (lo, hi) = (0..n).fold((bias[i], bias[i]), |(lo, hi), j| {
        let (a, c) = (b[(i, j)] * r[j].lower, b[(i, j)] * r[j].upper);
        (lo + a.min(c), hi + a.max(c))
    });
    (lo, hi)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Adversarial: one joint brakes beyond the floor and the others ask for nothing more.
    /// Where the box with its braking side moved out to its need still fits every row, the
    /// box reaches the need.
    #[test]
    fn a_lone_braking_joint_gets_its_need_where_the_rows_have_room(
        n in 1usize..=7,
        entries in prop::collection::vec(-1.0f64..1.0, 28),
        spread in prop::collection::vec(-1.0f64..1.0, 7),
        bias_share in prop::collection::vec(-0.7f64..0.7, 7),
        limits in prop::collection::vec(0.01f64..500.0, 7),
        joint in 0usize..7,
        // The need in multiples of the floor: up to what no row can give.
        beyond in 1.0f64..50.0,
        stop in any::<bool>(),
        speed in 0.01f64..10.0,
        down in any::<bool>(),
    ) {
        let j = joint % n;
        let b = mass_matrix(n, &entries, &spread);
        let torque = &limits[..n];
        let bias: Vec<f64> = (0..n).map(|i| bias_share[i] * torque[i]).collect();
        let centre = vec![0.0; n];
        let sign = if down { -1.0 } else { 1.0 };
        let mut velocity = vec![0.0; n];
        velocity[j] = -sign * speed;
        let mut out = vec![AccelRange::UNBOUNDED; n];
        let mut boxed = TorqueBox::new(n, 1e-3);
        // The floor, from a box that asks for nothing.
        let arm = Dynamics { mass: &b, bias: &bias, centre: &centre, velocity: &velocity };
        boxed.compute(&arm, &needs(&centre, &vec![false; n]), torque, &mut out);
        let floor = out[j].upper;
        let mut need = needs(&centre, &vec![false; n]);
        need[j] = Need { acceleration: sign * beyond * floor, stop };
        boxed.compute(&arm, &need, torque, &mut out);
        let mut wanted = out.clone();
        if down {
            wanted[j].lower = need[j].acceleration;
        } else {
            wanted[j].upper = need[j].acceleration;
        }
        // Rounding of the row sums: a relative 1e-9 of the torque in play.
        let play = |i: usize| torque[i] + bias[i].abs() + (0..n)
            .map(|k| b[(i, k)].abs() * wanted[k].lower.abs().max(wanted[k].upper.abs()))
            .sum::<f64>();
        let fits = (0..n).all(|i| {
            let (lo, hi) = worst_corners(&b, &bias, &wanted, i);
            lo >= -torque[i] + 1e-9 * play(i) && hi <= torque[i] - 1e-9 * play(i)
        });
        if fits {
            let got = if down { out[j].lower } else { out[j].upper };
            prop_assert!((got - need[j].acceleration).abs() <= 1e-9 * need[j].acceleration.abs(), "{out:?} for {:?}", need[j]);
        }
        for i in 0..n {
            let (lo, hi) = worst_corners(&b, &bias, &out, i);
            prop_assert!(lo >= -torque[i] - 1e-9 * play(i) && hi <= torque[i] + 1e-9 * play(i));
        }
    }
}

#[test]
fn a_hard_stop_does_not_throttle_a_light_one_the_rows_have_room_for() {
    // Run 122 of studies/ruckig.toml in two joints: the shoulder brakes hard and its
    // coupling loads the wrist's row; the wrist brakes lightly, within its row's room.
    // One factor for both gave the wrist 34 of the 60 rad/s² it asked for.
    let b = DMatrix::from_row_slice(2, 2, &[2.0, 0.4, 0.4, 0.25]);
    let (bias, torque) = ([0.0; 2], [150.0, 28.0]);
    let arm = Dynamics {
        mass: &b,
        bias: &bias,
        centre: &[0.0; 2],
        velocity: &[1.5, 0.5],
    };
    let need = needs(&[-200.0, -60.0], &[true; 2]);
    let mut out = [AccelRange::UNBOUNDED; 2];
    TorqueBox::new(2, 1e-3).compute(&arm, &need, &torque, &mut out);
    assert!(out[1].lower <= -60.0 + 1e-9, "{out:?}");
    // The shoulder has the rest: more than its floor, short of its need.
    assert!(
        out[0].lower < -out[0].upper - 1.0 && out[0].lower > -200.0,
        "{out:?}"
    );
    for i in 0..2 {
        let (lo, hi) = worst_corners(&b, &bias, &out, i);
        assert!(lo >= -torque[i] * (1.0 + 1e-12) && hi <= torque[i] * (1.0 + 1e-12));
    }
}

#[test]
fn a_stop_is_served_before_a_tracking_wish() {
    // Both brake and share the wrist's row, which has room for one of them: the stop
    // (the law avoids a crossing with it) gets it, though it asks for more; by the share
    // asked alone, the wish would have been served first.
    let b = DMatrix::from_row_slice(2, 2, &[0.25, 0.2, 0.2, 0.25]);
    let torque = [28.0; 2];
    let arm = Dynamics {
        mass: &b,
        bias: &[0.0; 2],
        centre: &[0.0; 2],
        velocity: &[1.0, 1.0],
    };
    let mut out = [AccelRange::UNBOUNDED; 2];
    TorqueBox::new(2, 1e-3).compute(
        &arm,
        &needs(&[-60.0, -70.0], &[false, true]),
        &torque,
        &mut out,
    );
    assert!(out[1].lower <= -70.0 + 1e-9, "{out:?}");
    assert!(out[0].lower > -60.0, "{out:?}");
}
