//! Fuzzes `Oaca` and `StatefulOaca` for every finite input.
//!
//! Input: `alpha, period, bound, tolerance, margin, reach lower, reach upper` then up to 16
//! states `(e, de)`, each from 8 bytes. A value is either the raw `f64` bit pattern (every finite value, subnormals,
//! NaN, ±inf) or, when its first byte is odd, `±(1 + m) 10^k` with `k` from −320 to 310:
//! magnitudes the law must survive are reached in a few mutations, not by luck. Asserts:
//! - each constructor step (`new`, `with_accel_bound`, `with_position_tolerance`)
//!   succeeds exactly when its parameters are valid;
//! - for every finite state, the stateless `Oaca::update` and the stateful
//!   `StatefulOaca::update` (fed the states in order) return a finite error acceleration
//!   with `|a| <= bound`, and never panic. Non-finite states are skipped;
//! - with a margin and a finite reach `lower <= upper` (from torque limits, say),
//!   `update_within` stays within both the reach and the bound, and a joint range around
//!   the state gives `JointRange::viable` intervals that are ordered and inside the reach;
//! - planned for a disturbance (a share of `(1 − m)` of the bound, from the tolerance's
//!   fraction), the same holds for the law and the joint range.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oaca_control::{AccelRange, JointRange, Oaca, StatefulOaca, MAX_ALPHA_PERIOD, MAX_MARGIN};

const MAX_STATES: usize = 16;

fuzz_target!(|data: &[u8]| {
    let mut words = data.chunks_exact(8).map(|b| value(b.try_into().unwrap()));
    let (Some(alpha), Some(period), Some(bound), Some(tol)) =
        (words.next(), words.next(), words.next(), words.next())
    else {
        return;
    };
    let (Some(margin), Some(lower), Some(upper)) = (words.next(), words.next(), words.next())
    else {
        return;
    };

    let alpha_period_ok = alpha.is_finite()
        && alpha > 0.0
        && period.is_finite()
        && period > 0.0
        && alpha * period <= MAX_ALPHA_PERIOD;
    let bound_ok = !bound.is_nan() && bound > 0.0;
    let tol_ok = tol.is_finite() && tol >= 0.0;

    let law = Oaca::new(alpha, period);
    assert_eq!(law.is_ok(), alpha_period_ok, "new({alpha:e}, {period:e})");
    let Ok(law) = law else { return };
    let law = law.with_accel_bound(bound);
    assert_eq!(law.is_ok(), bound_ok, "with_accel_bound({bound:e})");
    let Ok(law) = law else { return };
    let law = law.with_position_tolerance(tol);
    assert_eq!(law.is_ok(), tol_ok, "with_position_tolerance({tol:e})");
    let Ok(law) = law else { return };

    let states: Vec<f64> = words.take(2 * MAX_STATES).collect();
    let with_margin = law.with_margin(margin);
    assert_eq!(
        with_margin.is_ok(),
        (0.0..=MAX_MARGIN).contains(&margin),
        "with_margin({margin:e})"
    );
    let reach = (lower.is_finite() && upper.is_finite() && lower <= upper)
        .then_some(AccelRange { lower, upper });
    if let (Ok(with_margin), Some(reach)) = (with_margin, reach) {
        let share = tol.fract().abs();
        let disturbance = share * (1.0 - margin) * if bound.is_finite() { bound } else { 1e3 };
        // Refused only where rounding puts the share's product on the bound.
        if let Ok(robust) = with_margin.with_disturbance(disturbance) {
            check_within(robust, &states, reach, disturbance);
        }
        check_within(with_margin, &states, reach, 0.0);
    }
    let mut axis = StatefulOaca::new(law);
    for (i, state) in states.chunks_exact(2).enumerate() {
        let (e, de) = (state[0], state[1]);
        if !(e.is_finite() && de.is_finite()) {
            continue;
        }
        let stateless = law.update(e, de).error_acceleration;
        let stateful = axis.update(e, de).error_acceleration;
        for (which, a) in [("update", stateless), ("axis.update", stateful)] {
            assert!(
                a.is_finite() && a.abs() <= bound,
                "{which} -> {a:?} at state {i} ({e:?}, {de:?}); \
                 alpha={alpha:?} period={period:?} bound={bound:?} tol={tol:?}"
            );
        }
    }
});

/// Raw bits, or `±(1 + m) 10^k` when the first byte is odd.
fn value(bytes: [u8; 8]) -> f64 {
    if bytes[0] & 1 == 0 {
        return f64::from_bits(u64::from_le_bytes(bytes));
    }
    let sign = if bytes[0] & 2 == 0 { 1.0 } else { -1.0 };
    let k = i32::from(u16::from_le_bytes([bytes[1], bytes[2]]) % 631) - 320;
    let m = f64::from(u32::from_le_bytes([bytes[3], bytes[4], bytes[5], bytes[6]])) / 4294967296.0;
    sign * (1.0 + m) * 10f64.powi(k)
}

/// `update_within` stays within the reach and the bound, and a joint range around the state
/// gives ordered intervals inside the reach, for a law planned for `disturbance`.
fn check_within(law: Oaca, states: &[f64], reach: AccelRange, disturbance: f64) {
    let (bound, period, margin) = (law.accel_bound(), law.period(), law.margin());
    let mut within = StatefulOaca::new(law);
    for state in states.chunks_exact(2) {
        let (e, de) = (state[0], state[1]);
        if !(e.is_finite() && de.is_finite()) {
            continue;
        }
        let a = within.update_within(e, de, reach).error_acceleration;
        let (lo, hi) = (reach.lower.max(-bound), reach.upper.min(bound));
        assert!(
            a.is_finite() && (lo > hi || (lo..=hi).contains(&a)),
            "update_within -> {a:?} at ({e:?}, {de:?}), reach {reach:?}, bound {bound:?}, disturbance {disturbance:?}"
        );
        // A joint at q = −e inside a range around it and the target.
        let (q, dq) = (-e, -de);
        let span = q.abs() + 1.0;
        let range = JointRange::new(-span, span, dq.abs() + 1.0, period, margin)
            .and_then(|r| r.with_disturbance(disturbance));
        if let Ok(range) = range {
            let v = range.viable(q, dq, reach);
            assert!(
                v.lower <= v.upper && v.lower >= reach.lower && v.upper <= reach.upper,
                "viable -> {v:?} at ({q:?}, {dq:?}), reach {reach:?}, disturbance {disturbance:?}"
            );
        }
    }
}
