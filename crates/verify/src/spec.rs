//! The guarantee as `docs/guarantee.md` states it, written independently of the law.
//!
//! Nothing here calls into the law's own stopping arithmetic: the grid limit is the
//! formula of the statement, and the plant is the exact double integrator.

/// Crossing tolerance, relative to `s`, the largest `|e|` before the approach starts.
pub const CROSSING_TOLERANCE: f64 = 1e-12;
/// Growth tolerance after the approach starts, relative to `s`.
pub const GROWTH_TOLERANCE: f64 = 1e-9;
/// A full run has converged when `|e| ≤ CONVERGED · s`.
pub const CONVERGED: f64 = 1e-9;

/// The grid limit `D = ė²/2A + (A h²/2) f (1 − f)`, `f = frac(|ė| / A h)`; `|ė| h / 2`
/// without a bound.
pub fn grid_limit(speed: f64, bound: f64, period: f64) -> f64 {
    if bound.is_infinite() {
        return 0.5 * speed * period;
    }
    let periods = speed / (bound * period);
    let f = periods - periods.floor();
    speed * (speed / (2.0 * bound)) + 0.5 * bound * period * period * f * (1.0 - f)
}

/// `S = {e ė ≥ 0} ∪ {|e| ≥ D(|ė|)}`, with a slack `slack` on the second condition.
pub fn in_covered_set(e: f64, de: f64, bound: f64, period: f64, slack: f64) -> bool {
    e * de >= 0.0 || e.abs() >= grid_limit(de.abs(), bound, period) - slack
}

/// One period of the exact plant: the acceleration `a` held over `h`.
pub fn step(e: f64, de: f64, a: f64, h: f64) -> (f64, f64) {
    (e + de * h + 0.5 * a * h * h, de + a * h)
}

/// What a held acceleration does inside one period, seen from the side `side` (±1) the
/// approach is on: the lowest `side · e(t)` (negative: a crossing), the highest, and the
/// growth of `|e|` after the period turned towards zero or back away.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Period {
    pub lowest: f64,
    pub highest: f64,
    /// The largest `|e(t2)| − |e(t1)|` over `t1 ≤ t2` in the period, once `e ė < 0` held
    /// at `t1` (zero when `|e|` only falls after the approach starts).
    pub growth_after_approach: f64,
}

/// The period `[0, h]` from `(e, de)` under `a`, seen from `side`.
pub fn period(e: f64, de: f64, a: f64, h: f64, side: f64) -> Period {
    let (x, v, a) = (side * e, side * de, side * a);
    let (x1, _) = step(x, v, a, h);
    // The turning point of the parabola, if inside the period.
    let turn = (a != 0.0 && -v / a > 0.0 && -v / a < h).then(|| {
        let t = -v / a;
        x + v * t + 0.5 * a * t * t
    });
    let mut lowest = x.min(x1);
    let mut highest = x.max(x1);
    if let Some(xt) = turn {
        lowest = lowest.min(xt);
        highest = highest.max(xt);
    }
    // Seen from the approach side `x ≥ 0` is the approach's own side. An approach is
    // `v < 0`; a turn back inside the period (v < 0 < a h + v) makes `x` grow from the
    // turning point to the end.
    let growth_after_approach = match turn {
        Some(xt) if v < 0.0 && xt >= 0.0 => x1 - xt,
        _ => 0.0,
    };
    Period {
        lowest,
        highest,
        growth_after_approach,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The greedy stop, summed period by period.
    fn greedy(speed: f64, bound: f64, h: f64) -> f64 {
        let (mut v, mut d) = (speed, 0.0);
        while v > 0.0 {
            let next = (v - bound * h).max(0.0);
            d += 0.5 * (v + next) * h;
            v = next;
        }
        d
    }

    #[test]
    fn the_grid_limit_is_the_greedy_stop_and_never_below_the_continuous_one() {
        for &(bound, h) in &[(3.0, 0.01), (40.0, 1e-3), (1e4, 1e-4)] {
            for k in 1..300 {
                let v = 0.0113 * k as f64 * bound * h;
                let d = grid_limit(v, bound, h);
                assert!((d - greedy(v, bound, h)).abs() <= 1e-12 * d, "v={v}");
                assert!(d >= v * v / (2.0 * bound) * (1.0 - 1e-15));
                assert!(d <= v * v / (2.0 * bound) + bound * h * h / 8.0 + 1e-15 * d);
            }
        }
        assert_eq!(grid_limit(2.0, f64::INFINITY, 1e-3), 1e-3);
    }

    #[test]
    fn no_held_acceleration_stops_short_of_the_grid_limit() {
        // Brute force over two-period stops: the least travel of any pair of held
        // accelerations within the bound that ends at rest without reversing.
        let (bound, h, v) = (10.0, 0.1, 1.5); // v = 1.5 A h: one full period and a half
        let mut best = f64::INFINITY;
        for i in 0..=1000 {
            let a1 = bound * i as f64 / 1000.0;
            let v1 = v - a1 * h;
            let a2 = v1 / h;
            if v1 >= 0.0 && a2 <= bound {
                best = best.min(0.5 * (v + v1) * h + 0.5 * v1 * h);
            }
        }
        assert!((best - grid_limit(v, bound, h)).abs() < 1e-12, "{best}");
    }

    #[test]
    fn a_turn_back_inside_a_period_is_growth() {
        // From e = 1 approaching at 1, a = 4 turns back at t = 0.25 of h = 1.
        let p = period(1.0, -1.0, 4.0, 1.0, 1.0);
        assert_eq!(p.lowest, 0.875);
        assert_eq!(p.growth_after_approach, 2.0 - 0.875);
        // The same seen from the other side: a crossing.
        let p = period(0.1, -1.0, 0.0, 1.0, 1.0);
        assert!((p.lowest + 0.9).abs() < 1e-15);
    }
}
