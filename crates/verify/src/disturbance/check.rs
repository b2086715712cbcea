//! One period from a state against every profile of the menu (the induction step), and
//! full runs against adversaries that plan, each checked against the proven bounds.

use super::exact::{integrate, menu, Path, Profile};
use super::spec::Spec;
use super::strata::Case;
use oaca_control::{Law, Oaca, OacaParams, StatefulOaca};

/// What may be off by rounding: `1e-9` of the band and `4ε A h²` (the law widens `T` by
/// that much: the rounding a command up to `A` leaves), and `1e-12` of the state's scale `s`
/// (the largest of `|e|`, `|ė| h` and `ρ_T` at the start).
pub const BAND_TOLERANCE: f64 = 1e-9;
pub const SCALE_TOLERANCE: f64 = 1e-12;

/// The tolerance of a case or run from `(e, ė)`, as a length.
fn tolerance(s: &Spec, e: f64, de: f64) -> f64 {
    let scale = e.abs().max(de.abs() * s.period).max(s.band);
    let carried = if s.bound.is_finite() {
        4.0 * f64::EPSILON * s.bound * s.period * s.period
    } else {
        0.0
    };
    BAND_TOLERANCE * s.band + carried + SCALE_TOLERANCE * scale
}

/// A bound the statement gives, broken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Violation {
    /// `|u| > A`.
    Command,
    /// A crossing beyond `ρ_T`, inside a period too.
    Crossing,
    /// `|e|` grew beyond `max(|e| before, ρ_T)` once heading for zero.
    Growth,
    /// An approach outside `T` turned back within the period.
    TurnedBack,
    /// A period from `C_δ` ended outside it.
    Uncovered,
    /// After `T`, `|e| > ρ_T` or `|ė| > 2δh`, inside a period too.
    BandExit,
    /// In the band, `|u| > (3 − 2λ) δ`.
    BandCommand,
}

impl Violation {
    pub fn name(self) -> &'static str {
        match self {
            Violation::Command => "|u| > A",
            Violation::Crossing => "crossing > ρ_T",
            Violation::Growth => "growth beyond the band",
            Violation::TurnedBack => "approach turned back",
            Violation::Uncovered => "next state not covered",
            Violation::BandExit => "band left",
            Violation::BandCommand => "|u| > (3 − 2λ)δ in the band",
        }
    }
}

/// The worst of one case or run, each as a share of its bound.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outcome {
    pub covered: bool,
    /// Crossing / `ρ_T`.
    pub crossing: f64,
    /// Growth beyond the band / `ρ_T`.
    pub growth: f64,
    /// `max(|e|/ρ_T, |ė|/2δh)` after `T`.
    pub band_exit: f64,
    /// `|u| / (3 − 2λ)δ` in the band.
    pub band_command: f64,
    /// `|u| / A`.
    pub command: f64,
    pub violation: Option<Violation>,
}

impl Outcome {
    /// The worst of each share of `self` and `other` (coverage and violation are not kept).
    pub(crate) fn worst_with(self, other: &Outcome) -> Outcome {
        Outcome {
            crossing: self.crossing.max(other.crossing),
            growth: self.growth.max(other.growth),
            band_exit: self.band_exit.max(other.band_exit),
            band_command: self.band_command.max(other.band_command),
            command: self.command.max(other.command),
            ..self
        }
    }

    fn flag(&mut self, broken: bool, v: Violation) {
        if broken && self.violation.is_none() {
            self.violation = Some(v);
        }
    }
}

/// The law of a case.
pub fn law(case: &Case) -> Oaca {
    OacaParams {
        accel_bound: case.bound,
        position_tolerance: case.tolerance,
        margin: case.margin,
        disturbance: case.disturbance,
        ..OacaParams::new(case.alpha, case.period)
    }
    .build()
    .expect("the strata draw valid parameters")
}

fn side_of(e: f64, de: f64) -> f64 {
    if e != 0.0 {
        e.signum()
    } else {
        de.signum()
    }
}

/// What one period's path did: the lowest `side · e`, and the largest growth of `|e|`
/// beyond `max(running least, ρ_T)` from `least` on.
fn crossing_and_growth(path: &Path, side: f64, least: Option<f64>, band: f64) -> (f64, f64) {
    let lowest = path
        .points()
        .iter()
        .map(|p| side * p.e)
        .fold(f64::INFINITY, f64::min);
    let mut growth = f64::NEG_INFINITY;
    if let Some(mut least) = least {
        for p in path.points() {
            growth = growth.max(p.e.abs() - least.max(band));
            least = least.min(p.e.abs());
        }
    }
    (-lowest, growth)
}

/// `max(|e|/ρ_T, |ė|/2δh)` over the path's points.
fn band_exit(path: &Path, s: &Spec) -> f64 {
    let rate = 2.0 * s.disturbance * s.period;
    path.points()
        .iter()
        .map(|p| (p.e.abs() / s.band).max(p.de.abs() / rate))
        .fold(0.0, f64::max)
}

/// One period from the case's state under the law's command, against every profile.
/// `None` where `C_δ` is too long to compute there.
pub fn one_period(case: &Case, s: &Spec, in_band_stratum: bool) -> Option<Outcome> {
    let (e, de, h) = (case.e, case.de, case.period);
    let side = side_of(e, de);
    let tol = tolerance(s, e, de);
    let covered = s.covered(e, de, side, 0.0)?;
    let command = law(case).update(e, de);
    let u = command.error_acceleration;
    let mut out = Outcome {
        covered,
        command: if s.bound.is_finite() {
            u.abs() / s.bound
        } else {
            0.0
        },
        ..Outcome::default()
    };
    out.flag(out.command > 1.0 + 1e-12, Violation::Command);
    if !covered {
        return Some(out);
    }
    let in_t = s.in_terminal(e, de, 0.0) || command.law == Law::Band;
    let heading = side * de <= 0.0;
    let approach = !in_t && heading;
    let rate = 2.0 * s.disturbance * h;
    let in_band = in_band_stratum
        && e.abs() <= s.band * (1.0 + BAND_TOLERANCE)
        && de.abs() <= rate * (1.0 + BAND_TOLERANCE);
    if in_band {
        out.band_command = u.abs() / s.band_command;
        let over = u.abs() - s.band_command * (1.0 + BAND_TOLERANCE);
        out.flag(over > tol / (h * h), Violation::BandCommand);
    }
    for profile in menu(de, u, h, s.disturbance) {
        let path = integrate(e, de, u, &profile);
        let (crossing, growth) =
            crossing_and_growth(&path, side, heading.then_some(e.abs()), s.band);
        out.crossing = out.crossing.max(crossing / s.band);
        out.flag(crossing > s.band + tol, Violation::Crossing);
        out.growth = out.growth.max(growth / s.band);
        out.flag(growth > tol, Violation::Growth);
        if approach {
            let back = path
                .points()
                .iter()
                .map(|p| side * p.de)
                .fold(f64::NEG_INFINITY, f64::max);
            out.flag(back > tol / h, Violation::TurnedBack);
        }
        let end = path.end();
        if in_t || in_band {
            let exit = (end.e.abs() / s.band).max(end.de.abs() / rate);
            out.band_exit = out.band_exit.max(exit);
            out.flag(exit > 1.0 + tol / s.band, Violation::BandExit);
        }
        if in_band {
            let exit = band_exit(&path, s);
            out.band_exit = out.band_exit.max(exit);
            out.flag(exit > 1.0 + tol / s.band, Violation::BandExit);
        }
        out.flag(
            s.covered(end.e, end.de, side, tol) == Some(false),
            Violation::Uncovered,
        );
    }
    Some(out)
}

/// How the adversary picks `w` in a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Adversary {
    /// `w ≡ −δ` towards zero: for the crossing.
    PushOn,
    /// `w ≡ +δ` away from zero: for growth and the arrival.
    PushBack,
    /// Push-on until this period, push-back after it.
    Switch(u32),
    /// Push-on and push-back alternating every this many periods.
    Alternate(u32),
    /// Each period, the profile of the menu that crosses the deepest.
    GreedyCrossing,
    /// Each period, the profile that goes farthest out of the band.
    GreedyBand,
    /// Each period, the profile that grows `|e|` the most.
    GreedyGrowth,
}

impl Adversary {
    pub const KINDS: [&'static str; 7] = [
        "push-on",
        "push-back",
        "switch",
        "alternate",
        "greedy-crossing",
        "greedy-band",
        "greedy-growth",
    ];

    pub fn kind(self) -> usize {
        match self {
            Adversary::PushOn => 0,
            Adversary::PushBack => 1,
            Adversary::Switch(_) => 2,
            Adversary::Alternate(_) => 3,
            Adversary::GreedyCrossing => 4,
            Adversary::GreedyBand => 5,
            Adversary::GreedyGrowth => 6,
        }
    }

    /// This period's `w`, against the state and the law's command.
    fn choose(self, k: u32, (e, de, u): (f64, f64, f64), side: f64, s: &Spec) -> Profile {
        let (h, d) = (s.period, s.disturbance);
        let push = |on: bool| Profile::constant(h, if on { -side * d } else { side * d });
        let score = |path: &Path| -> f64 {
            let end = path.end();
            match self {
                Adversary::GreedyCrossing => {
                    let (crossing, _) = crossing_and_growth(path, side, None, s.band);
                    crossing - 0.25 * side * end.e - 0.1 * side * end.de * h
                }
                Adversary::GreedyBand => band_exit(path, s),
                _ => {
                    let (_, growth) = crossing_and_growth(path, side, Some(e.abs()), 0.0);
                    growth + 0.1 * end.e.abs()
                }
            }
        };
        match self {
            Adversary::PushOn => push(true),
            Adversary::PushBack => push(false),
            Adversary::Switch(at) => push(k < at),
            Adversary::Alternate(every) => push((k / every).is_multiple_of(2)),
            _ => {
                menu(de, u, h, d)
                    .into_iter()
                    .map(|p| (score(&integrate(e, de, u, &p)), p))
                    .fold((f64::NEG_INFINITY, push(true)), |best, next| {
                        if next.0 > best.0 {
                            next
                        } else {
                            best
                        }
                    })
                    .1
            }
        }
    }

    fn plans_ahead(self) -> bool {
        matches!(
            self,
            Adversary::PushOn | Adversary::PushBack | Adversary::Switch(_)
        )
    }
}

/// A full run of the stateful axis from the case's state, `periods` long, against
/// `adversary`; the simple adversaries stop 12 periods after the band is entered.
pub fn full_run(case: &Case, s: &Spec, adversary: Adversary, periods: u32) -> Outcome {
    let (h, d) = (s.period, s.disturbance);
    let (mut e, mut de) = (case.e, case.de);
    let side = side_of(e, de);
    let tol = tolerance(s, e, de);
    let mut axis = StatefulOaca::new(law(case));
    let mut least = (side * de < 0.0).then_some(e.abs());
    let mut entered: Option<u32> = None;
    let mut out = Outcome {
        covered: true,
        ..Outcome::default()
    };
    let (mut crossing, mut growth) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let (mut exit, mut band_u, mut max_u) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..periods {
        if least.is_none() && side * de <= 0.0 {
            least = Some(e.abs());
        }
        let command = axis.update(e, de);
        let u = command.error_acceleration;
        max_u = max_u.max(u.abs());
        let settled = entered.is_some_and(|k0| k > k0);
        if settled {
            band_u = band_u.max(u.abs());
        }
        if command.law == Law::Band && entered.is_none() {
            entered = Some(k);
        }
        let profile = adversary.choose(k, (e, de, u), side, s);
        let path = integrate(e, de, u, &profile);
        for p in &path.points()[1..] {
            crossing = crossing.max(-side * p.e);
            if let Some(l) = least.as_mut() {
                growth = growth.max(p.e.abs() - l.max(s.band));
                *l = l.min(p.e.abs());
            }
            if settled {
                exit = exit.max(p.e.abs() / s.band).max(p.de.abs() / (2.0 * d * h));
            }
        }
        (e, de) = (path.end().e, path.end().de);
        if adversary.plans_ahead() && entered.is_some_and(|k0| k > k0 + 12) {
            break;
        }
    }
    out.crossing = crossing / s.band;
    out.flag(crossing > s.band + tol, Violation::Crossing);
    out.growth = growth / s.band;
    out.flag(growth > tol, Violation::Growth);
    out.band_exit = exit;
    out.flag(exit > 1.0 + tol / s.band, Violation::BandExit);
    out.band_command = band_u / s.band_command;
    let over = band_u - s.band_command * (1.0 + BAND_TOLERANCE);
    out.flag(over > tol / (h * h), Violation::BandCommand);
    out.command = max_u / s.bound;
    out.flag(out.command > 1.0 + 1e-12, Violation::Command);
    out
}
