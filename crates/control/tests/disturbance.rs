//! OACA planned for a bounded disturbance (`docs/guarantee.md` §12): the closed forms the
//! statement rests on, exactly. `oaca verify axis --disturbance` checks the rest at scale.

use oaca_control::{Law, Oaca, Param, StatefulOaca};

fn law(alpha: f64, h: f64, bound: f64, margin: f64, delta: f64) -> Oaca {
    Oaca::new(alpha, h)
        .and_then(|l| l.with_accel_bound(bound))
        .and_then(|l| l.with_margin(margin))
        .and_then(|l| l.with_disturbance(delta))
        .unwrap()
}

/// One period of `ë = u + w`, `w` constant.
fn step(e: f64, de: f64, u: f64, w: f64, h: f64) -> (f64, f64) {
    (e + de * h + 0.5 * (u + w) * h * h, de + (u + w) * h)
}

#[test]
fn a_disturbance_the_planned_braking_cannot_beat_is_refused_in_any_order() {
    let (a, m) = (16.0, 0.5);
    // (1 − m) A = 8: 8 is refused, just below is accepted.
    assert!(law(20.0, 1e-3, a, m, 7.999).disturbance() == 7.999);
    let refused = |r: Result<Oaca, oaca_control::ParamError>| r.unwrap_err().param;
    let base = Oaca::new(20.0, 1e-3).unwrap();
    let d = Param::Disturbance;
    let built = base.with_accel_bound(a).and_then(|l| l.with_margin(m));
    assert_eq!(refused(built.and_then(|l| l.with_disturbance(8.0))), d);
    // Set first, then the bound or the margin that makes it too large.
    let first = base.with_disturbance(16.0).unwrap();
    assert_eq!(refused(first.with_accel_bound(a)), d);
    let bounded = base
        .with_disturbance(10.0)
        .and_then(|l| l.with_accel_bound(a));
    assert_eq!(refused(bounded.and_then(|l| l.with_margin(m))), d);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(refused(base.with_disturbance(bad)), d, "{bad}");
    }
    // No bound: any finite δ.
    assert!(base.with_disturbance(1e300).is_ok());
}

#[test]
fn the_band_is_delta_h_squared_up_to_a_third_of_the_planned_braking_and_then_grows() {
    let h = 1e-2;
    // δ ≤ A_p/3: λ = 0, ρ_T = δh².
    assert_eq!(law(10.0, h, 30.0, 0.0, 10.0).band(), 10.0 * h * h);
    // Above: λ = (3 − A_p/δ)/2 and ρ_T = δh²/(1 − λ) = 2δ²h²/(A_p − δ).
    let band = law(10.0, h, 20.0, 0.5, 9.0).band();
    assert!((band - 2.0 * 81.0 * h * h / 1.0).abs() <= 1e-15, "{band}");
    assert_eq!(law(10.0, h, 20.0, 0.0, 0.0).band(), 0.0);
}

#[test]
fn the_room_law_is_the_two_period_deadbeat_and_the_pure_push_on_reaches_the_band_exactly() {
    let (h, delta) = (1e-2, 2.0);
    let law = law(10.0, h, 100.0, 0.0, delta);
    let band = delta * h * h;
    // Without w, from inside T: at rest on zero after two periods.
    let (mut e, mut de) = (0.3 * band, 0.1 * delta * h);
    for _ in 0..2 {
        let c = law.update(e, de);
        assert_eq!(c.law, Law::Band);
        (e, de) = step(e, de, c.error_acceleration, 0.0, h);
    }
    assert!(
        e.abs() <= 1e-15 * band && de.abs() <= 1e-15 * delta * h,
        "{e} {de}"
    );
    // From rest on zero, w ≡ −δ: two periods reach −δh², and the band holds it there.
    let (mut e, mut de) = (0.0, 0.0);
    let mut lowest = 0.0_f64;
    for _ in 0..50 {
        let c = law.update(e, de);
        assert_eq!(c.law, Law::Band);
        assert!(c.error_acceleration.abs() <= 3.0 * delta * (1.0 + 1e-12));
        (e, de) = step(e, de, c.error_acceleration, -delta, h);
        lowest = lowest.min(e);
        assert!(de.abs() <= 2.0 * delta * h * (1.0 + 1e-12));
    }
    assert!((lowest + band).abs() <= 1e-12 * band, "{lowest}");
}

#[test]
fn an_approach_brakes_no_harder_than_a_push_back_can_turn() {
    // Outside T, an approach's command leaves v/h − δ: the worst w cannot turn it back.
    let (h, delta) = (1e-3, 5.0);
    let law = law(40.0, h, 100.0, 0.0, delta);
    for k in 1..200 {
        let v = 0.013 * k as f64;
        for e in [0.5 * v * h + 1e-3, v * v / 150.0 + v * h, 1.0] {
            let c = law.update(e, -v);
            if c.law != Law::Band {
                assert!(c.error_acceleration <= v / h - delta, "e={e} v={v} {c:?}");
            }
        }
    }
}

#[test]
fn against_the_pure_push_on_a_stop_from_the_bound_crosses_by_at_most_the_band() {
    // A long stop at the bound with the margin, w ≡ −δ throughout: it ends in the band.
    let (h, bound, delta) = (1e-3, 50.0, 12.0);
    for margin in [0.0, 0.2, 0.5] {
        let law = law(40.0, h, bound, margin, delta);
        let band = law.band();
        let mut axis = StatefulOaca::new(law);
        let (mut e, mut de) = (0.5, -3.0);
        let mut lowest = f64::INFINITY;
        let mut last = Law::Pd;
        for _ in 0..4000 {
            let c = axis.update(e, de);
            assert!(c.error_acceleration.abs() <= bound);
            (e, de) = step(e, de, c.error_acceleration, -delta, h);
            lowest = lowest.min(e);
            last = c.law;
        }
        assert_eq!(last, Law::Band, "m = {margin}");
        assert!(
            lowest >= -band * (1.0 + 1e-9),
            "m = {margin}: {lowest} vs {band}"
        );
    }
}

#[test]
fn a_joint_pushed_towards_its_limit_keeps_its_range_and_speed() {
    use oaca_control::{AccelRange, JointRange};
    // A law that always asks for full acceleration towards the upper limit, clamped into
    // the viable accelerations; the disturbance pushes towards the limit, or switches.
    let (h, a, delta, v) = (1e-3, 40.0, 8.0, 1.5);
    let reach = AccelRange {
        lower: -a,
        upper: a,
    };
    for margin in [0.0, 0.3] {
        let range = JointRange::new(-1.0, 1.0, v, h, margin)
            .and_then(|r| r.with_disturbance(delta))
            .unwrap();
        for switch_every in [0, 1, 3, 50] {
            let (mut q, mut dq) = (-0.5, 0.0);
            let (mut highest, mut fastest) = (f64::NEG_INFINITY, 0.0_f64);
            for k in 0..3000 {
                let allowed = range.viable(q, dq, reach);
                let u = allowed.clamp(a);
                let towards = switch_every == 0 || (k / switch_every) % 2 == 0;
                let w = if towards { delta } else { -delta };
                // Exact over the period: the extreme of q is at an end or the turning point.
                let acc = u + w;
                let t = -dq / acc;
                if acc != 0.0 && t > 0.0 && t < h {
                    highest = highest.max(q + dq * t + 0.5 * acc * t * t);
                }
                q += dq * h + 0.5 * acc * h * h;
                dq += acc * h;
                highest = highest.max(q);
                fastest = fastest.max(dq.abs());
            }
            assert!(
                highest <= 1.0 + 1e-12,
                "m={margin} every={switch_every}: {highest}"
            );
            assert!(
                fastest <= v * (1.0 + 1e-12),
                "m={margin} every={switch_every}: {fastest}"
            );
            // It used the range: it got within a few periods' travel of the limit.
            assert!(highest > 1.0 - 1e-2, "{highest}");
        }
    }
}

/// The worst crossing of `periods` periods of `w ≡ w0` from `(e, ė)`, at the samples and
/// at the turning points inside the periods, on the side of `e`.
fn pushed(
    axis: &mut dyn FnMut(f64, f64) -> f64,
    (e0, de0): (f64, f64),
    w: f64,
    h: f64,
    periods: u32,
) -> f64 {
    let side = e0.signum();
    let (mut e, mut de) = (e0, de0);
    let mut crossing = 0.0_f64;
    for _ in 0..periods {
        let acc = axis(e, de) + w;
        let t = -de / acc;
        if acc != 0.0 && t > 0.0 && t < h {
            crossing = crossing.max(-side * (e + de * t + 0.5 * acc * t * t));
        }
        (e, de) = step(e, de, acc, 0.0, h);
        crossing = crossing.max(-side * e);
    }
    crossing
}

#[test]
fn without_a_bound_a_push_on_after_a_large_command_does_not_drift_past_zero() {
    // An adversarial review: entering T with u_T ~ 4.5e6 δ, the command's rounding left the
    // state just outside T, and a margin-free reach of 0 · ∞ = NaN let the push-on hold
    // 2δh past zero for ever (4e4 ρ_T in 20,000 periods).
    let (h, delta) = (1e-3, 1e-3);
    let law = law(100.0, h, f64::INFINITY, 0.0, delta);
    let band = law.band();
    for j in 0..200 {
        let start = (1.0, -137.0 * (1.0 + j as f64 * 1e-3));
        let mut axis = StatefulOaca::new(law);
        let mut update = |e, de| axis.update(e, de).error_acceleration;
        let crossing = pushed(&mut update, start, -delta, h, 20_000);
        let tolerance = 1e-9 * band + 1e-12 * 137.0 * h;
        assert!(
            crossing <= band + tolerance,
            "j={j}: {} ρ_T",
            crossing / band
        );
    }
}

#[test]
fn with_a_bound_the_previous_command_rounding_is_inside_t() {
    // An adversarial review: at δ/A = 1e-9 the stateless law read a state its last command's
    // rounding had left just outside T as moving away, and PD let the push-on carry it to
    // its own floor, 4e6 ρ_T past zero. T is widened by that rounding, 4ε A h².
    let (h, bound, delta) = (1e-3, 1e9, 1.0);
    let law = law(1.0, h, bound, 0.0, delta);
    let band = law.band();
    let start = (-47.266679805988026, 94533.3583263131);
    let mut update = |e, de| law.update(e, de).error_acceleration;
    let crossing = pushed(&mut update, start, delta, h, 100_000);
    let widened = 4.0 * f64::EPSILON * bound * h * h;
    let tolerance = 1e-9 * band + widened + 1e-12 * 94533.4 * h;
    assert!(crossing <= band + tolerance, "{} ρ_T", crossing / band);
}

#[test]
fn a_band_below_or_beyond_f64_is_refused() {
    // δ h² underflows or overflows: no band to end in.
    let tiny = Oaca::new(10.0, 1e-3).and_then(|l| l.with_disturbance(1e-320));
    assert_eq!(tiny.unwrap_err().param, Param::Disturbance);
    let huge = Oaca::new(1e-171, 1e170).and_then(|l| l.with_disturbance(1.0));
    assert_eq!(huge.unwrap_err().param, Param::Disturbance);
}

#[test]
fn a_reference_jump_from_the_band_is_tracked_not_finished_as_a_crossing() {
    // In the band, the target jumps to the other side and a residual rate of 1e-12 reads as
    // moving away: the axis once finished that as a crossing, with a braking of
    // max(|ė|/h − δ, 0) = 0 that never ended, and froze (a UR5 joint-step run).
    let (h, delta) = (1e-3, 0.5);
    let mut axis = StatefulOaca::new(law(30.0, h, f64::INFINITY, 0.0, delta));
    let (mut e, mut de) = (0.01, 0.0);
    for _ in 0..2000 {
        let u = axis.update(e, de).error_acceleration;
        (e, de) = step(e, de, u, 0.0, h);
    }
    assert_eq!(axis.update(e, de).law, Law::Band);
    let (mut e, mut de) = (-0.66, -1e-12);
    for _ in 0..3000 {
        let u = axis.update(e, de).error_acceleration;
        (e, de) = step(e, de, u, 0.0, h);
    }
    assert!(e.abs() < 1e-3, "{e}");
}

#[test]
fn a_crossing_finished_under_a_disturbance_comes_to_rest_whatever_the_push() {
    // An adversarial review: finishing a crossing with the approach's braking, |ė|/h − δ,
    // left ė = δh with w = 0 (rounding kept it "moving on") and 2δh with w = +δ, for ever:
    // the axis ran away at a constant rate. Finishing asks δ more than the rate.
    for (alpha, h, bound, margin, delta, before, jump) in [
        (10.0, 0.1, 1.0, 0.0, 0.01, 4, -1e-3),
        (10.0, 1e-3, 1.0, 0.5, 0.15, 300, -1e-6),
        (1e4, 1e-4, 100.0, 0.0, 1e-4, 3, -1e-6),
    ] {
        for w in [0.0, delta, -delta] {
            let law = law(alpha, h, bound, margin, delta);
            let mut axis = StatefulOaca::new(law);
            let (mut e, mut de) = (1.0, 0.0);
            for _ in 0..before {
                let u = axis.update(e, de).error_acceleration;
                (e, de) = step(e, de, u, 0.0, h);
            }
            // The target jumps past the axis; the rate is kept: moving on, past zero.
            e = jump;
            let periods = (50.0 / (alpha * h)) as usize + 2000;
            for _ in 0..periods {
                let u = axis.update(e, de).error_acceleration;
                (e, de) = step(e, de, u, w, h);
            }
            // At rest within PD's own floor against a push of δ, 4δ/α², or the band.
            let floor = (4.0 * delta / (alpha * alpha)).max(law.band()) * 2.0;
            assert!(
                e.abs() <= floor + 1e-9,
                "α={alpha} h={h} w={w}: e = {e}, floor {floor}"
            );
        }
    }
}

#[test]
fn a_settled_axis_whose_target_jumps_behind_it_crosses_by_at_most_the_band() {
    // An adversarial review: settled in the band, the target jumps 1.7 bands to the other
    // side, and w = +δ pushes on: the finishing then cancelled by w ran away 4,000 bands.
    let (alpha, h, bound, delta) = (10.0, 0.01, 10.0, 3.0);
    let law = law(alpha, h, bound, 0.0, delta);
    let band = law.band();
    let mut axis = StatefulOaca::new(law);
    let (mut e, mut de) = (1e-3, 0.0);
    for _ in 0..500 {
        let u = axis.update(e, de).error_acceleration;
        (e, de) = step(e, de, u, 0.0, h);
    }
    let (mut e, mut de) = (-5e-4, 0.0);
    let mut highest = f64::NEG_INFINITY;
    for _ in 0..2000 {
        let u = axis.update(e, de).error_acceleration;
        let acc = u + delta;
        let t = -de / acc;
        if acc != 0.0 && t > 0.0 && t < h {
            highest = highest.max(e + de * t + 0.5 * acc * t * t);
        }
        (e, de) = step(e, de, u, delta, h);
        highest = highest.max(e);
    }
    assert!(highest <= band * (1.0 + 1e-6), "{} bands", highest / band);
}
