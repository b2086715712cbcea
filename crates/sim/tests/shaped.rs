//! The Ruckig-shaped step reference along jump sequences: within its limits, continuous in
//! position, velocity and acceleration across every jump, and at each target at rest in
//! the end.

use oaca_sim::trajectory::{MotionLimits, Shaped};
use oaca_sim::Trajectory;
use proptest::prelude::*;

/// The sampling step of the checks (s).
const DT: f64 = 1e-4;
/// Relative tolerance on the velocity and acceleration limits.
const LIMIT_TOLERANCE: f64 = 1e-9;
/// Relative tolerance on the jerk limit, from finite differences of the acceleration
/// (its rounding, about 1e-15 of the acceleration, over DT).
const JERK_TOLERANCE: f64 = 1e-6;

struct Samples {
    t: Vec<f64>,
    p: Vec<Vec<f64>>,
    v: Vec<Vec<f64>>,
    a: Vec<Vec<f64>>,
}

fn sample(s: &Shaped, t: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = s.dim();
    let (mut p, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    s.sample(t, &mut p, &mut v, &mut a);
    (p, v, a)
}

fn samples(s: &Shaped, from: f64, to: f64) -> Samples {
    let steps = ((to - from) / DT).ceil() as usize;
    let mut out = Samples {
        t: Vec::new(),
        p: Vec::new(),
        v: Vec::new(),
        a: Vec::new(),
    };
    for k in 0..=steps {
        let t = from + k as f64 * DT;
        let (p, v, a) = sample(s, t);
        out.t.push(t);
        out.p.push(p);
        out.v.push(v);
        out.a.push(a);
    }
    out
}

/// Every check of the module on one jump sequence; `points` has `dim` values per time.
fn check(times: &[f64], points: &[f64], limits: &MotionLimits) {
    let dim = limits.velocity.len();
    let s = Shaped::new(times.to_vec(), points.to_vec(), dim, limits.clone()).unwrap();
    let point = |k: usize| &points[k * dim..(k + 1) * dim];
    let last = times.len() - 1;
    let end = times[last] + s.duration(last).unwrap_or(0.0);
    assert_eq!(s.discontinuities(), &times[1..]);

    // Before the first time, and up to the second, the first point holds at rest.
    for t in [times[0] - 1.0, times[0], 0.5 * (times[0] + times[1])] {
        let (p, v, a) = sample(&s, t);
        assert_eq!(p, point(0), "t = {t}");
        assert!(v.iter().chain(&a).all(|&x| x == 0.0), "t = {t}");
        let mut target = vec![0.0; dim];
        assert!(s.target(t, &mut target));
        assert_eq!(target, point(0));
    }

    let r = samples(&s, times[0], end + 0.01);
    let (vmax, amax, jmax) = (&limits.velocity, &limits.acceleration, &limits.jerk);
    for k in 0..r.t.len() {
        for i in 0..dim {
            assert!(
                r.v[k][i].abs() <= vmax[i] * (1.0 + LIMIT_TOLERANCE),
                "axis {i} at t = {}: v = {} beyond {}",
                r.t[k],
                r.v[k][i],
                vmax[i]
            );
            assert!(
                r.a[k][i].abs() <= amax[i] * (1.0 + LIMIT_TOLERANCE),
                "axis {i} at t = {}: a = {} beyond {}",
                r.t[k],
                r.a[k][i],
                amax[i]
            );
            if k > 0 {
                // Continuous everywhere at this resolution: the differences are bounded by
                // the limits of the next derivative.
                let d = |x: &[Vec<f64>]| (x[k][i] - x[k - 1][i]).abs();
                let slack = slack();
                assert!(d(&r.p) <= vmax[i] * DT * slack, "p jumps at {}", r.t[k]);
                assert!(d(&r.v) <= amax[i] * DT * slack, "v jumps at {}", r.t[k]);
                let jerk = d(&r.a) / DT;
                assert!(
                    jerk <= jmax[i] * slack + 1e-9,
                    "axis {i} at t = {}: jerk {jerk} beyond {}",
                    r.t[k],
                    jmax[i]
                );
            }
        }
    }

    // Across every jump time, finer: the state at t_k continues the one just before it
    // (a step of any of p, v, a would show far above these bounds).
    let h = 1e-6;
    for &tk in &times[1..] {
        let (p0, v0, a0) = sample(&s, tk - h);
        let (p1, v1, a1) = sample(&s, tk);
        for i in 0..dim {
            let p_expected = p0[i] + v0[i] * h + 0.5 * a0[i] * h * h;
            assert!((p1[i] - p_expected).abs() < 1e-12, "p at {tk}");
            assert!(
                (v1[i] - (v0[i] + a0[i] * h)).abs() < jmax[i] * h * h + 1e-12,
                "v at {tk}"
            );
            assert!((a1[i] - a0[i]).abs() <= jmax[i] * h * slack(), "a at {tk}");
        }
    }

    // Every axis ends at the last target, exactly and at rest (`end` itself may round to
    // just inside the motion).
    for t in [end + 1e-9, end + 0.5] {
        let (p, v, a) = sample(&s, t);
        assert_eq!(p, point(last), "t = {t}");
        assert!(v.iter().chain(&a).all(|&x| x == 0.0), "t = {t}");
    }
    // Just before: there within Ruckig's precision of the final state (1e-8), which is as
    // far as holding the point exactly moves the reference.
    let (p, v, _) = sample(&s, end - 1e-7);
    for i in 0..dim {
        assert!((p[i] - point(last)[i]).abs() < 1e-8, "axis {i}: {p:?}");
        assert!(v[i].abs() < 1e-8, "axis {i}: {v:?}");
    }
}

fn slack() -> f64 {
    1.0 + JERK_TOLERANCE
}

fn limits(v: &[f64], a: &[f64], j: &[f64]) -> MotionLimits {
    MotionLimits {
        velocity: v.to_vec(),
        acceleration: a.to_vec(),
        jerk: j.to_vec(),
    }
}

#[test]
fn a_reversal_while_moving_stays_within_the_limits_and_continuous() {
    // Two axes: out by 1 and 0.5 from t = 0.2, back at t = 0.5 while still moving (the
    // move takes about 1 s), then a last step while the reversal runs.
    let times = [0.2, 0.5, 0.8, 1.1];
    let points = [0.0, 0.0, 1.0, 0.5, 0.0, 0.0, -0.3, 0.8];
    let l = limits(&[2.0, 1.5], &[4.0, 3.0], &[30.0, 20.0]);
    let s = Shaped::new(times.to_vec(), points.to_vec(), 2, l.clone()).unwrap();
    // At the reversal the reference is still on its way out.
    let (p, v, _) = sample(&s, 0.8);
    assert!(p[0] > 0.0 && p[0] < 1.0 && v[0] > 0.0, "{p:?} {v:?}");
    check(&times, &points, &l);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random jumps of three axes, some before the motion before has arrived.
    #[test]
    fn random_jump_sequences_keep_the_limits_and_arrive_at_rest(
        start in -1.0..1.0_f64,
        gaps in prop::collection::vec(0.05..1.0_f64, 1..5),
        values in prop::collection::vec(-1.5..1.5_f64, 18),
        v in prop::collection::vec(0.5..3.0_f64, 3),
        a in prop::collection::vec(1.0..10.0_f64, 3),
        j in prop::collection::vec(5.0..100.0_f64, 3),
    ) {
        let mut times = vec![start];
        for g in &gaps {
            times.push(times.last().unwrap() + g);
        }
        let points = &values[..3 * times.len()];
        check(&times, points, &limits(&v, &a, &j));
    }
}
