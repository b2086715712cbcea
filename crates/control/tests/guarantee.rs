//! The OACA guarantee on the exact error-space plant: a double integrator whose
//! acceleration is held for each period, as the controller assumes.

use oaca_control::{
    critically_damped_error, in_overshoot_region, pd_error_acceleration, Law, Oaca,
};
use proptest::prelude::*;

/// Exact held-acceleration step; returns the new state and the lowest value of
/// `sign(e0) · e(t)` inside the period.
fn step(e: f64, de: f64, a: f64, h: f64, sign: f64) -> (f64, f64, f64) {
    let e_next = e + de * h + 0.5 * a * h * h;
    let de_next = de + a * h;
    let mut lowest = (sign * e).min(sign * e_next);
    if a != 0.0 {
        let t = -de / a;
        if t > 0.0 && t < h {
            lowest = lowest.min(sign * (e + de * t + 0.5 * a * t * t));
        }
    }
    (e_next, de_next, lowest)
}

/// Runs `steps` periods and returns the deepest excursion past zero, as a positive number.
fn worst_crossing(
    mut law: impl FnMut(f64, f64) -> f64,
    e0: f64,
    de0: f64,
    h: f64,
    steps: usize,
) -> f64 {
    let sign = e0.signum();
    let (mut e, mut de, mut worst) = (e0, de0, 0.0_f64);
    for _ in 0..steps {
        let (e1, de1, lowest) = step(e, de, law(e, de), h, sign);
        worst = worst.max(-lowest);
        (e, de) = (e1, de1);
    }
    worst
}

/// A state that can be stopped within `bound`: its rate is at most the stopping speed.
fn stoppable_state(bound: f64) -> impl Strategy<Value = (f64, f64)> {
    (1e-3..10.0_f64, prop::bool::ANY, -1.0..1.0_f64).prop_map(move |(mag, neg, frac)| {
        let e0 = if neg { -mag } else { mag };
        let stop_speed = if bound.is_finite() {
            (2.0 * bound * mag).sqrt()
        } else {
            50.0 * mag
        };
        (e0, frac * stop_speed)
    })
}

fn gains() -> impl Strategy<Value = (f64, f64)> {
    // The configs accept any α h < 2 (the sampled loop's stability limit).
    (0.5..1000.0_f64, 0.01..1.99_f64).prop_map(|(alpha, ah)| (alpha, ah / alpha))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn oaca_never_crosses_zero_without_a_bound(((alpha, h), (e0, de0)) in (gains(), stoppable_state(f64::INFINITY))) {
        let oaca = Oaca::new(alpha, h).unwrap();
        let steps = (40.0 / (alpha * h)) as usize;
        let worst = worst_crossing(|e, de| oaca.update(e, de).error_acceleration, e0, de0, h, steps);
        prop_assert!(worst <= 1e-12 * e0.abs(), "crossed by {worst:e}");
    }

    #[test]
    fn oaca_never_crosses_zero_within_a_bound(
        ((alpha, h), log_bound) in (gains(), -1.0..4.0_f64),
        raw in (1e-3..10.0_f64, prop::bool::ANY, -1.0..1.0_f64),
    ) {
        let bound = 10f64.powf(log_bound);
        let (mag, neg, frac) = raw;
        let e0 = if neg { -mag } else { mag };
        let de0 = frac * (2.0 * bound * mag).sqrt();
        let oaca = Oaca::new(alpha, h).unwrap().with_accel_bound(bound).unwrap();
        prop_assert!(oaca.can_stop(e0, de0));
        // Long enough for a bang-bang approach at the bound, and for PD to settle.
        let t_end = 40.0 / alpha + 4.0 * (mag / bound).sqrt() + de0.abs() / bound;
        let steps = (t_end / h) as usize + 10;
        let mut saturated = false;
        let worst = worst_crossing(|e, de| {
            let c = oaca.update(e, de);
            saturated |= c.law == Law::Saturated;
            assert!(c.error_acceleration.abs() <= bound * (1.0 + 1e-12));
            c.error_acceleration
        }, e0, de0, h, steps);
        prop_assert!(!saturated, "a stoppable state reached saturation");
        prop_assert!(worst <= 1e-12 * e0.abs(), "crossed by {worst:e}");
    }

    #[test]
    fn pd_crosses_zero_from_inside_the_region(
        (alpha, ah) in (0.5..1000.0_f64, 0.01..0.5_f64),
        (mag, neg, depth) in (1e-3..10.0_f64, prop::bool::ANY, 3.0..20.0_f64),
    ) {
        // ė0 = -depth · α e0 / 2 is inside the region for depth > 1. Sampling shrinks the
        // region as αh grows, so the depth and αh ranges keep the crossing well defined.
        let h = ah / alpha;
        let e0 = if neg { -mag } else { mag };
        let de0 = -depth * 0.5 * alpha * e0;
        prop_assert!(in_overshoot_region(alpha, e0, de0));
        let steps = (40.0 / (alpha * h)) as usize;
        let worst = worst_crossing(|e, de| pd_error_acceleration(alpha, e, de), e0, de0, h, steps);
        prop_assert!(worst > 0.02 * e0.abs(), "PD crossed by only {worst:e}");
        let oaca = Oaca::new(alpha, h).unwrap();
        prop_assert_eq!(oaca.update(e0, de0).law, Law::Cea);
    }

    #[test]
    fn the_law_is_finite_and_within_the_bound_for_any_finite_state(
        (alpha, h) in gains(),
        e in prop_oneof![Just(0.0), -1e3..1e3_f64, -1e-200..1e-200_f64],
        de in prop_oneof![Just(0.0), -1e3..1e3_f64, -1e-200..1e-200_f64],
        bound in prop_oneof![Just(f64::INFINITY), 1e-3..1e6_f64],
    ) {
        let c = Oaca::new(alpha, h).unwrap().with_accel_bound(bound).unwrap().update(e, de);
        prop_assert!(c.error_acceleration.is_finite(), "{c:?}");
        prop_assert!(c.error_acceleration.abs() <= bound);
    }

    #[test]
    fn oaca_is_pd_where_pd_is_safe(((alpha, ah), (mag, ratio)) in ((0.5..1000.0_f64, 0.01..1.0_f64), (1e-3..10.0_f64, -0.4..5.0_f64))) {
        // States well outside the region, near rest: PD is applied unchanged. (Above
        // α h = 4 - 2√2 ≈ 1.17 the sampled PD itself alternates sign, NOTES §5, and OACA
        // rightly reduces it even from rest.)
        let h = ah / alpha;
        let (e0, de0) = (mag, ratio * alpha * mag * 0.1);
        let c = Oaca::new(alpha, h).unwrap().update(e0, de0);
        prop_assert_eq!(c.law, Law::Pd);
        prop_assert_eq!(c.error_acceleration, pd_error_acceleration(alpha, e0, de0));
    }
}

#[test]
fn sampled_pd_matches_the_closed_form() {
    // With h small against 1/α the held-acceleration PD tracks the continuous solution.
    let (alpha, h, e0, de0) = (10.0, 1e-5, 1.0, 0.1);
    let (mut e, mut de) = (e0, de0);
    for k in 1..=100_000 {
        let a = pd_error_acceleration(alpha, e, de);
        (e, de) = (e + de * h + 0.5 * a * h * h, de + a * h);
        if k % 10_000 == 0 {
            let (exact, _) = critically_damped_error(alpha, e0, de0, k as f64 * h);
            assert!(
                (e - exact).abs() < 1e-4,
                "t={} e={e} exact={exact}",
                k as f64 * h
            );
        }
    }
}

#[test]
fn cea_stops_exactly_at_zero() {
    // From inside the region CEA is applied and its value is invariant along its own path.
    let (alpha, h) = (10.0, 1e-3);
    let oaca = Oaca::new(alpha, h).unwrap();
    let (e0, de0) = (1.0, -20.0);
    let expected = de0 * de0 / (2.0 * e0);
    let c = oaca.update(e0, de0);
    assert_eq!(c.law, Law::Cea);
    assert!((c.error_acceleration - expected).abs() < 1e-12);
    let (e1, de1) = (e0 + de0 * h + 0.5 * expected * h * h, de0 + expected * h);
    let c1 = oaca.update(e1, de1);
    assert!((c1.error_acceleration - expected).abs() < 1e-9 * expected);
}

#[test]
fn impossible_stop_saturates_and_brakes_at_the_bound() {
    let oaca = Oaca::new(10.0, 1e-3)
        .unwrap()
        .with_accel_bound(5.0)
        .unwrap();
    // Needs ė²/2e = 200 to stop; only 5 is available.
    assert!(!oaca.can_stop(1.0, -20.0));
    let c = oaca.update(1.0, -20.0);
    assert_eq!(c.law, Law::Saturated);
    assert_eq!(c.error_acceleration, 5.0);
    let c = oaca.update(-1.0, 20.0);
    assert_eq!((c.law, c.error_acceleration), (Law::Saturated, -5.0));
}

#[test]
fn arrived_axis_uses_pd_and_never_divides_by_zero() {
    let oaca = Oaca::new(10.0, 1e-3)
        .unwrap()
        .with_position_tolerance(1e-9)
        .unwrap();
    // Within the noise floor in both error and rate: arrived.
    for &(e, de) in &[(0.0, 0.0), (1e-10, -1e-9), (-1e-10, 5e-9)] {
        assert_eq!(oaca.update(e, de).law, Law::Pd);
    }
    // Exactly zero error is arrived even without a tolerance.
    assert_eq!(
        Oaca::new(10.0, 1e-3).unwrap().update(0.0, -3.0).law,
        Law::Pd
    );
    // A tiny error still rushing at zero is braked, with a finite acceleration.
    for &(e, de) in &[
        (1e-10, -3.0),
        (-1e-10, 3.0),
        (f64::MIN_POSITIVE, -1.0),
        (1e-300, -1e300),
    ] {
        let c = oaca.update(e, de);
        assert_eq!(c.law, Law::Cea, "e={e} de={de}");
        assert!(c.error_acceleration.is_finite());
    }
}

#[test]
fn rejects_bad_parameters() {
    assert_eq!(Oaca::new(0.0, 1e-3).unwrap_err().name, "alpha");
    assert_eq!(Oaca::new(f64::NAN, 1e-3).unwrap_err().name, "alpha");
    assert_eq!(Oaca::new(1.0, -1.0).unwrap_err().name, "period");
    let o = Oaca::new(1.0, 1e-3).unwrap();
    assert_eq!(o.with_accel_bound(0.0).unwrap_err().name, "accel_bound");
    assert_eq!(
        o.with_position_tolerance(f64::NAN).unwrap_err().name,
        "position_tolerance"
    );
}
