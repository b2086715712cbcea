//! The checks: one period from a state (the induction step), and a full run.

use crate::spec::{grid_limit, in_covered_set, period, step, CROSSING_TOLERANCE, GROWTH_TOLERANCE};
use crate::strata::Case;
use crate::track::Track;
use oaca_control::{Law, Oaca, ParamError, StatefulOaca};

/// What broke, if anything.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Violation {
    /// The command is not finite, or beyond the bound.
    Command,
    /// The error crossed zero by more than the tolerance.
    Crossing,
    /// `|e|` grew after the approach started, by more than the tolerance.
    Growth,
    /// From `S`, the next state is outside `S`.
    LeftCoveredSet,
    /// From `S`, the law reported `saturated`.
    Saturated,
    /// Outside `S`, the law did not brake as hard as allowed without turning back, or a
    /// run crossed by more than the least possible amount.
    NotLeastCrossing,
    /// A full run had not converged by its cap.
    NotConverged,
    /// A joint left its position range, or exceeded its speed limit at a sample.
    Limit,
}

impl Violation {
    pub fn name(self) -> &'static str {
        match self {
            Violation::Command => "command",
            Violation::Crossing => "crossing",
            Violation::Growth => "growth",
            Violation::LeftCoveredSet => "left-S",
            Violation::Saturated => "saturated-from-S",
            Violation::NotLeastCrossing => "not-least-crossing",
            Violation::NotConverged => "not-converged",
            Violation::Limit => "limit",
        }
    }
}

/// The outcome of one check, with the margins the campaign reports as worst cases: all
/// relative to the scale `s`, and positive where a tolerance is being used up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub violation: Option<Violation>,
    /// Whether the state was in `S` (by the statement's own `D`).
    pub covered: bool,
    /// The deepest excursion past zero, relative to `s` (uncovered states: beyond the
    /// least possible one).
    pub crossing: f64,
    /// The largest growth after the approach started, relative to `s`.
    pub growth: f64,
}

impl Outcome {
    /// The case's parameters were refused where the law is built.
    fn refused() -> Self {
        Self {
            violation: Some(Violation::Command),
            covered: false,
            crossing: 0.0,
            growth: 0.0,
        }
    }
}

fn law_for(case: &Case) -> Result<Oaca, ParamError> {
    Oaca::new(case.alpha, case.period)?.with_accel_bound(case.bound)
}

/// The grid limit's deficit `D − |e|` of an approaching state, relative to `scale`
/// (negative inside `S`).
fn deficit(e: f64, de: f64, case: &Case) -> f64 {
    grid_limit(de.abs(), case.bound, case.period) - e.abs()
}

/// One period of the stateless law from the case's state: the induction step.
pub fn one_period(case: &Case) -> Outcome {
    let Ok(law) = law_for(case) else {
        return Outcome::refused();
    };
    let (e, de, h, bound) = (case.e, case.de, case.period, case.bound);
    let command = law.update(e, de);
    let a = command.error_acceleration;
    let side = if e != 0.0 { e.signum() } else { de.signum() };
    let inside = period(e, de, a, h, side);
    let scale = inside.highest.max(e.abs()).max(f64::MIN_POSITIVE);
    let covered = in_covered_set(e, de, bound, h, 0.0);
    let mut out = Outcome {
        violation: None,
        covered,
        crossing: (-inside.lowest).max(0.0) / scale,
        growth: inside.growth_after_approach / scale,
    };
    let mut fail = |v: Violation| out.violation = out.violation.or(Some(v));
    if !a.is_finite() || a.abs() > bound {
        fail(Violation::Command);
    }
    // The growth inside one period only comes from a turn back: both states must avoid it.
    if out.growth > GROWTH_TOLERANCE {
        fail(Violation::Growth);
    }
    // Rounding decides within a hair of the boundary of S: there both verdicts are right.
    let margin = deficit(e, de, case) / scale;
    let on_the_edge = e * de < 0.0 && margin.abs() <= CROSSING_TOLERANCE;
    if covered {
        if out.crossing > CROSSING_TOLERANCE {
            fail(Violation::Crossing);
        }
        let (e1, de1) = step(e, de, a, h);
        if !in_covered_set(e1, de1, bound, h, CROSSING_TOLERANCE * scale) {
            fail(Violation::LeftCoveredSet);
        }
        if command.law == Law::Saturated && !on_the_edge {
            fail(Violation::Saturated);
        }
    } else {
        // Outside S: brake as hard as allowed without turning back, min(A, |ė|/h).
        let brake = -de.signum() * (de.abs() / h).min(bound);
        let least = (a - brake).abs() <= 1e-12 * brake.abs();
        if !least || (command.law != Law::Saturated && !on_the_edge) {
            fail(Violation::NotLeastCrossing);
        }
        out.crossing = 0.0;
    }
    out
}

/// A full run's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunLimits {
    /// The most periods a run may take to converge.
    pub max_periods: u64,
}

/// A full run's outcome: the [`Outcome`] margins over the whole run, and its length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOutcome {
    pub outcome: Outcome,
    pub periods: u64,
}

/// Runs the stateful axis from the case's state on the exact plant until `|e|` and
/// `|ė| h` fall below `CONVERGED · s`, and checks the whole trajectory, inside periods
/// too: no crossing and no growth after the approach starts. From outside `S` the crossing
/// must be the least possible, `D − |e0|`, and the growth no more than it.
pub fn full_run(case: &Case, limits: RunLimits) -> RunOutcome {
    let law = law_for(case).and_then(|l| l.with_position_tolerance(case.tolerance));
    let Ok(law) = law else {
        return RunOutcome {
            outcome: Outcome::refused(),
            periods: 0,
        };
    };
    let (h, bound) = (case.period, case.bound);
    let covered = in_covered_set(case.e, case.de, bound, h, 0.0);
    let least_crossing = if covered {
        0.0
    } else {
        deficit(case.e, case.de, case)
    };
    let mut axis = StatefulOaca::new(law);
    let mut track = Track::new(case.e);
    let (mut e, mut de) = (case.e, case.de);
    let mut command_ok = true;
    let mut periods = 0;
    let mut at_bound = 0;
    // A saturated stop must finish before the run may end: its last period decides the
    // crossing. (From S the induction step covers whatever follows convergence.)
    let mut stopping = true;
    while periods < limits.max_periods && (stopping || !track.converged(e, de, h)) {
        let command = axis.update(e, de);
        let a = command.error_acceleration;
        stopping = command.law == Law::Saturated;
        command_ok &= a.is_finite() && a.abs() <= bound;
        at_bound += u64::from(a.abs() == bound);
        track.period(e, de, a, h);
        (e, de) = step(e, de, a, h);
        periods += 1;
    }
    let s = track.scale();
    let crossing = track.crossing / s;
    let growth = track.growth / s;
    let mut outcome = Outcome {
        violation: None,
        covered,
        crossing,
        growth,
    };
    // A start within rounding of the boundary of S has no room to spare: along its stop at
    // the bound the plant's own rounding, about ε per period, decides the last ulps.
    let allowed_crossing = CROSSING_TOLERANCE.max(f64::EPSILON * at_bound as f64);
    outcome.violation = if !command_ok {
        Some(Violation::Command)
    } else if stopping || !track.converged(e, de, h) {
        Some(Violation::NotConverged)
    } else if covered {
        if crossing > allowed_crossing {
            Some(Violation::Crossing)
        } else if growth > GROWTH_TOLERANCE {
            Some(Violation::Growth)
        } else {
            None
        }
    } else {
        let least = least_crossing / s;
        outcome.crossing = (crossing - least).abs();
        outcome.growth = (growth - least).max(0.0);
        let allowed = allowed_crossing.max(1e-12 * least);
        if outcome.crossing > allowed {
            Some(Violation::NotLeastCrossing)
        } else if outcome.growth > GROWTH_TOLERANCE {
            Some(Violation::Growth)
        } else {
            None
        }
    };
    RunOutcome { outcome, periods }
}
