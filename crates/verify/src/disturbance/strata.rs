//! Where the robust guarantee is hardest, sampled on purpose: the boundary of `C_δ` on every
//! segment of `f` and at its kinks, the edges of `T`, the band itself, knife-edge CEA stop
//! times, slow states and departures, the region, `δ` near its bound and at `A_p/3`, and
//! states outside `C_δ`.

use super::spec::Spec;
use crate::strata::Unit;

/// A kind of start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stratum {
    Boundary,
    Kink,
    TerminalEdge,
    Band,
    KnifeEdge,
    Slow,
    Region,
    DisturbanceEdge,
    Uncovered,
}

impl Stratum {
    pub const ALL: [Stratum; 9] = [
        Stratum::Boundary,
        Stratum::Kink,
        Stratum::TerminalEdge,
        Stratum::Band,
        Stratum::KnifeEdge,
        Stratum::Slow,
        Stratum::Region,
        Stratum::DisturbanceEdge,
        Stratum::Uncovered,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stratum::Boundary => "boundary",
            Stratum::Kink => "kink",
            Stratum::TerminalEdge => "terminal-edge",
            Stratum::Band => "band",
            Stratum::KnifeEdge => "knife-edge",
            Stratum::Slow => "slow",
            Stratum::Region => "region",
            Stratum::DisturbanceEdge => "disturbance-edge",
            Stratum::Uncovered => "uncovered",
        }
    }
}

/// One start: the law's parameters and the state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    pub period: f64,
    pub alpha: f64,
    pub bound: f64,
    pub margin: f64,
    pub disturbance: f64,
    pub tolerance: f64,
    pub e: f64,
    pub de: f64,
}

fn uniform(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * u.unit()
}

fn decades(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    10f64.powf(uniform(u, lo, hi))
}

fn pick<T: Copy>(u: &mut impl Unit, from: &[T]) -> T {
    from[((u.unit() * from.len() as f64) as usize).min(from.len() - 1)]
}

fn sign(u: &mut impl Unit) -> f64 {
    pick(u, &[1.0, -1.0])
}

/// The parameters: `h` from 1e-4 to 1 s, `α h` up to 1 (15% exactly 1), `A` from 0.1 to 1e3
/// (8% none, unless `bounded`), `m ∈ {0, 0.1, 0.2, 0.5}` and `δ/A_p` from 1e-6 to 0.9999.
pub fn draw_parameters(stratum: Stratum, bounded: bool, u: &mut impl Unit) -> (Case, Spec) {
    let period = decades(u, -4.0, 0.0);
    let alpha_period = if u.unit() < 0.15 {
        1.0
    } else {
        decades(u, -4.0, 0.0)
    };
    let bound = if !bounded && u.unit() < 0.08 {
        f64::INFINITY
    } else {
        decades(u, -1.0, 3.0)
    };
    let margin = pick(u, &[0.0, 0.0, 0.1, 0.2, 0.5]);
    let planned = (1.0 - margin) * bound;
    let share = if stratum == Stratum::DisturbanceEdge {
        let third = 1.0 / 3.0;
        pick(
            u,
            &[
                0.9,
                0.99,
                0.999,
                0.9999,
                third,
                third * (1.0 + 1e-9),
                third * (1.0 - 1e-9),
            ],
        )
    } else {
        match (u.unit() * 3.0) as u32 {
            0 => decades(u, -9.0, 0.0) * 0.9999,
            1 => uniform(u, 0.01, 0.34),
            _ => uniform(u, 0.3, 0.999),
        }
    };
    let scale = if planned.is_finite() {
        planned
    } else {
        decades(u, -1.0, 3.0)
    };
    let disturbance = share * scale;
    let tolerance = if u.unit() < 0.7 {
        0.0
    } else {
        disturbance * period * period * decades(u, -2.0, 2.0)
    };
    let case = Case {
        period,
        alpha: alpha_period / period,
        bound,
        margin,
        disturbance,
        tolerance,
        e: 0.0,
        de: 0.0,
    };
    (case, Spec::new(period, bound, margin, disturbance))
}

/// A state of `stratum`, seen from `e ≥ 0` (the caller flips it), or `None` where the
/// stratum's state is too long to compute.
pub fn draw_state(
    stratum: Stratum,
    case: &Case,
    s: &Spec,
    u: &mut impl Unit,
) -> Option<(f64, f64)> {
    let (h, d, ap, a) = (s.period, s.disturbance, s.planned, s.bound);
    let band = s.band;
    let quantum = (a - d) * h;
    // At speed v, the room `f(v)` moved by `rel` of the state's scale.
    let on_boundary = |v: f64, rel: f64| -> Option<(f64, f64)> {
        let room = s.least_room(v, a)?;
        let scale = room.abs().max(band).max(v * h);
        Some((room + rel * scale + 0.5 * v * h, -v))
    };
    let tiny = |u: &mut dyn FnMut() -> f64, lo: f64, hi: f64| 10f64.powf(lo + (hi - lo) * u());
    let mut unit = || u.unit();
    match stratum {
        Stratum::Boundary | Stratum::Uncovered | Stratum::DisturbanceEdge => {
            let v = if a.is_infinite() {
                d * h * tiny(&mut unit, -2.0, 4.0)
            } else {
                match (unit() * 4.0) as u32 {
                    0 => (ap - d) * h * unit(),
                    1 => (ap - d) * h + 2.0 * d * h * unit(),
                    2 => (ap + d) * h + (a - ap) * h * unit(),
                    _ => (a + d) * h + quantum * tiny(&mut unit, -3.0, 3.0),
                }
            };
            let rel = if stratum == Stratum::Uncovered {
                -(1e-9 + 0.9 * unit())
            } else {
                let sign = if unit() < 0.9 { 1.0 } else { -1.0 };
                sign * tiny(&mut unit, -14.0, -1.0)
            };
            on_boundary(v, rel)
        }
        Stratum::Kink => {
            if a.is_infinite() {
                let v = d * h * tiny(&mut unit, -2.0, 3.0);
                let rel = tiny(&mut unit, -12.0, -2.0);
                return on_boundary(v, rel);
            }
            let kinks = [2.0 * d * h, (ap - d) * h, (ap + d) * h, (a + d) * h];
            let k = kinks[((unit() * 4.0) as usize).min(3)];
            let n = (unit() * 31.0).floor();
            let nudge = [-1.0, 1.0, 0.0][((unit() * 3.0) as usize).min(2)];
            let v = (k + n * quantum) * (1.0 + nudge * tiny(&mut unit, -14.0, -6.0));
            let rel = if unit() < 0.5 {
                0.0
            } else {
                tiny(&mut unit, -14.0, -4.0)
            };
            on_boundary(v.max(0.0), rel)
        }
        Stratum::TerminalEdge => {
            let nudge = |unit: &mut dyn FnMut() -> f64| {
                let n = [-1.0, 1.0, 0.0][((unit() * 3.0) as usize).min(2)];
                1.0 + n * 10f64.powf(-14.0 + 11.0 * unit())
            };
            let side = if unit() < 0.5 { 1.0 } else { -1.0 };
            let room = side * band * nudge(&mut unit);
            let v = if unit() < 0.5 || ap.is_infinite() {
                let top = if ap.is_infinite() {
                    3.0 * d * h
                } else {
                    (ap + d) * h
                };
                top * unit()
            } else {
                // On u_T = A_p.
                (ap + (1.0 - s.keep) * room / (h * h)) * h * nudge(&mut unit)
            };
            Some((room + 0.5 * v * h, -v))
        }
        Stratum::Band => {
            // One period of the room law from room r, under a one-switch w′.
            let r = if unit() < 0.7 {
                band * (2.0 * unit() - 1.0)
            } else if unit() < 0.5 {
                band
            } else {
                -band
            };
            let (at, sign) = (unit(), if unit() < 0.5 { 1.0 } else { -1.0 });
            let w1 = sign * d * (2.0 * at - 1.0) * h;
            let w2 = sign * d * h * h * (0.5 - (1.0 - at) * (1.0 - at));
            Some((r * (1.0 + s.keep) / 2.0 + w2, -(1.0 - s.keep) * r / h + w1))
        }
        Stratum::KnifeEdge => {
            // CEA's stop time 2e/v a hair off k periods.
            let k = 1.0 + (unit() * 40.0).floor();
            let e = band * tiny(&mut unit, 0.0, 6.0);
            let off = if unit() < 0.5 { 1.0 } else { -1.0 } * tiny(&mut unit, -14.0, -6.0);
            Some((e, -2.0 * e / (k * h) * (1.0 + off)))
        }
        Stratum::Slow => {
            let e = band
                * if unit() < 0.5 {
                    4.0 * unit()
                } else {
                    tiny(&mut unit, -3.0, 3.0)
                };
            let de = if unit() < 0.8 {
                d * h * (6.0 * unit() - 3.0)
            } else {
                0.0
            };
            Some((e, de))
        }
        Stratum::Region => {
            let e = band * tiny(&mut unit, 0.0, 8.0);
            let k = 0.5 + 3.5 * unit();
            Some((e, -k * case.alpha * e / 2.0))
        }
    }
}

/// A state of `stratum` with the law's parameters, flipped to either side.
pub fn draw(stratum: Stratum, bounded: bool, u: &mut impl Unit) -> Option<(Case, Spec)> {
    let (mut case, spec) = draw_parameters(stratum, bounded, u);
    let (e, de) = draw_state(stratum, &case, &spec, u)?;
    let flip = sign(u);
    (case.e, case.de) = (flip * e, flip * de);
    Some((case, spec))
}
