//! OACA, the Overshoot Avoiding Control Algorithm, for one axis in error space.
//!
//! The law is specified, with its proof, in `docs/guarantee.md` §4-5; `docs/controller.md`
//! gives the decisions behind it. [`Oaca`] is the pure law (`&self`): the article's
//! acceleration clamped into the held accelerations that keep a stop on the sample grid.
//! [`StatefulOaca`] adds one period of memory to finish what the last command meant.

use crate::grid::{Grid, GridStop, RobustGrid, ROUNDING_MARGIN};
use crate::limits::AccelRange;
use crate::pd::{in_overshoot_region, pd_error_acceleration};
use crate::terminal::Terminal;

/// The largest `α h` accepted: the guarantee is proven and tested up to here.
pub const MAX_ALPHA_PERIOD: f64 = 1.0;

/// The largest margin accepted: beyond it the inflated CEA no longer ends a stop in finite
/// time (`docs/guarantee.md` §11).
pub const MAX_MARGIN: f64 = 0.5;

/// The law applied on one axis during one period.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Law {
    /// The PD acceleration (clipped to the bound), applied as is.
    Pd = 0,
    /// Constant Error Acceleration, `ë = ė² / 2e`: brings `e` and `ė` to zero together.
    Cea = 1,
    /// The article's law moved to the nearest held acceleration that keeps a stop on the
    /// sample grid feasible without turning back: the final periods of a stop.
    Stop = 2,
    /// No held acceleration within the bound avoids a crossing: braking as hard as
    /// allowed without turning back, which crosses by the least possible amount.
    Saturated = 3,
    /// PD with an integral term: the independent-joint baseline's PID, never OACA's.
    Pid = 4,
    /// Under a bounded disturbance, the room law of the terminal set: the band around zero
    /// a stop ends in, since no law both approaches for ever and never crosses
    /// (`docs/guarantee.md` §12).
    Band = 5,
}

impl Law {
    pub const ALL: [Law; 6] = [
        Law::Pd,
        Law::Cea,
        Law::Stop,
        Law::Saturated,
        Law::Pid,
        Law::Band,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Law::Pd => "pd",
            Law::Cea => "cea",
            Law::Stop => "stop",
            Law::Saturated => "saturated",
            Law::Pid => "pid",
            Law::Band => "band",
        }
    }
}

/// One period's command for one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OacaCommand {
    /// The error acceleration `ë*` to hold over the period.
    pub error_acceleration: f64,
    pub law: Law,
}

/// A parameter of a law of this crate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Param {
    Alpha,
    Period,
    AccelBound,
    PositionTolerance,
    Margin,
    Disturbance,
    /// A joint's position range ([`JointRange`](crate::JointRange)).
    Position,
    /// A joint's speed limit.
    Velocity,
}

impl Param {
    /// The parameter's name, as the builders spell it.
    pub fn name(self) -> &'static str {
        match self {
            Param::Alpha => "alpha",
            Param::Period => "period",
            Param::AccelBound => "accel_bound",
            Param::PositionTolerance => "position_tolerance",
            Param::Margin => "margin",
            Param::Disturbance => "disturbance",
            Param::Position => "position",
            Param::Velocity => "velocity",
        }
    }
}

/// An invalid parameter, and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamError {
    pub param: Param,
    pub reason: &'static str,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.param.name(), self.reason)
    }
}

impl std::error::Error for ParamError {}

/// OACA for one axis: immutable parameters, no state between periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oaca {
    alpha: f64,
    period: f64,
    accel_bound: f64,
    position_tolerance: f64,
    margin: f64,
    disturbance: f64,
}

/// The error accelerations one period may command, seen from the side where `e ≥ 0`
/// (positive brakes an approach), and the braking bound its stops are planned with.
#[derive(Clone, Copy, Debug)]
struct Authority {
    /// `ë ≤ brake`.
    brake: f64,
    /// `ë ≥ −push`.
    push: f64,
    grid: Grid,
    /// The terminal set, under a disturbance the planned authority beats.
    terminal: Option<Terminal>,
}

impl Authority {
    fn clamp(&self, a: f64) -> f64 {
        a.max(-self.push).min(self.brake)
    }
}

/// Everything one axis of OACA is built from: [`build`](Self::build) is the one place the
/// law's parameters are checked and put together.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OacaParams {
    /// The critically damped gain α (1/s).
    pub alpha: f64,
    /// The control period `h` (s).
    pub period: f64,
    /// Bound on `|ë|` (axis units/s²); `f64::INFINITY` for none.
    pub accel_bound: f64,
    /// The arrival box ([`Oaca::with_position_tolerance`]).
    pub position_tolerance: f64,
    /// The share of the braking bound held back ([`Oaca::with_margin`]).
    pub margin: f64,
    /// The bound on the acceleration error the stops are planned for
    /// ([`Oaca::with_disturbance`]).
    pub disturbance: f64,
}

impl OacaParams {
    /// Gain and period, with no bound, no arrival box and no margin.
    pub fn new(alpha: f64, period: f64) -> Self {
        Self {
            alpha,
            period,
            accel_bound: f64::INFINITY,
            position_tolerance: 0.0,
            margin: 0.0,
            disturbance: 0.0,
        }
    }

    /// The law, or the first parameter that is out of range.
    pub fn build(&self) -> Result<Oaca, ParamError> {
        Oaca::new(self.alpha, self.period)?
            .with_accel_bound(self.accel_bound)?
            .with_position_tolerance(self.position_tolerance)?
            .with_margin(self.margin)?
            .with_disturbance(self.disturbance)
    }
}

impl Oaca {
    /// Critically damped gain `alpha` (1/s) and control period `period` (s), with
    /// `alpha · period ≤ 1`, no acceleration bound, no position tolerance and no margin.
    pub fn new(alpha: f64, period: f64) -> Result<Self, ParamError> {
        check_gain(alpha)?;
        check_period(period)?;
        if alpha * period > MAX_ALPHA_PERIOD {
            return Err(ParamError {
                param: Param::Alpha,
                reason: "times the period must be at most 1 (the guarantee's range)",
            });
        }
        Ok(Self {
            alpha,
            period,
            accel_bound: f64::INFINITY,
            position_tolerance: 0.0,
            margin: 0.0,
            disturbance: 0.0,
        })
    }

    /// Bound on `|ë|` (axis units/s²); `f64::INFINITY` for none.
    pub fn with_accel_bound(mut self, bound: f64) -> Result<Self, ParamError> {
        if bound.is_nan() || bound <= 0.0 {
            return Err(ParamError {
                param: Param::AccelBound,
                reason: "must be positive (or infinite)",
            });
        }
        self.accel_bound = bound;
        self.beats_disturbance()
    }

    /// Within `|e| ≤ tol` and `|ė| ≤ α tol` the axis counts as arrived and PD is applied:
    /// a sensor's noise floor (see `docs/guarantee.md` for what this changes).
    pub fn with_position_tolerance(mut self, tol: f64) -> Result<Self, ParamError> {
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(ParamError {
                param: Param::PositionTolerance,
                reason: "must be finite and non-negative",
            });
        }
        self.position_tolerance = tol;
        Ok(self)
    }

    /// The share `m` of the braking bound held back for what the plan cannot see: a plant
    /// that brakes by up to `m` less than commanded (model error), or a bound that falls
    /// by up to `m` during the stop (torque limits at a changing state). Stops are planned
    /// with `(1 − m)` of the bound, and CEA and the least braking that keeps room ask
    /// `1/(1 − m)` of what the plan needs, so stops begin earlier and end short; the
    /// covered set is unchanged (`docs/guarantee.md` §11).
    pub fn with_margin(mut self, margin: f64) -> Result<Self, ParamError> {
        check_margin(margin)?;
        self.margin = margin;
        self.beats_disturbance()
    }

    /// Plans every stop for an axis whose acceleration is the command plus any `w` with
    /// `|w(t)| ≤ δ`, inside periods too (a model's error, the torque held over a period): a
    /// full planned command is sure of `(1 − m) A − δ` of braking, and the stop ends in a
    /// band of `|e| ≤ ρ_T`, `|ė| ≤ 2δh` around zero, crossing it by at most `ρ_T`
    /// (`docs/guarantee.md` §12). Needs `δ < (1 − m) A`; `δ = 0` is the exact law.
    pub fn with_disturbance(mut self, disturbance: f64) -> Result<Self, ParamError> {
        check_disturbance(disturbance)?;
        self.disturbance = disturbance;
        self.beats_disturbance()
    }

    /// `δ < (1 − m) A`, whatever order the builder was called in: beyond it the worst
    /// disturbance cancels the planned braking, and no state is covered.
    fn beats_disturbance(self) -> Result<Self, ParamError> {
        let band = self.disturbance * self.period * self.period;
        let beaten = self.disturbance < (1.0 - self.margin) * self.accel_bound;
        if !beaten {
            Err(ParamError {
                param: Param::Disturbance,
                reason: "must be below (1 − margin) · accel_bound",
            })
        } else if self.disturbance > 0.0 && !band.is_normal() {
            Err(ParamError {
                param: Param::Disturbance,
                reason: "times the period squared (the band) must be a normal f64",
            })
        } else {
            Ok(self)
        }
    }

    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    pub fn period(&self) -> f64 {
        self.period
    }

    pub fn accel_bound(&self) -> f64 {
        self.accel_bound
    }

    pub fn position_tolerance(&self) -> f64 {
        self.position_tolerance
    }

    pub fn margin(&self) -> f64 {
        self.margin
    }

    pub fn disturbance(&self) -> f64 {
        self.disturbance
    }

    /// `ρ_T`: the half-width of the band a stop ends in, and the most it crosses zero by,
    /// under the disturbance (0 without one) and the bound.
    pub fn band(&self) -> f64 {
        self.authority(1.0, AccelRange::UNBOUNDED, self.margin)
            .terminal
            .map_or(0.0, |t| t.band())
    }

    /// `D(v)`: the least distance in which a held-acceleration stop from speed `v ≥ 0`
    /// comes to rest at a sample, within the bound.
    pub fn stop_distance(&self, speed: f64) -> f64 {
        GridStop::new(self.period, self.accel_bound).distance(speed)
    }

    /// Whether the state is in the covered set `S`: moving away, at rest, or with room for
    /// a stop on the grid (`|e| ≥ D(|ė|)`). From `S` the law never crosses zero.
    pub fn covers(&self, e: f64, de: f64) -> bool {
        self.covers_within(e, de, AccelRange::UNBOUNDED)
    }

    /// [`covers`](Self::covers) with the braking bound also limited by `reach`.
    pub fn covers_within(&self, e: f64, de: f64, reach: AccelRange) -> bool {
        let (side, (e, de)) = on_positive_side(e, de);
        let authority = self.authority(side, reach, 0.0);
        authority.terminal.is_some_and(|t| t.contains(e, de))
            || self.interval(e, de, &authority).is_some()
    }

    /// The error acceleration for the coming period, from the error `e` and its rate `de`.
    pub fn update(&self, e: f64, de: f64) -> OacaCommand {
        self.update_within(e, de, AccelRange::UNBOUNDED)
    }

    /// [`update`](Self::update) when only the error accelerations in `reach` can be
    /// commanded this period (from torque limits at the current state, say): the command
    /// stays in `reach` and within the bound, and stops are planned with the braking end
    /// of both, less the margin.
    pub fn update_within(&self, e: f64, de: f64, reach: AccelRange) -> OacaCommand {
        let (side, (e, de)) = on_positive_side(e, de);
        let (a, law) = self.decide(e, de, side, reach);
        OacaCommand {
            error_acceleration: side * finite(a),
            law,
        }
    }

    /// What one period may command, seen from `side`, with stops planned with `1 − held`
    /// of the braking end. The terminal set is always sized with the margin's share of the
    /// smaller end: the room law brakes and pushes.
    fn authority(&self, side: f64, reach: AccelRange, held: f64) -> Authority {
        let (lower, upper) = if side > 0.0 {
            (reach.lower, reach.upper)
        } else {
            (-reach.upper, -reach.lower)
        };
        let brake = upper.min(self.accel_bound);
        let push = (-lower).min(self.accel_bound);
        let h = self.period;
        let planned = (1.0 - held) * brake.max(0.0);
        let terminal = (self.disturbance > 0.0)
            .then(|| {
                let authority = (1.0 - self.margin) * brake.min(push);
                Terminal::new(h, self.disturbance, authority, brake.max(push))
            })
            .flatten();
        let grid = match terminal {
            Some(t) => Grid::Robust(RobustGrid::new(h, planned, self.disturbance, t)),
            None => Grid::Exact(GridStop::new(h, planned)),
        };
        Authority {
            brake,
            push,
            grid,
            terminal,
        }
    }

    /// Steps 1-3 of the module doc, for `e ≥ 0`. Inside the arrival box the article's law
    /// is PD even in the overshoot region, so noise-level errors do not switch to CEA; the
    /// grid interval still applies, so the box changes nothing the guarantee states. A
    /// state without room for a stop planned with the margin is planned without it.
    fn decide(&self, e: f64, de: f64, side: f64, reach: AccelRange) -> (f64, Law) {
        let planned = self.authority(side, reach, self.margin);
        // (Where this period's reach cannot beat the disturbance there is no terminal set,
        // nothing is covered, and the period is planned as the exact law's.)
        if let Some(t) = planned.terminal {
            if t.contains(e, de) || t.catches(e, de) {
                return (planned.clamp(t.command(e, de)), Law::Band);
            }
        }
        let tol = self.position_tolerance;
        let arrived = e <= tol && de.abs() <= self.alpha * tol;
        let (article, law) = if !arrived && in_overshoot_region(self.alpha, e, de) {
            // ė²/2e (asked with the margin), ordered so that huge states overflow to ±∞
            // rather than ∞/∞.
            ((de / e) * (0.5 * de) / (1.0 - self.margin), Law::Cea)
        } else {
            (
                planned.clamp(pd_error_acceleration(self.alpha, e, de)),
                Law::Pd,
            )
        };
        // A plant short by up to the margin realises only `(1 − m)` of the least braking
        // the planned plan needs, so the margin asks for `1/(1 − m)` of it, as of CEA.
        let hedge = |(lo, hi): (f64, f64)| {
            let lo = if lo > 0.0 {
                (lo / (1.0 - self.margin)).min(hi)
            } else {
                lo
            };
            (lo, hi)
        };
        let interval = self.interval(e, de, &planned).map(hedge).or_else(|| {
            let full = self.authority(side, reach, 0.0);
            (self.margin > 0.0).then(|| self.interval(e, de, &full))?
        });
        match interval {
            Some((lo, hi)) => {
                let a = article.max(lo).min(hi);
                // A move below rounding (an arrival's subnormal residue) is not a stop.
                let subnormal = f64::from_bits(1) / (self.period * self.period);
                let noise =
                    ROUNDING_MARGIN * (f64::EPSILON * a.abs().max(article.abs()) + subnormal);
                let stopped = (a - article).abs() > noise;
                (a, if stopped { Law::Stop } else { law })
            }
            None => (self.braking(de, &planned), Law::Saturated),
        }
    }

    /// The held accelerations that keep the axis in `S` (for `e ≥ 0`), or `None` outside
    /// `S`. Both ends are monotone conditions on the acceleration, so this is an interval:
    /// `hi` does not turn an approach back, `lo` leaves room for the stop
    /// ([`GridStop::least_braking`], which keeps rounding out of both decisions). Where
    /// there is no room for the rounding reserve, the lower end is the hardest braking
    /// allowed.
    fn interval(&self, e: f64, de: f64, authority: &Authority) -> Option<(f64, f64)> {
        // (A NaN rate is not an approach.)
        let approach = de <= 0.0;
        let (hi, aim) = if !approach {
            (authority.brake, authority.brake)
        } else if authority.terminal.is_some() {
            let (hi, aim) = self.monotone_end(de);
            (authority.clamp(hi), authority.clamp(aim))
        } else {
            let hi = self.braking(de, authority);
            (hi, hi)
        };
        let least = authority.grid.least_braking(e, de)?;
        if least.tolerant.max(-authority.push) > hi {
            return None;
        }
        Some((least.strict.max(-authority.push).min(aim), aim))
    }

    /// Under a disturbance, for an approach at the rate `de ≤ 0`: the hardest braking no
    /// `w` turns back, `|ė|/h − δ`, and that aimed the rounding of a period short of rest
    /// (the worst `w` lands exactly at rest, and a rate of `+ε` there reads as a departure).
    fn monotone_end(&self, de: f64) -> (f64, f64) {
        let d = self.disturbance;
        let hi = -de / self.period - d;
        let reserve = ROUNDING_MARGIN * f64::EPSILON * (de.abs() / self.period + d);
        (hi, hi - reserve)
    }

    /// The hardest braking against the rate `de` that does not reverse it within the
    /// period, within the authority: `min(A, |ė|/h)` for a symmetric bound `A`, and
    /// `min(A, max(|ė|/h − δ, 0))` under a disturbance (never pushing on, which would cross
    /// by more).
    fn braking(&self, de: f64, authority: &Authority) -> f64 {
        if authority.terminal.is_some() && de <= 0.0 {
            authority.clamp(self.monotone_end(de).1.max(0.0))
        } else {
            authority.clamp(-de / self.period)
        }
    }

    /// The braking that finishes a crossing (past zero, moving on), on the unflipped axis,
    /// within `reach` and the bound: the rate removed in one period, `−ė/h`, and under a
    /// disturbance `δ` more, so that no `w` keeps it moving on (past zero, turning back
    /// towards the target is what is wanted).
    fn braking_within(&self, de: f64, reach: AccelRange) -> f64 {
        let bound = self.accel_bound;
        let braking = if self.disturbance > 0.0 {
            -de / self.period - de.signum() * self.disturbance
        } else {
            -de / self.period
        };
        braking
            .max(reach.lower.max(-bound))
            .min(reach.upper.min(bound))
    }
}

/// A gain `alpha` (1/s) is finite and positive: the rule every law here, and every
/// controller built on them, applies.
pub fn check_gain(alpha: f64) -> Result<(), ParamError> {
    if alpha.is_finite() && alpha > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            param: Param::Alpha,
            reason: "must be finite and positive",
        })
    }
}

/// A control period is finite and positive.
pub fn check_period(period: f64) -> Result<(), ParamError> {
    if period.is_finite() && period > 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            param: Param::Period,
            reason: "must be finite and positive",
        })
    }
}

/// A disturbance bound is finite and non-negative.
pub(crate) fn check_disturbance(disturbance: f64) -> Result<(), ParamError> {
    if disturbance.is_finite() && disturbance >= 0.0 {
        Ok(())
    } else {
        Err(ParamError {
            param: Param::Disturbance,
            reason: "must be finite and non-negative",
        })
    }
}

/// A margin is between 0 and [`MAX_MARGIN`].
pub(crate) fn check_margin(margin: f64) -> Result<(), ParamError> {
    if (0.0..=MAX_MARGIN).contains(&margin) {
        Ok(())
    } else {
        Err(ParamError {
            param: Param::Margin,
            reason: "must be between 0 and 0.5",
        })
    }
}

/// The side of zero the error is on (at `e = 0`, the side it moves to), and the state
/// seen from that side, so that `e ≥ 0`.
fn on_positive_side(e: f64, de: f64) -> (f64, (f64, f64)) {
    let side = if e != 0.0 { e.signum() } else { de.signum() };
    (side, (side * e, side * de))
}

/// The command as a finite number: an acceleration beyond `f64::MAX` is held at it.
fn finite(a: f64) -> f64 {
    a.clamp(-f64::MAX, f64::MAX)
}

/// OACA with one sample of memory: the stateful axis every controller uses.
///
/// The stateless law cannot know what the last period meant to do, and a stop needs it:
/// - **A crossing.** Outside `S` the law brakes as hard as allowed, and the crossing follows.
///   A real plant's residual can also carry a stop a hair past zero. Past zero the state is
///   *moving away* on the other side, where the stateless law would apply PD and brake more
///   gently. The axis finishes the stop, still braking as hard as allowed without turning
///   back, so the crossing is as small as it can be (`D − |e|` from outside `S`), and the
///   axis comes to rest. A state far past zero (farther than a period's travel) after an
///   unsaturated approach is a jump of the reference, and gets the law.
/// - **A stop's last period.** A command that removes the whole rate (`ë ≈ −ė/h`) means to
///   arrive at rest. Whatever rate is left at the next sample (the plant's rounding,
///   `O(ε |ė|)`, or a real plant's residual) is removed the same way, for as long as each
///   leftover is at most half the one before. Seen afresh, a leftover rate at `e = 0` would
///   look like a new departure, and PD would let it drift for about `1/α h` periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StatefulOaca {
    law: Oaca,
    pending: Pending,
}

/// What the last period's command meant to finish.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Pending {
    None,
    /// An approach from this side (±1).
    Approach(f64),
    /// A saturated approach, or a crossing being finished, from this side.
    Saturated(f64),
    /// The last period, approaching from `side`, removed the whole rate `rate`.
    LastPeriod {
        side: f64,
        rate: f64,
    },
    /// Under a disturbance: in the terminal set, after an approach from this side.
    Band(f64),
}

impl Pending {
    /// The side the approach being finished came from.
    fn side(self) -> Option<f64> {
        match self {
            Pending::None => None,
            Pending::Approach(side)
            | Pending::Saturated(side)
            | Pending::LastPeriod { side, .. }
            | Pending::Band(side) => Some(side),
        }
    }
}

/// A command that leaves at most this share of the rate is a stop's last period.
const LAST_PERIOD: f64 = 1e-9;

/// What is left after a last period is removed again only while it is at most this share
/// of the rate before: a plant off by a share of the command leaves less each time, and
/// the removals end at rest, while a disturbance that keeps a rate ends them at once.
const LEFTOVER: f64 = 0.5;

impl StatefulOaca {
    pub fn new(law: Oaca) -> Self {
        Self {
            law,
            pending: Pending::None,
        }
    }

    pub fn law(&self) -> &Oaca {
        &self.law
    }

    /// Plans from now on for a disturbance of `disturbance` ([`Oaca::with_disturbance`]),
    /// keeping the memory of the last period.
    pub fn set_disturbance(&mut self, disturbance: f64) -> Result<(), ParamError> {
        self.law = self.law.with_disturbance(disturbance)?;
        Ok(())
    }

    /// Forgets the last period: the axis is as new.
    pub fn reset(&mut self) {
        self.pending = Pending::None;
    }

    pub fn update(&mut self, e: f64, de: f64) -> OacaCommand {
        self.update_within(e, de, AccelRange::UNBOUNDED)
    }

    /// [`Oaca::update_within`], with the memory of the last period.
    pub fn update_within(&mut self, e: f64, de: f64, reach: AccelRange) -> OacaCommand {
        if self.law.disturbance > 0.0 {
            if let Some(command) = self.finish_in_band(e, de, reach) {
                return command;
            }
        }
        let h = self.law.period;
        let unclamped = -de / h;
        let brake = self.law.braking_within(de, reach);
        // One period can remove the whole rate.
        let removable = brake == unclamped;
        let brake = finite(brake);
        // At or past zero and still moving on, by more than rounding can tell from rest.
        let moving_on =
            |side: f64| side * e <= 0.0 && side * de < 0.0 && de.abs() * h > f64::EPSILON * e.abs();
        // Carried past zero by less than a period's travel.
        let crossed = |side: f64| moving_on(side) && e.abs() <= de.abs() * h;
        let finish = match self.pending {
            Pending::Saturated(side) => moving_on(side).then_some(Law::Saturated),
            Pending::Approach(side) => crossed(side).then_some(Law::Saturated),
            // What is left of the rate, if it is a leftover (not a jump, which brings a rate of
            // its own), the stateless law would not saturate here, and one period removes it.
            Pending::LastPeriod { side, rate } => {
                let leftover = brake != 0.0
                    && de.abs() <= LEFTOVER * rate
                    && removable
                    && self.law.covers_within(e, de, reach);
                if leftover {
                    Some(Law::Stop)
                } else {
                    crossed(side).then_some(Law::Saturated)
                }
            }
            Pending::None | Pending::Band(_) => None,
        };
        let command = match finish {
            Some(law) => OacaCommand {
                error_acceleration: brake,
                law,
            },
            None => self.law.update_within(e, de, reach),
        };
        // The command removes the whole rate, to rounding (a stop that lands a hair short,
        // by the lower end's margin, plans a next rate of ~ε |ė|).
        let planned_rate = de + command.error_acceleration * h;
        // Under a disturbance no covered command removes the whole rate (`|ė|/h − δ` at
        // most) but where `δ h` is below rounding of it; removing a leftover then would let
        // the disturbance turn the approach back. Arriving is the band's job.
        let last = de != 0.0
            && command.law != Law::Pd
            && planned_rate.abs() <= LAST_PERIOD * de.abs()
            && removable
            && (self.law.disturbance == 0.0 || command.law == Law::Saturated);
        let side = match self.pending.side() {
            Some(side) if finish.is_some() => side,
            _ => e.signum(),
        };
        self.pending = if last {
            Pending::LastPeriod {
                side,
                rate: de.abs(),
            }
        } else if command.law == Law::Saturated {
            Pending::Saturated(side)
        } else if e * de < 0.0 {
            Pending::Approach(e.signum())
        } else {
            Pending::None
        };
        command
    }

    /// Under a disturbance, the terminal set comes first, and what an approach into it left:
    /// - in `T` (or caught by it), the room law;
    /// - past zero after an approach, or out of the band and moving away, within the room
    ///   law's reach: the room law again. With `|w| ≤ δ` in exact arithmetic this does not
    ///   happen; rounding, or a plant short of the command, does it, and the room law brings
    ///   such a state back into `T`, crossing by about `|ρ|`;
    /// - out of the band and moving away beyond that reach: finished as a crossing.
    fn finish_in_band(&mut self, e: f64, de: f64, reach: AccelRange) -> Option<OacaCommand> {
        let law = &self.law;
        let (side, (pe, pde)) = on_positive_side(e, de);
        let terminal = law.authority(side, reach, law.margin).terminal?;
        let band = |error_acceleration: f64| OacaCommand {
            error_acceleration,
            law: Law::Band,
        };
        let previous = self.pending.side();
        if terminal.contains(pe, pde) || terminal.catches(pe, pde) {
            self.pending = Pending::Band(previous.unwrap_or(side));
            return Some(law.update_within(e, de, reach));
        }
        let from = previous?;
        let h = law.period;
        let room = e + 0.5 * de * h;
        // A period's travel, the band, and a last period's shortfall (none without a margin,
        // and 0 · ∞ is not 0).
        let shortfall = if law.margin > 0.0 {
            law.margin * terminal.authority() * h * h
        } else {
            0.0
        };
        let reach_of = 4.0 * terminal.band() + shortfall;
        let in_band = matches!(self.pending, Pending::Band(_));
        // Carried past zero: still moving on (a jump at rest is a new approach, the law's).
        let past = from * e <= 0.0 && from * de < 0.0 && e.abs() <= de.abs() * h + reach_of;
        let away = in_band && e * de > 0.0 && room.abs() <= reach_of;
        let u = terminal.command(e, de);
        let bound = law.accel_bound;
        if (past || away) && u.abs() <= bound && reach.lower <= u && u <= reach.upper {
            self.pending = Pending::Band(from);
            return Some(band(u));
        }
        // Beyond a period's travel from the band it is a jump of the reference: the law's.
        let near = e.abs() <= de.abs() * h + reach_of;
        if in_band && e * de > 0.0 && near {
            self.pending = Pending::Saturated(-e.signum());
            return Some(OacaCommand {
                error_acceleration: finite(law.braking_within(de, reach)),
                law: Law::Saturated,
            });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_noise_floor_needs_a_small_rate_too() {
        let law = Oaca::new(40.0, 1e-3)
            .unwrap()
            .with_position_tolerance(1e-6)
            .unwrap();
        // Noise-level error and rate: arrived, PD.
        assert_eq!(law.update(5e-7, -1e-5).law, Law::Pd);
        // A small error still approaching fast is braked.
        assert_eq!(law.update(5e-7, -1e-3).law, Law::Cea);
    }

    #[test]
    fn cea_is_applied_unchanged_while_the_stop_time_spans_two_periods() {
        let (alpha, h) = (10.0, 1e-3);
        let law = Oaca::new(alpha, h).unwrap();
        // Stop time −2e/ė = 2.5 h: CEA holds, its next state still has room.
        let (e, de) = (1.0, -2.0 / (2.5 * h));
        let c = law.update(e, de);
        assert_eq!(c.law, Law::Cea);
        assert_eq!(c.error_acceleration, de * de / (2.0 * e));
        // Stop time 1.5 h: CEA would end the period half a period from zero, where no
        // held acceleration stops in time; the stop brakes harder.
        let de = -2.0 / (1.5 * h);
        let c = law.update(e, de);
        assert_eq!(c.law, Law::Stop);
        assert!(c.error_acceleration > de * de / (2.0 * e));
    }

    #[test]
    fn the_last_period_lands_at_rest_on_zero() {
        let law = Oaca::new(10.0, 1e-3).unwrap();
        // On the grid limit without a bound, |e| = |ė| h / 2: one period of ë = |ė|/h.
        let (e, de) = (0.5 * 3.0 * 1e-3, -3.0);
        let c = law.update(e, de);
        assert_eq!(c.error_acceleration, 3.0 / 1e-3);
        let (e1, de1) = (
            e + de * 1e-3 + 0.5 * c.error_acceleration * 1e-6,
            de + c.error_acceleration * 1e-3,
        );
        assert!(e1.abs() < 1e-18 && de1.abs() < 1e-15, "{e1} {de1}");
    }

    #[test]
    fn a_saturated_stop_is_finished_past_zero() {
        let law = Oaca::new(20.0, 1e-3)
            .unwrap()
            .with_accel_bound(100.0)
            .unwrap();
        let mut axis = StatefulOaca::new(law);
        assert_eq!(axis.update(1e-3, -2.0).law, Law::Saturated);
        // Past zero and still moving on: the stateless law would see a state moving away
        // and apply PD; the axis keeps braking at the bound.
        assert_eq!(law.update(-1e-4, -1.5).law, Law::Pd);
        let c = axis.update(-1e-4, -1.5);
        assert_eq!((c.law, c.error_acceleration), (Law::Saturated, 100.0));
        // At rest the stop is over.
        assert_eq!(axis.update(-5e-3, 0.0).law, Law::Pd);
    }

    #[test]
    fn rejects_alpha_period_above_one() {
        assert!(Oaca::new(1000.0, 1e-3).is_ok());
        assert_eq!(Oaca::new(1000.0, 1.001e-3).unwrap_err().param, Param::Alpha);
        assert_eq!(Oaca::new(1.5e29, 3.05e-5).unwrap_err().param, Param::Alpha);
    }
}
