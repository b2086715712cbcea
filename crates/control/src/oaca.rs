//! OACA, the Overshoot Avoiding Control Algorithm, for one axis in error space.
//!
//! The law follows NOTES §4, with the decisions the paper leaves open made here:
//!
//! * **Safety of a candidate `ë`.** The acceleration is held for one period `h`, so over
//!   the period the error is the parabola `e(t) = e + ė t + ½ ë t²`. A candidate is *safe*
//!   when (a) that parabola keeps the sign of `e` on all of `[0, h]` (touching zero is
//!   allowed), (b) the predicted state is outside the PD overshoot region, and (c) the
//!   predicted state can still be stopped within the acceleration bound, with a reserve,
//!   `ė⁺² ≤ 2 (1 - STOP_RESERVE) a_max |e⁺|` when it moves towards zero. Each condition only gets easier as
//!   the candidate brakes harder, so the safe set is a half-line of accelerations and the
//!   halving/averaging below is a bisection towards its end.
//! * **Halving.** An unsafe PD acceleration `ë_in` is halved up to [`MAX_HALVINGS`] times.
//!   If no halving is safe, coasting itself is unsafe (the axis is heading into the region)
//!   and the axis brakes with CEA instead.
//! * **Averaging.** Between the last unsafe `ë_in` and the first safe `ë_out` the average is
//!   re-checked [`BISECTIONS`] times, keeping the safe end, so the applied value is always
//!   one that passed the check, within `2^-BISECTIONS` of the boundary. The cost per
//!   update is bounded and fixed.
//! * **`e → 0`.** At `e = 0` the axis has arrived and PD is applied. An optional
//!   `position_tolerance` (a sensor's noise floor) widens that to `|e| ≤ tol` with
//!   `|ė| ≤ α tol`: from there the PD's own excursion past zero is below about `tol`, so
//!   noise-level errors do not flip the law while a real approach is still braked. Elsewhere CEA's `ė² / 2e` is used
//!   however small `e` is: along a stop it is constant, so it stays finite as `e → 0`.
//!   A tiny error with a large rate needs a large acceleration; the bound caps it
//!   ([`Law::Saturated`]), and without a bound the result is capped at `f64::MAX` so the
//!   law never returns a non-finite value for finite input. On a real plant, the
//!   stateful [`OacaAxis`] also stops a hair-thin graze past zero from being braked as a
//!   new approach.
//! * **Bound.** `accel_bound` limits `|ë|`, the feedback acceleration. PD is clipped to it.
//!   When the stop needs more than the bound (CEA beyond it), no law can avoid the
//!   crossing: the axis brakes at the bound and reports [`Law::Saturated`].

use crate::pd::{in_overshoot_region, pd_error_acceleration};

/// The law applied on one axis during one period.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Law {
    /// The PD acceleration (clipped to the bound), applied as is.
    Pd = 0,
    /// The PD acceleration reduced by halving and averaging (the paper's `ë_in`/`ë_out`).
    Bisected = 1,
    /// Constant Error Acceleration, `ë = ė² / 2e`: brings `e` and `ė` to zero together.
    Cea = 2,
    /// The stop needs more than the bound: braking at the bound, a crossing will follow.
    Saturated = 3,
}

impl Law {
    pub const ALL: [Law; 4] = [Law::Pd, Law::Bisected, Law::Cea, Law::Saturated];

    pub fn name(self) -> &'static str {
        match self {
            Law::Pd => "pd",
            Law::Bisected => "bisected",
            Law::Cea => "cea",
            Law::Saturated => "saturated",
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

/// An invalid OACA parameter, by name.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    pub name: &'static str,
    pub reason: &'static str,
}

impl std::fmt::Display for ParamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}", self.name, self.reason)
    }
}

impl std::error::Error for ParamError {}

/// How many times an unsafe PD acceleration is halved before the axis brakes with CEA.
pub const MAX_HALVINGS: u32 = 64;
/// How many averaging steps refine the reduced acceleration.
pub const BISECTIONS: u32 = 32;

/// Share of the bound that condition (c) keeps in reserve: the halving steers only into
/// states that stop with 99% of the bound, so rounding and small disturbances along the
/// stopping parabola never push a planned stop past the bound.
pub const STOP_RESERVE: f64 = 0.01;

/// OACA for one axis: immutable parameters, no state between periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oaca {
    alpha: f64,
    period: f64,
    accel_bound: f64,
    position_tolerance: f64,
}

impl Oaca {
    /// Critically damped gain `alpha` (1/s) and control period `period` (s), with no
    /// acceleration bound and no position tolerance.
    pub fn new(alpha: f64, period: f64) -> Result<Self, ParamError> {
        if !(alpha.is_finite() && alpha > 0.0) {
            return Err(ParamError {
                name: "alpha",
                reason: "must be finite and positive",
            });
        }
        if !(period.is_finite() && period > 0.0) {
            return Err(ParamError {
                name: "period",
                reason: "must be finite and positive",
            });
        }
        Ok(Self {
            alpha,
            period,
            accel_bound: f64::INFINITY,
            position_tolerance: 0.0,
        })
    }

    /// Bound on `|ë|` (axis units/s²); `f64::INFINITY` for none.
    pub fn with_accel_bound(mut self, bound: f64) -> Result<Self, ParamError> {
        if bound.is_nan() || bound <= 0.0 {
            return Err(ParamError {
                name: "accel_bound",
                reason: "must be positive (or infinite)",
            });
        }
        self.accel_bound = bound;
        Ok(self)
    }

    /// Within `|e| ≤ tol` and `|ė| ≤ α tol` the axis counts as arrived and PD is applied.
    pub fn with_position_tolerance(mut self, tol: f64) -> Result<Self, ParamError> {
        if !(tol.is_finite() && tol >= 0.0) {
            return Err(ParamError {
                name: "position_tolerance",
                reason: "must be finite and non-negative",
            });
        }
        self.position_tolerance = tol;
        Ok(self)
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

    /// Whether a state can be brought to rest at zero error without crossing, within the
    /// bound: `ė² ≤ 2 a_max |e|` when it moves towards zero.
    pub fn can_stop(&self, e: f64, de: f64) -> bool {
        e * de >= 0.0 || de * de <= 2.0 * self.accel_bound * e.abs()
    }

    /// The PD acceleration clipped to the bound, as a command.
    fn pd(&self, e: f64, de: f64) -> OacaCommand {
        let bound = self.accel_bound;
        let pd = pd_error_acceleration(self.alpha, e, de).clamp(-bound, bound);
        OacaCommand {
            error_acceleration: pd,
            law: Law::Pd,
        }
    }

    /// The error acceleration for the coming period, from the error `e` and its rate `de`.
    pub fn update(&self, e: f64, de: f64) -> OacaCommand {
        let tol = self.position_tolerance;
        let pd = self.pd(e, de);
        if e == 0.0 || (e.abs() <= tol && de.abs() <= self.alpha * tol) {
            return pd;
        }
        // Work with a positive error: the law is odd in (e, ė, ë).
        let s = e.signum();
        let axis = Normalised {
            e: s * e,
            de: s * de,
            alpha: self.alpha,
            h: self.period,
            bound: self.accel_bound,
        };
        let (a, law) = axis.decide(s * pd.error_acceleration);
        OacaCommand {
            error_acceleration: s * a,
            law,
        }
    }
}

/// OACA with one sample of memory, for a plant that only approximately follows the
/// commanded error acceleration (a real arm under a held torque).
///
/// A model mismatch can let the error graze past zero by a hair at the end of a stop.
/// Seen afresh, that state is in the overshoot region on the *other* side, and CEA would
/// brake hard against the return to the side the axis came from, leaving it with a large
/// rebound velocity. So when the error has changed sign since the last update and sits
/// within one period's travel of zero (`|e| < |ė| h`), the axis counts as arrived and PD
/// applies. A reference jump that flips the sign moves the error far from zero and is
/// treated as a new approach.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OacaAxis {
    law: Oaca,
    last_e: f64,
}

impl OacaAxis {
    pub fn new(law: Oaca) -> Self {
        Self { law, last_e: 0.0 }
    }

    pub fn law(&self) -> &Oaca {
        &self.law
    }

    pub fn update(&mut self, e: f64, de: f64) -> OacaCommand {
        let grazed = self.last_e * e < 0.0 && e.abs() < de.abs() * self.law.period;
        self.last_e = e;
        if grazed {
            return self.law.pd(e, de);
        }
        self.law.update(e, de)
    }
}

/// One axis with its error made positive (`e > 0`), so that braking means `ë > 0`.
struct Normalised {
    e: f64,
    de: f64,
    alpha: f64,
    h: f64,
    bound: f64,
}

impl Normalised {
    fn decide(&self, pd: f64) -> (f64, Law) {
        if in_overshoot_region(self.alpha, self.e, self.de) {
            return self.cea();
        }
        if self.is_safe(pd) {
            return (pd, Law::Pd);
        }
        // The safe set is a half-line [a*, ∞). A PD that accelerates towards zero is
        // halved towards zero (the paper's ë_in → ë_out) while coasting is safe; otherwise
        // the axis has to brake harder than the PD asks.
        let (unsafe_a, safe_a) = if pd < 0.0 && self.is_safe(0.0) {
            self.halved(pd)
        } else {
            match self.harder_braking(pd.max(0.0)) {
                Some(pair) => pair,
                None => return self.cea(),
            }
        };
        (self.bisect(unsafe_a, safe_a), Law::Bisected)
    }

    /// Halves an unsafe `pd < 0` until it is safe: the last unsafe and the first safe value.
    fn halved(&self, pd: f64) -> (f64, f64) {
        let mut unsafe_a = pd;
        for _ in 0..MAX_HALVINGS {
            let candidate = 0.5 * unsafe_a;
            if self.is_safe(candidate) {
                return (unsafe_a, candidate);
            }
            unsafe_a = candidate;
        }
        // 64 halvings leave |ë| below 1e-19 of the start; coasting was checked safe.
        (unsafe_a, 0.0)
    }

    /// From an unsafe braking `lo ≥ 0`, doubles from the larger of `lo` and the stopping
    /// acceleration until a safe braking is found within the bound.
    fn harder_braking(&self, lo: f64) -> Option<(f64, f64)> {
        let stop = if self.de < 0.0 {
            self.de * self.de / (2.0 * self.e)
        } else {
            0.0
        };
        let mut hi = lo.max(stop).max(f64::MIN_POSITIVE);
        for _ in 0..MAX_HALVINGS {
            if hi >= self.bound {
                return self.is_safe(self.bound).then_some((lo, self.bound));
            }
            if self.is_safe(hi) {
                return Some((lo, hi));
            }
            hi *= 2.0;
        }
        None
    }

    /// Averages between an unsafe and a safe value, keeping the safe end.
    fn bisect(&self, mut unsafe_a: f64, mut safe_a: f64) -> f64 {
        for _ in 0..BISECTIONS {
            let mid = 0.5 * (unsafe_a + safe_a);
            if self.is_safe(mid) {
                safe_a = mid;
            } else {
                unsafe_a = mid;
            }
        }
        safe_a
    }

    /// Constant Error Acceleration `ė² / 2e`, or the bound when that is not enough.
    fn cea(&self) -> (f64, Law) {
        if self.de * self.de <= 2.0 * self.bound * self.e {
            let a = self.de * self.de / (2.0 * self.e);
            (a.min(self.bound).min(f64::MAX), Law::Cea)
        } else {
            (self.bound, Law::Saturated)
        }
    }

    /// The three conditions of the module doc, for `ë = a` held over one period.
    fn is_safe(&self, a: f64) -> bool {
        let (e, de, h) = (self.e, self.de, self.h);
        let e_next = e + de * h + 0.5 * a * h * h;
        let de_next = de + a * h;
        // (a) no crossing inside the period: the parabola's vertex, if inside, stays ≥ 0.
        if e_next < 0.0 {
            return false;
        }
        if de < 0.0 && a > 0.0 && -de < a * h && e - de * de / (2.0 * a) < 0.0 {
            return false;
        }
        // (b) not in the overshoot region afterwards.
        if de_next + 0.5 * self.alpha * e_next < 0.0 {
            return false;
        }
        // (c) still stoppable within the bound.
        de_next >= 0.0 || de_next * de_next <= 2.0 * (1.0 - STOP_RESERVE) * self.bound * e_next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_graze_past_zero_counts_as_arrival() {
        let law = Oaca::new(20.0, 1e-3).unwrap();
        let mut axis = OacaAxis::new(law);
        // Approaching from above, then a hair below zero moving back up.
        assert_eq!(axis.update(0.05, -2.0).law, Law::Cea);
        let c = axis.update(-5e-9, 4e-4);
        assert_eq!(c.law, Law::Pd);
        assert_eq!(
            c.error_acceleration,
            pd_error_acceleration(20.0, -5e-9, 4e-4)
        );
        // Seen without memory the same state calls for a hard CEA brake.
        assert_eq!(law.update(-5e-9, 4e-4).law, Law::Cea);
    }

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
    fn a_jump_across_zero_is_a_new_approach() {
        let mut axis = OacaAxis::new(Oaca::new(20.0, 1e-3).unwrap());
        axis.update(0.05, -2.0);
        assert_eq!(axis.update(-0.3, 40.0).law, Law::Cea);
    }
}
