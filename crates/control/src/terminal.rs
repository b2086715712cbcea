//! The terminal set of OACA under a bounded disturbance (`docs/guarantee.md` §12).
//!
//! With `ë = u + w`, `|w| ≤ δ`, no law both approaches monotonically for ever and never
//! crosses: the pure push-on `w ≡ −δ` keeps the speed at `2δh`. So the stop ends in a band
//! around zero. In the room `ρ = e + ė h/2` (where the axis would rest if this period removed
//! its whole rate), the **room law**
//!
//! `u_T = −ė/h − (1 − λ) ρ/h²`, with `λ = max(0, (3 − A_p/δ)/2)`,
//!
//! gives `ρ⁺ = λρ + ζ`, `|ζ| ≤ δh²`: the set `T = {|ρ| ≤ ρ_T, |u_T| ≤ A_p}`, with
//! `ρ_T = δh²/(1 − λ)`, is invariant, and after one period in it `|e| ≤ ρ_T`, `|ė| ≤ 2δh`,
//! inside periods too. At `λ = 0` (`δ ≤ A_p/3`) it is the two-period deadbeat.

use crate::grid::{rounding, ROUNDING_MARGIN};

/// How much wider than `T` the law treats as `T`, relative to `ρ_T` and, for the command,
/// to `δ`: the worst disturbance lands on `T`'s edge exactly, and the plant's rounding must
/// not carry the state out. A widened `T` is invariant too (the band grows by this share).
/// (Relative to `A_p`, the widened corner `u_T` would be clipped by a bound `A = A_p`, and
/// leave the band by this share of `A_p/2δ`.)
const WIDENING: f64 = 1e-9;

/// `T` and its room law for period `h`, disturbance bound `δ > 0` and planned authority
/// `A_p > δ` (infinite for none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Terminal {
    period: f64,
    disturbance: f64,
    /// `A_p`: the bound on `|u_T|` in `T`.
    authority: f64,
    /// `λ`: the share of the room the room law leaves.
    keep: f64,
    /// `ρ_T`: the half-width of `T` in room, and of the band in error.
    band: f64,
    /// The rounding the last period's command may have left in the state, `4ε A h²` for the
    /// largest command `A`: a state just inside `T` after a large command is read as inside.
    /// Zero without a bound (`docs/guarantee.md` §12.9: the stateless law is then not
    /// covered in floating point).
    carried: f64,
}

impl Terminal {
    /// `None` when the authority cannot beat the disturbance (`A_p ≤ δ`): then `T` is empty.
    /// `largest` bounds the commands, `A`.
    pub(crate) fn new(period: f64, disturbance: f64, authority: f64, largest: f64) -> Option<Self> {
        if authority.is_nan() || authority <= disturbance {
            return None;
        }
        let keep = if authority.is_infinite() {
            0.0
        } else {
            (0.5 * (3.0 - authority / disturbance)).max(0.0)
        };
        Some(Self {
            period,
            disturbance,
            authority,
            keep,
            band: disturbance * period * period / (1.0 - keep),
            carried: if largest.is_finite() {
                ROUNDING_MARGIN * f64::EPSILON * largest * period * period
            } else {
                0.0
            },
        })
    }

    /// `ρ_T`: the band's half-width, and the most the axis crosses zero by.
    pub(crate) fn band(&self) -> f64 {
        self.band
    }

    /// `A_p`, the bound the room law keeps within in `T`.
    pub(crate) fn authority(&self) -> f64 {
        self.authority
    }

    /// `λ`, the share of the room the room law leaves each period.
    pub(crate) fn keep(&self) -> f64 {
        self.keep
    }

    /// The room law `u_T` at `(e, ė)`: odd, so either side of zero.
    pub(crate) fn command(&self, e: f64, de: f64) -> f64 {
        let h = self.period;
        let room = e + 0.5 * de * h;
        -de / h - (1.0 - self.keep) * room / (h * h)
    }

    /// Whether `(e, ė)` is in `T` (widened by [`WIDENING`] and the state's rounding).
    pub(crate) fn contains(&self, e: f64, de: f64) -> bool {
        self.within(e, de, None, self.authority + WIDENING * self.disturbance)
    }

    /// Whether `(e ≥ 0, ė ≤ 0)`, an approach, lies within `T` with its far edge widened to
    /// `ρ ≥ −2ρ_T` and its command's edge by [`WIDENING`] of `A_p`. Such states are outside
    /// the covered set, so this changes nothing the guarantee states; it turns a
    /// rounding-sized exit at `T`'s corner into a rounding-sized excess of the crossing, not
    /// a hand-over to PD past zero. (A long stop at the bound ends at that corner, with the
    /// rounding of its whole length: `1e-8 ρ_T` at `δ/A = 3e-6`.)
    pub(crate) fn catches(&self, e: f64, de: f64) -> bool {
        let far = Some(-2.0 * self.band);
        de <= 0.0 && self.within(e, de, far, self.authority * (1.0 + WIDENING))
    }

    /// `ρ` within `T`'s widened edges (or down to `far`), and `|u_T| ≤ command`, both
    /// widened by the rounding too.
    fn within(&self, e: f64, de: f64, far: Option<f64>, command: f64) -> bool {
        let h = self.period;
        let room = e + 0.5 * de * h;
        let slack = 2.0 * rounding(e, de, h) + self.carried;
        let edge = self.band * (1.0 + WIDENING) + slack;
        let inside = room <= edge && room >= far.unwrap_or(-edge);
        inside && self.command(e, de).abs() <= command + slack / (h * h)
    }
}
