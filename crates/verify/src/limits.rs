//! The guarantee with joint limits: the target and a two-sided position range with a
//! speed limit, on one axis in exact error space (`docs/guarantee.md` §11).
//!
//! The joint is `q = −e` (a reference held at 0), so the range `[lower, upper]` holds the
//! target. Each period the law plans with the bound `A`, and its command is clamped to the
//! joint's viable accelerations (`JointRange::viable`, braking with `A`), as the arm's
//! controller does. The run checks, inside the periods too:
//! the joint never leaves its range, its speed never exceeds the limit at a sample, and
//! the target is never crossed. The starts are built on the edges that matter:
//! - [`Edge::Behind`]: moving away from the target towards a limit, within a hair of the
//!   last state that can still stop before it;
//! - [`Edge::AtTarget`]: approaching a target that sits on a limit, or a hair before it;
//! - [`Edge::Speed`]: a speed limit at or a hair above the current speed.

use crate::check::{Outcome, Violation};
use crate::spec::{grid_limit, in_covered_set, step, CROSSING_TOLERANCE, GROWTH_TOLERANCE};
use crate::strata::{draw, Case, Ranges, Stratum, Unit};
use crate::track::Track;
use oaca_control::{AccelRange, JointRange, Oaca, StatefulOaca};

/// Where the start sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Edge {
    Behind,
    AtTarget,
    Speed,
}

impl Edge {
    pub const ALL: [Edge; 3] = [Edge::Behind, Edge::AtTarget, Edge::Speed];

    pub fn name(self) -> &'static str {
        match self {
            Edge::Behind => "limit-behind",
            Edge::AtTarget => "limit-at-target",
            Edge::Speed => "speed-limit",
        }
    }
}

/// A case with a joint range, in the joint's coordinate `q = −e`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LimitedCase {
    pub edge: Edge,
    pub case: Case,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
    /// OACA's margin (and the range's).
    pub margin: f64,
}

fn log_uniform(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    (lo.ln() + u.unit() * (hi.ln() - lo.ln())).exp()
}

/// A share that is exactly 0 a quarter of the time, else log-uniform in `[lo, hi]`.
fn hair(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    if u.unit() < 0.25 {
        0.0
    } else {
        log_uniform(u, lo, hi)
    }
}

/// Draws one limited case at `edge`.
pub fn draw_limited(edge: Edge, u: &mut impl Unit) -> LimitedCase {
    let approaching = [
        Stratum::Region,
        Stratum::OutsideRegion,
        Stratum::KnifeEdge,
        Stratum::GridLimit,
    ];
    let stratum = match edge {
        Edge::Behind => Stratum::MovingAway,
        _ => approaching[(u.unit() * approaching.len() as f64) as usize % approaching.len()],
    };
    let mut case = draw(stratum, u, &Ranges::RUNS);
    if edge == Edge::Behind && (case.e == 0.0 || case.e * case.de <= 0.0) {
        // At rest or at zero: away from the target, up to 10 |e| per period.
        let e = if case.e == 0.0 {
            case.de.abs().max(1.0) * case.period
        } else {
            case.e
        };
        case.e = e;
        // Within 10³ periods of braking at the bound, as the strata's runs are.
        let rate = (e.abs() * log_uniform(u, 1e-3, 10.0) / case.period)
            .min(Ranges::RUNS.max_braking_periods * case.bound * case.period);
        case.de = e.signum() * rate;
    }
    let (q, dq) = (-case.e, -case.de);
    let margin = if u.unit() < 0.5 { 0.0 } else { 0.5 * u.unit() };
    let span = q.abs() + dq.abs() * case.period;
    let mut velocity = f64::INFINITY;
    let (lower, upper) = match edge {
        Edge::Behind => {
            // The limit ahead of the motion, `μ ≥ 1` stop distances away.
            let mu = if u.unit() < 0.5 {
                1.0 + hair(u, 1e-12, 1e-3)
            } else {
                log_uniform(u, 1.0, 10.0)
            };
            let room = mu * grid_limit(dq.abs(), case.bound, case.period);
            if dq > 0.0 {
                (q.min(0.0) - span, q + room)
            } else {
                (q - room, q.max(0.0) + span)
            }
        }
        Edge::AtTarget => {
            // The target on the limit beyond it, or a hair inside the range.
            let beyond = hair(u, 1e-12, 1e-1) * q.abs();
            if dq > 0.0 {
                (q - span, beyond)
            } else {
                (-beyond, q + span)
            }
        }
        Edge::Speed => {
            // At or a hair above the speed, but fast enough to arrive within 10³ periods.
            let speed = dq.abs().max(q.abs() / (1e3 * case.period));
            velocity = speed * (1.0 + hair(u, 1e-12, 1.0));
            (q.min(0.0) - 2.0 * span, q.max(0.0) + 2.0 * span)
        }
    };
    LimitedCase {
        edge,
        case,
        lower,
        upper,
        velocity,
        margin,
    }
}

/// Runs the axis with its joint range until it converges, and checks the whole run. A
/// start the range cannot keep (not viable) or the target cannot (outside `S`) is not
/// checked: `None`.
pub fn limited_run(c: &LimitedCase, max_periods: u64) -> Option<(Outcome, u64)> {
    let case = &c.case;
    let (h, bound) = (case.period, case.bound);
    let law = Oaca::new(case.alpha, h)
        .and_then(|l| l.with_accel_bound(bound))
        .and_then(|l| l.with_margin(c.margin))
        .ok()?;
    let range = JointRange::new(c.lower, c.upper, c.velocity, h, c.margin).ok()?;
    let reach = AccelRange {
        lower: -bound,
        upper: bound,
    };
    let (mut e, mut de) = (case.e, case.de);
    if !range.is_viable(-e, -de, reach) || !in_covered_set(e, de, bound, h, 0.0) {
        return None;
    }
    let mut axis = StatefulOaca::new(law);
    let mut track = Track::new(e);
    // The joint's reach beyond its range, and beyond its speed limit at the samples.
    let (mut beyond, mut overspeed) = (0.0_f64, 0.0_f64);
    let mut command_ok = true;
    let mut periods = 0;
    while periods < max_periods && !track.converged(e, de, h) {
        let joint = range.viable(-e, -de, reach);
        let a = joint
            .mirrored(0.0)
            .clamp(axis.update(e, de).error_acceleration);
        command_ok &= a.is_finite() && a.abs() <= bound;
        // The joint's extremes inside the period: the ends and the turning point.
        let (q, dq, qdd) = (-e, -de, -a);
        let (q1, _) = step(q, dq, qdd, h);
        let mut lowest = q.min(q1);
        let mut highest = q.max(q1);
        let t = -dq / qdd;
        if qdd != 0.0 && t > 0.0 && t < h {
            let turn = q + dq * t + 0.5 * qdd * t * t;
            (lowest, highest) = (lowest.min(turn), highest.max(turn));
        }
        beyond = beyond.max(c.lower - lowest).max(highest - c.upper);
        track.period(e, de, a, h);
        (e, de) = step(e, de, a, h);
        overspeed = overspeed.max(de.abs() - c.velocity);
        periods += 1;
    }
    let s = track.scale();
    // As for the target alone: along a long stop the plant's rounding, about ε per period,
    // decides the last ulps.
    let allowed = CROSSING_TOLERANCE.max(f64::EPSILON * periods as f64);
    let outcome = Outcome {
        violation: if !command_ok {
            Some(Violation::Command)
        } else if !track.converged(e, de, h) {
            Some(Violation::NotConverged)
        } else if beyond > allowed * s || overspeed > allowed * c.velocity.min(s / h) {
            Some(Violation::Limit)
        } else if track.crossing > allowed * s {
            Some(Violation::Crossing)
        } else if track.growth > GROWTH_TOLERANCE * s {
            Some(Violation::Growth)
        } else {
            None
        },
        covered: true,
        crossing: (track.crossing / s).max(beyond.max(0.0) / s),
        growth: track.growth / s,
    };
    Some((outcome, periods))
}
