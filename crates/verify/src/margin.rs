//! What the margin buys: OACA on one axis whose plant brakes short of the command.
//!
//! The plant realises `(1 − ρ)` of the commanded error acceleration (`ρ > 0`: a heavier
//! arm than the model, the case that overshoots). Starts are approaches in the overshoot
//! region, `ė0 = −k α e0 / 2` with `k` in `[1, 4]`, and stops at the bound. For each margin
//! `m`, shortfall `ρ` and `α h`, the worst crossing over the starts, relative to `e0`
//! (`docs/guarantee.md` §11).
//!
//! The claim checked: with `ρ ≤ m`, from a start whose stop the margin can plan (in the
//! covered set of the bound `(1 − m) A`), the crossing is at most `δ = 2 ρ A h²`. The
//! margin makes such a stop end short of zero as planned, so what is left is the last
//! period's:
//! a command that removes the whole rate `|ė| ≤ A h` in one period, realised `ρ` short,
//! carries the axis past zero by about `ρ |ė| h / 2`, and the axis' finishing periods are
//! short by `ρ` again.

use crate::strata::Unit;
use oaca_control::{Oaca, StatefulOaca};

/// One row of the study.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MarginRow {
    pub margin: f64,
    pub shortfall: f64,
    pub alpha_period: f64,
    /// The worst crossing over all the starts, relative to `e0`.
    pub worst: f64,
    /// The worst over the starts whose stop the margin can plan.
    pub worst_planned: f64,
    /// `δ / e0 = 2 ρ A h² / e0` where the margin covers the shortfall (`ρ ≤ m`).
    pub allowed: Option<f64>,
    /// Over starts of any bound and rate, approaching or moving away, that the margin can
    /// plan: the worst crossing as a share of their `δ` (where `ρ ≤ m`).
    pub worst_share_any: Option<f64>,
}

impl MarginRow {
    pub fn within(&self) -> bool {
        self.allowed.is_none_or(|a| self.worst_planned <= a)
            && self.worst_share_any.is_none_or(|s| s <= 1.0)
    }
}

/// The margins, shortfalls and `α h` of the study.
pub const MARGINS: [f64; 4] = [0.0, 0.1, 0.2, 0.3];
pub const SHORTFALLS: [f64; 5] = [0.0, 0.05, 0.1, 0.2, 0.3];
pub const ALPHA_PERIODS: [f64; 3] = [0.04, 0.2, 1.0];

/// The bound `A`, as a multiple of the CEA demand at the region's boundary `α² e0 / 8`:
/// the fastest start (`k = 4`) asks for 16 of them, so every start is in `S`, and with a
/// margin above 0.2 its planned stop needs more than the bound.
const BOUND_SHARE: f64 = 20.0;

/// The worst crossing from `starts` starts, each run until it has come to rest: over all
/// of them, and over those whose stop the margin can plan.
pub fn worst_crossing(
    margin: f64,
    shortfall: f64,
    alpha_period: f64,
    starts: usize,
    u: &mut impl Unit,
) -> (f64, f64) {
    let h = 1e-3;
    let alpha = alpha_period / h;
    let e0 = 1.0;
    let bound = BOUND_SHARE * alpha * alpha * e0 / 8.0;
    let law = Oaca::new(alpha, h)
        .and_then(|l| l.with_accel_bound(bound))
        .and_then(|l| l.with_margin(margin))
        .expect("valid parameters");
    let reduced = Oaca::new(alpha, h)
        .and_then(|l| l.with_accel_bound((1.0 - margin) * bound))
        .expect("valid parameters");
    let (mut worst, mut worst_planned) = (0.0_f64, 0.0_f64);
    for _ in 0..starts {
        let k = 1.0 + 3.0 * u.unit();
        let de0 = -k * alpha * e0 / 2.0;
        let planned = reduced.covers(e0, de0);
        // Long enough for the slowest approach to settle: 40 time constants.
        let periods = (40.0 / alpha_period) as usize + 200;
        let run_worst = crossing(law, shortfall, (e0, de0), periods);
        worst = worst.max(run_worst);
        if planned {
            worst_planned = worst_planned.max(run_worst);
        }
    }
    (worst / e0, worst_planned / e0)
}

/// The crossing of one run from `(e0, de0)` under the bound `bound`, until it has come to
/// rest.
fn crossing(law: Oaca, shortfall: f64, (e0, de0): (f64, f64), periods: usize) -> f64 {
    let h = law.period();
    let (mut e, mut de) = (e0, de0);
    let mut axis = StatefulOaca::new(law);
    let mut worst = 0.0_f64;
    for _ in 0..periods {
        let a = (1.0 - shortfall) * axis.update(e, de).error_acceleration;
        let t = -de / a;
        if a != 0.0 && t > 0.0 && t < h {
            worst = worst.max(-(e + de * t + 0.5 * a * t * t));
        }
        e += de * h + 0.5 * a * h * h;
        de += a * h;
        worst = worst.max(-e);
    }
    worst
}

/// The worst crossing as a share of `δ = 2 ρ A h²` over `starts` starts that the margin
/// can plan, with the bound `A` log-uniform over six decades around `α² e0 / 8` and the
/// rate over six decades either way: stops led by PD at the least braking, not only by CEA.
pub fn worst_share_any(
    margin: f64,
    shortfall: f64,
    alpha_period: f64,
    starts: usize,
    u: &mut impl Unit,
) -> f64 {
    let h = 1e-3;
    let alpha = alpha_period / h;
    let mut worst = 0.0_f64;
    for _ in 0..starts {
        let bound = alpha * alpha / 8.0 * 10f64.powf(-3.0 + 6.0 * u.unit());
        let rate =
            10f64.powf(-3.0 + 6.0 * u.unit()) * alpha * if u.unit() < 0.5 { -1.0 } else { 1.0 };
        let reduced = Oaca::new(alpha, h)
            .and_then(|l| l.with_accel_bound((1.0 - margin) * bound))
            .expect("valid parameters");
        if !reduced.covers(1.0, rate) {
            continue;
        }
        let law = Oaca::new(alpha, h)
            .and_then(|l| l.with_accel_bound(bound))
            .and_then(|l| l.with_margin(margin))
            .expect("valid parameters");
        // Long enough to brake the rate at the bound and then settle.
        let periods =
            ((rate.abs() / (bound * h)) as usize * 3 + (40.0 / alpha_period) as usize + 200)
                .min(400_000);
        let delta = 2.0 * shortfall * bound * h * h;
        worst = worst.max(crossing(law, shortfall, (1.0, rate), periods) / delta);
    }
    worst
}

/// The whole study, `starts` starts per row, reproducible from `seed`.
pub fn study(starts: usize, seed: u64) -> Vec<MarginRow> {
    use rand_core::SeedableRng;
    let u = &mut rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut rows = Vec::new();
    for &alpha_period in &ALPHA_PERIODS {
        for &margin in &MARGINS {
            for &shortfall in &SHORTFALLS {
                let (worst, worst_planned) =
                    worst_crossing(margin, shortfall, alpha_period, starts, u);
                let bound_h2 = BOUND_SHARE * alpha_period * alpha_period / 8.0;
                rows.push(MarginRow {
                    margin,
                    shortfall,
                    alpha_period,
                    worst,
                    worst_planned,
                    allowed: (shortfall <= margin).then_some(2.0 * shortfall * bound_h2),
                    worst_share_any: (shortfall <= margin && shortfall > 0.0)
                        .then(|| worst_share_any(margin, shortfall, alpha_period, starts, u)),
                });
            }
        }
    }
    rows
}
