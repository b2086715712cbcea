//! One test per defect class the previous law had, named after it. Each runs the stateful
//! axis on the exact plant and checks the whole trajectory with the statement's own
//! arithmetic (`oaca_verify::check`), inside the periods too.

use oaca_control::{Law, Oaca, StatefulOaca};
use oaca_verify::axis::simulate;
use oaca_verify::check::{full_run, one_period, RunLimits};
use oaca_verify::spec::grid_limit;
use oaca_verify::strata::{Case, Stratum};
use oaca_verify::{CROSSING_TOLERANCE, GROWTH_TOLERANCE};

fn case(alpha: f64, period: f64, bound: f64, e: f64, de: f64) -> Case {
    Case {
        stratum: Stratum::Region,
        alpha,
        period,
        bound,
        e,
        de,
        tolerance: 0.0,
    }
}

const LIMITS: RunLimits = RunLimits {
    max_periods: 1_000_000,
};

/// Asserts the full run is clean and returns its (crossing, growth), relative to `s`.
fn clean_run(c: &Case) -> (f64, f64) {
    let run = full_run(c, LIMITS);
    assert_eq!(run.outcome.violation, None, "{run:?} for {c:?}");
    assert!(run.outcome.covered, "{c:?} should start in S");
    (run.outcome.crossing, run.outcome.growth)
}

/// The laws the stateful axis applies from a start, in order, with repeats merged.
fn laws(c: &Case, periods: u64) -> Vec<Law> {
    let law = Oaca::new(c.alpha, c.period)
        .unwrap()
        .with_accel_bound(c.bound)
        .unwrap();
    let mut seen: Vec<Law> = Vec::new();
    simulate(StatefulOaca::new(law), c.e, c.de, periods, |s| {
        if seen.last() != Some(&s.law) {
            seen.push(s.law);
        }
        Ok::<(), ()>(())
    })
    .unwrap();
    seen
}

#[test]
fn reversal_after_a_cea_stop() {
    // The CEA stop time −2e/ė = 47.96 periods is not whole. The old law held CEA over the
    // last period, turned the axis back and let PD carry it 1.6e-2 away from zero.
    let c = case(40.0, 1e-3, f64::INFINITY, 1.0, -41.7);
    assert_eq!(clean_run(&c), (0.0, 0.0));
    // CEA, then two periods of stop that land on zero at rest at a sample.
    assert_eq!(laws(&c, 47)[..], [Law::Cea, Law::Stop]);
    // The UR5 case of the same class (α ≈ 105, e0 ≈ 0.036 rad, ė0 = −8 rad/s), off the grid.
    let (crossing, growth) = clean_run(&case(105.0, 1e-3, f64::INFINITY, 0.0363, -8.0));
    assert!(crossing <= CROSSING_TOLERANCE && growth <= GROWTH_TOLERANCE);
}

#[test]
fn knife_edge_stop_times() {
    // Stop times within 1e-8 (relative) of a whole number of periods, on both sides. The
    // old stateless law crossed by 4.5e-2 e0 (α = 40, ė0/e0 = −100) and by 65 e0
    // (α = 10, ė0/e0 = −2000); the old axis by 1.5e-6 e0.
    for (alpha, ratio) in [(40.0, -100.0), (10.0, -2000.0)] {
        for offset in [-1e-8, -1e-12, 0.0, 1e-12, 1e-8] {
            let de0 = ratio * (1.0 + offset);
            // Below one period (α = 10, offset > 0) the start is outside S: the run must
            // then cross by exactly the least amount.
            let c = case(alpha, 1e-3, f64::INFINITY, 1.0, de0);
            let run = full_run(&c, LIMITS);
            assert_eq!(run.outcome.violation, None, "{offset}: {run:?}");
            assert!(
                run.outcome.crossing <= CROSSING_TOLERANCE,
                "{offset}: {run:?}"
            );
            assert!(run.outcome.growth <= GROWTH_TOLERANCE, "{offset}: {run:?}");
            // The stateless law, period by period along the same trajectory, down to the
            // lengths the statement covers (subnormal values count as zero).
            let law = Oaca::new(alpha, 1e-3).unwrap();
            let (mut e, mut de) = (1.0_f64, de0);
            while e.abs() > 1e-150 {
                let step = one_period(&case(alpha, 1e-3, f64::INFINITY, e, de));
                assert_eq!(step.violation, None, "from ({e}, {de})");
                let a = law.update(e, de).error_acceleration;
                (e, de) = (e + de * 1e-3 + 0.5 * a * 1e-6, de + a * 1e-3);
            }
        }
    }
}

#[test]
fn arrival_at_zero_with_a_rate() {
    // At e = 0 with a rate the axis is moving away, whatever side it came from: it must
    // brake and come back without crossing. The old law treated e = 0 as arrived.
    for de0 in [-3.0, 1e-9, 7.5] {
        let c = case(25.0, 1e-3, 50.0, 0.0, de0);
        assert_eq!(clean_run(&c), (0.0, 0.0), "de0 = {de0}");
    }
    // And an axis that grazes a hair past zero, moving back towards it: outside S, it
    // crosses back by exactly the least amount (the old graze logic applied PD instead).
    let c = case(20.0, 1e-3, f64::INFINITY, -5e-9, 4e-4);
    let run = full_run(&c, LIMITS);
    assert!(!run.outcome.covered);
    assert_eq!(run.outcome.violation, None, "{run:?}");
}

#[test]
fn alpha_h_close_to_two_is_rejected_and_one_holds_with_a_bound() {
    // The old law accepted α h < 2 and crossed by up to 0.64 e0 near 2 with a bound.
    for ah in [1.0 + 1e-12, 1.5, 1.99] {
        assert!(Oaca::new(ah / 1e-3, 1e-3).is_err(), "α h = {ah}");
    }
    for (bound, de0) in [(30.0, -7.0), (1e3, -40.0), (5.0, -3.0)] {
        let c = case(1000.0, 1e-3, bound, 1.0, de0);
        if grid_limit(-de0, bound, 1e-3) <= 1.0 {
            assert_eq!(clean_run(&c), (0.0, 0.0), "bound {bound}");
        }
    }
}

#[test]
fn a_stoppable_state_never_saturates() {
    // Just inside the grid limit: stoppable, and never saturated. The old law's test
    // (ė² ≤ 2 A |e| with a 1% reserve) missed the grid's extra room and saturated here.
    let (alpha, h, bound) = (30.0, 1e-3, 40.0);
    for v in [0.0123, 0.04, 1.03, 3.33, 17.0] {
        let e = grid_limit(v, bound, h) * (1.0 + 1e-9);
        let c = case(alpha, h, bound, e, -v);
        assert!(!laws(&c, 5_000).contains(&Law::Saturated), "v = {v}");
        let (crossing, growth) = clean_run(&c);
        assert!(crossing <= CROSSING_TOLERANCE && growth <= GROWTH_TOLERANCE);
    }
    // Stoppable in continuous time (ė² < 2 A |e|) but not on the grid: it saturates and
    // crosses by exactly D − |e|, the least possible.
    let v = 3.33;
    let e = v * v / (2.0 * bound) * (1.0 + 1e-6);
    let c = case(alpha, h, bound, e, -v);
    assert!(laws(&c, 1).contains(&Law::Saturated));
    let run = full_run(&c, LIMITS);
    assert_eq!(run.outcome.violation, None, "{run:?}");
}

#[test]
fn finite_output_for_every_finite_input() {
    // The fuzzer's case: α h = 4.6e24 is now rejected where the law is built.
    assert!(Oaca::new(1.5e29, 3.05e-5).is_err());
    // With α h within range, the same magnitudes give a finite command within the bound.
    for (alpha, h, bound) in [
        (1.5e29, 3e-30, f64::INFINITY),
        (1.5e29, 3e-30, 1e300),
        (1.0, 1e-3, 100.0),
    ] {
        let law = Oaca::new(alpha, h)
            .unwrap()
            .with_accel_bound(bound)
            .unwrap();
        let mut axis = StatefulOaca::new(law);
        for (e, de) in [
            (-1.28e294, 8.37e298),
            (f64::MAX, -f64::MAX),
            (-f64::MIN_POSITIVE, f64::MAX),
            (5e-324, -5e-324),
            (0.0, f64::MAX),
            // Found by the fuzz target: in the region with ė² overflowing, ė²/2e was ∞/∞.
            (1e308, -1e308),
            (-1.7415168375158954e308, 8.029891305820033e283),
        ] {
            for c in [law.update(e, de), axis.update(e, de)] {
                assert!(c.error_acceleration.is_finite(), "{c:?} at ({e}, {de})");
                assert!(c.error_acceleration.abs() <= bound);
            }
        }
    }
}

// Found by the adversarial review of the claim.

#[test]
fn a_long_stop_from_the_boundary_of_s_crosses_by_the_plants_rounding_only() {
    // Starts exactly on the boundary of S (checked in exact arithmetic) with stops of 1.5e5
    // and 8.6e5 periods at the bound: no room to spare, so the plant's rounding walks the
    // state across by up to 1.8e-12 and 2.6e-11 of it. The statement allows ε per period
    // spent at the bound.
    for (alpha, h, bound, e0, de0) in [
        (10.0, 1e-3, 40.0, 450003.0000100001, -6000.02),
        (
            222.99731631886334,
            0.002578782709604042,
            4.1981493840318116e-64,
            1.0251128341990193e-57,
            -9.277474670894622e-61,
        ),
    ] {
        let c = case(alpha, h, bound, e0, de0);
        let run = full_run(&c, LIMITS);
        assert_eq!(run.outcome.violation, None, "{run:?}");
        let periods_at_bound = -de0 / (bound * h);
        assert!(
            run.outcome.crossing <= f64::EPSILON * periods_at_bound,
            "{run:?}"
        );
    }
}

#[test]
fn a_rate_left_after_a_stops_last_period_is_removed() {
    // The last period lands on e = 0 with the rounding residual ė = −1.1e-13 left. Seen
    // afresh that is a departure on the far side; at α h = 1e-8 PD let it drift to 5e-10
    // of the error. The axis removes the residual the way the last period meant to.
    let c = case(1e-6, 0.01, f64::INFINITY, 4.475300000000001, -895.06);
    let (crossing, growth) = clean_run(&c);
    assert!(crossing <= CROSSING_TOLERANCE && growth <= GROWTH_TOLERANCE);
    let tail = laws(&c, 20_000);
    assert_eq!(tail[..2], [Law::Cea, Law::Stop], "{tail:?}");
}

#[test]
fn the_covered_set_beyond_f64_in_grid_units() {
    // e / (A h²) = 1e310 overflows: the stop needs D = 5e99 ≫ e, so the state is uncovered
    // (the grid arithmetic used to return f64::MAX there and call it covered).
    let law = Oaca::new(1e-3, 1.0)
        .unwrap()
        .with_accel_bound(1e-300)
        .unwrap();
    assert!(!law.covers(1e10, -1e-100));
    assert!(law.covers(1e10, -1e-156));
    assert_eq!(law.update(1e10, -1e-100).law, Law::Saturated);
}

// Found by the second adversarial review.

/// Runs `axis` from `(e, de)` on a plant that realizes `gain` times the commanded error
/// acceleration, and returns the deepest excursion past zero against `side`.
fn crossing_on(
    mut axis: StatefulOaca,
    (mut e, mut de): (f64, f64),
    side: f64,
    gain: f64,
    periods: usize,
) -> f64 {
    let h = axis.law().period();
    let mut worst = 0.0_f64;
    for _ in 0..periods {
        let a = gain * axis.update(e, de).error_acceleration;
        (e, de) = (e + de * h + 0.5 * a * h * h, de + a * h);
        worst = worst.max(-side * e);
    }
    worst
}

#[test]
fn a_jump_after_a_stops_last_period_is_a_new_approach() {
    // The last period of a stop, then a reference jump to a state outside S: the axis must
    // brake as a fresh one would, and cross by the least amount, not 3.7 times more.
    let law = Oaca::new(20.0, 1e-3)
        .unwrap()
        .with_accel_bound(100.0)
        .unwrap();
    let mut axis = StatefulOaca::new(law);
    assert_eq!(axis.update(5e-5, -0.1).error_acceleration, 100.0);
    let (e, de) = (1e-3, -2.0);
    assert_eq!(axis.update(e, de).law, Law::Saturated);
    let least = grid_limit(2.0, 100.0, 1e-3) - e;
    let h = 1e-3;
    let a = 100.0;
    let (e1, de1) = (e + de * h + 0.5 * a * h * h, de + a * h);
    let crossing = crossing_on(axis, (e1, de1), 1.0, 1.0, 400);
    assert!(
        (crossing - least).abs() <= 1e-9 * least,
        "{crossing} vs {least}"
    );
}

#[test]
fn a_real_plants_residual_after_a_stop_is_removed() {
    // A plant that realizes 0.999999 of the command, at α h = 1e-4, from just inside the
    // grid limit: the stop ends with the margin's clamp, and the plant leaves a rate that
    // PD let drift to 1.55e-2 of the error. The axis removes it the period after.
    let (alpha, h, bound) = (0.1, 1e-3, 100.0);
    let law = Oaca::new(alpha, h)
        .unwrap()
        .with_accel_bound(bound)
        .unwrap();
    for share in [0.0, 1e-7] {
        let e0 = grid_limit(0.05, bound, h) * (1.0 + share);
        let crossing = crossing_on(StatefulOaca::new(law), (e0, -0.05), 1.0, 0.999999, 200_000);
        assert!(crossing <= 1e-5 * e0, "{share}: {:e} of e0", crossing / e0);
    }
}

#[test]
fn a_long_stops_clamp_is_labelled_stop() {
    // 1e8 periods at the bound: the clamp moves the clipped PD (−1) to the bound (+1); the
    // label compared the move with a length's rounding and called it `pd`.
    let law = Oaca::new(400.0, 1e-3)
        .unwrap()
        .with_accel_bound(1.0)
        .unwrap();
    let c = law.update(5e9, -1e5);
    assert_eq!((c.error_acceleration, c.law), (1.0, Law::Stop));
}

// Found by the third adversarial review, on plants 0.1% short of the command.

#[test]
fn a_rate_jump_after_a_last_period_keeps_the_crossing_in_memory() {
    // A last period (α = 10, no bound), then the reference brings the same approach again.
    // Removing it as a leftover forgot the approach, and the plant's shortfall then crossed
    // by 0.15 of the error at α h = 1e-2, 70 times what a fresh axis does.
    let law = Oaca::new(10.0, 1e-3).unwrap();
    let mut axis = StatefulOaca::new(law);
    axis.update(1.5e-3, -3.0);
    let jumped = crossing_on(axis, (1.5e-3, -3.0), 1.0, 0.999, 3_000);
    let fresh = crossing_on(StatefulOaca::new(law), (1.5e-3, -3.0), 1.0, 0.999, 3_000);
    assert!(jumped <= 1.01 * fresh + 1e-18, "{jumped:e} vs {fresh:e}");
    // The shortfall of the last hard period is the least any axis can cross by: 2e-3 e0.
    assert!(fresh <= 2.5e-3 * 1.5e-3, "{fresh:e}");
}

#[test]
fn what_a_short_plant_leaves_is_removed_until_it_is_gone() {
    // Each removal of a last period's leftover leaves 1e-3 of it on this plant. One removal
    // only let the rest drift under PD for 1/α h periods: 1.6e-2 of the error at α h = 1e-4.
    // Removed until it is gone, the crossing is the last hard period's shortfall, 2e-3 e0,
    // whatever α is.
    for alpha in [10.0, 0.1] {
        let law = Oaca::new(alpha, 1e-3).unwrap();
        let crossing = crossing_on(StatefulOaca::new(law), (1.5e-3, -3.0), 1.0, 0.999, 300_000);
        assert!(
            crossing <= 2.5e-3 * 1.5e-3,
            "α = {alpha}: {:e} of e0",
            crossing / 1.5e-3
        );
    }
}
