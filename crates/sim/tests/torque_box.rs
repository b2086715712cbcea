//! The torque box: every acceleration in it gives a torque within the limits, on mass
//! matrices drawn to be hard (strong coupling, near-singular, wide spreads of inertia),
//! with biases up to and beyond what the limits can hold, and any need or velocity.

use nalgebra::{DMatrix, DVector};
use oaca_control::Reach;
use oaca_sim::TorqueBox;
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
        velocity in prop::collection::vec(-10.0f64..10.0, 7),
    ) {
        let b = mass_matrix(n, &entries, &spread);
        let torque = &limits[..n];
        // Biases from 0 to twice the limit, either sign: a box must hold the arm's weight,
        // or, where the limits cannot, move its centre.
        let bias: Vec<f64> = (0..n).map(|i| bias_share[i] * torque[i]).collect();
        let chol = b.clone().cholesky().expect("positive definite by construction");
        let free: Vec<f64> = chol.solve(&DVector::from_column_slice(&bias)).iter().map(|v| -v).collect();
        let mut out = vec![Reach::UNBOUNDED; n];
        TorqueBox::new(n, 1e-3).compute(&b, &free, &need[..n], &velocity[..n], torque, &mut out);
        for r in &out {
            prop_assert!(r.lower <= r.upper && r.lower.is_finite() && r.upper.is_finite(), "{out:?}");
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

#[test]
fn a_need_within_reach_is_granted_and_a_joint_at_rest_may_start() {
    // Two weakly coupled joints with room to spare: joint 0 asks for 5 rad/s², beyond the
    // floor, from rest; joint 1 moving up may brake (down) beyond the floor but not speed up.
    let b = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.1, 1.0]);
    let torque = [100.0, 100.0];
    let mut out = [Reach::UNBOUNDED; 2];
    let mut boxed = TorqueBox::new(2, 1e-3);
    boxed.compute(
        &b,
        &[0.0, 0.0],
        &[80.0, 80.0],
        &[0.0, 1.0],
        &torque,
        &mut out,
    );
    assert!(out[0].upper >= 80.0 - 1e-9, "{out:?}");
    let floor = out[0].lower.abs();
    assert!((out[1].upper - floor).abs() < 1e-9, "{out:?}");
    boxed.compute(
        &b,
        &[0.0, 0.0],
        &[80.0, -80.0],
        &[0.0, 1.0],
        &torque,
        &mut out,
    );
    assert!(out[1].lower <= -80.0 + 1e-9, "{out:?}");
}
