//! The robust guarantee checked (`docs/guarantee.md` §12): OACA planned for `|w| ≤ δ`, on
//! the plant `ë = u + w`, against adversaries that choose `w` within `±δ` (not noise).
//!
//! - [`exact`]: the period integrated exactly for a piecewise-constant `w`, and the menu of
//!   `w` the adversaries choose from.
//! - [`spec`]: the statement's sets, apart from the law's arithmetic.
//! - [`strata`]: the starts where the statement is hardest.
//! - [`check`]: one period against the whole menu (the induction step), and full runs
//!   against adversaries that push on, push back, switch at any sample, or choose greedily.

pub mod check;
pub mod exact;
pub mod spec;
pub mod strata;

use crate::campaign::{in_parallel, Campaign};
use crate::strata::Unit;
use check::{full_run, one_period, Adversary, Outcome, Violation};
use std::fmt;
use strata::{draw, Case, Stratum};

const CASES_PER_CHUNK: u64 = 1 << 14;
const RUNS_PER_CHUNK: u64 = 64;
/// A run's start is at most this many periods of sure braking (`(A − δ) h`) fast, and the
/// run at most [`MAX_RUN_PERIODS`] long.
const MAX_START_PERIODS: f64 = 1000.0;
pub const MAX_RUN_PERIODS: u32 = 2400;
/// The strata of the runs: every one but the band and the uncovered starts.
const RUN_STRATA: [Stratum; 7] = [
    Stratum::Boundary,
    Stratum::Kink,
    Stratum::TerminalEdge,
    Stratum::KnifeEdge,
    Stratum::Slow,
    Stratum::Region,
    Stratum::DisturbanceEdge,
];

/// One stratum's (or adversary's) tally: the worst of each check, as a share of its bound.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    pub label: &'static str,
    pub count: u64,
    pub covered: u64,
    /// Starts where `C_δ` was too long to compute, not checked.
    pub skipped: u64,
    pub worst: Outcome,
    pub violations: u64,
    pub first_violation: Option<(Violation, Case)>,
}

impl Tally {
    fn new(label: &'static str) -> Self {
        Self {
            label,
            count: 0,
            covered: 0,
            skipped: 0,
            worst: Outcome::default(),
            violations: 0,
            first_violation: None,
        }
    }

    fn add(&mut self, case: &Case, outcome: Option<Outcome>) {
        let Some(o) = outcome else {
            self.skipped += 1;
            return;
        };
        self.count += 1;
        self.covered += u64::from(o.covered);
        self.worst = self.worst.worst_with(&o);
        if let Some(v) = o.violation {
            self.violations += 1;
            self.first_violation = self.first_violation.or(Some((v, *case)));
        }
    }

    fn merge(mut self, other: Tally) -> Tally {
        self.count += other.count;
        self.covered += other.covered;
        self.skipped += other.skipped;
        self.worst = self.worst.worst_with(&other.worst);
        self.violations += other.violations;
        self.first_violation = self.first_violation.or(other.first_violation);
        self
    }
}

fn tallies(labels: &[&'static str]) -> Vec<Tally> {
    labels.iter().map(|&l| Tally::new(l)).collect()
}

fn merge_all(a: Vec<Tally>, b: Vec<Tally>) -> Vec<Tally> {
    a.into_iter().zip(b).map(|(x, y)| x.merge(y)).collect()
}

/// The tallies of a campaign: cases by stratum, runs by adversary.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    pub campaign: Campaign,
    pub cases: Vec<Tally>,
    pub runs: Vec<Tally>,
    /// Wall time of the cases and of the runs (s).
    pub seconds: (f64, f64),
}

impl Report {
    pub fn violations(&self) -> u64 {
        self.cases
            .iter()
            .chain(&self.runs)
            .map(|t| t.violations)
            .sum()
    }
}

/// A run's start: a covered approach of a stratum, bounded, not too fast to run.
fn run_start(index: u64, u: &mut impl Unit) -> Option<(Case, spec::Spec)> {
    let stratum = RUN_STRATA[(index % RUN_STRATA.len() as u64) as usize];
    for _ in 0..20 {
        let Some((case, s)) = draw(stratum, false, u) else {
            continue;
        };
        let quantum = (s.bound - s.disturbance) * s.period;
        let side = if case.e != 0.0 { case.e.signum() } else { 1.0 };
        let fast = case.de.abs() > MAX_START_PERIODS * quantum;
        if !fast && side * case.e > 0.0 && s.covered(case.e, case.de, side, 0.0) == Some(true) {
            return Some((case, s));
        }
    }
    None
}

/// The adversary of the `index`-th run, and the run's length.
fn adversary(index: u64, case: &Case, s: &spec::Spec, u: &mut impl Unit) -> (Adversary, u32) {
    let quantum = (s.bound - s.disturbance) * s.period;
    let periods = (40.0 + 2.0 * case.de.abs() / quantum).min(MAX_RUN_PERIODS as f64) as u32;
    let adversary = match index % Adversary::KINDS.len() as u64 {
        0 => Adversary::PushOn,
        1 => Adversary::PushBack,
        2 => Adversary::Switch((u.unit() * (periods / 2 + 1) as f64) as u32),
        3 => Adversary::Alternate(1 + (u.unit() * 6.0) as u32),
        4 => Adversary::GreedyCrossing,
        5 => Adversary::GreedyBand,
        _ => Adversary::GreedyGrowth,
    };
    (adversary, periods)
}

/// Runs the campaign. `progress` is called with the number of cases and runs finished
/// since its last call (from any thread).
pub fn run(campaign: Campaign, progress: &(dyn Fn(u64) + Sync)) -> Report {
    let strata: Vec<&'static str> = Stratum::ALL.iter().map(|s| s.name()).collect();
    let start = std::time::Instant::now();
    let cases = in_parallel(
        (campaign.seed, 10),
        (campaign.cases, CASES_PER_CHUNK),
        progress,
        &|| tallies(&strata),
        &|index, rng, t: &mut Vec<Tally>| {
            let slot = (index % Stratum::ALL.len() as u64) as usize;
            let stratum = Stratum::ALL[slot];
            match draw(stratum, false, rng) {
                Some((case, s)) => {
                    t[slot].add(&case, one_period(&case, &s, stratum == Stratum::Band))
                }
                None => t[slot].skipped += 1,
            }
        },
        &merge_all,
    );
    let cases_seconds = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let runs = in_parallel(
        (campaign.seed, 11),
        (campaign.runs, RUNS_PER_CHUNK),
        progress,
        &|| tallies(&Adversary::KINDS),
        &|index, rng, t: &mut Vec<Tally>| {
            let slot = (index % Adversary::KINDS.len() as u64) as usize;
            match run_start(index / Adversary::KINDS.len() as u64, rng) {
                Some((case, s)) => {
                    let (adversary, periods) = adversary(index, &case, &s, rng);
                    t[slot].add(&case, Some(full_run(&case, &s, adversary, periods)));
                }
                None => t[slot].skipped += 1,
            }
        },
        &merge_all,
    );
    Report {
        campaign,
        cases,
        runs,
        seconds: (cases_seconds, start.elapsed().as_secs_f64()),
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let table = |f: &mut fmt::Formatter<'_>, title: &str, rows: &[Tally]| {
            writeln!(f, "{title}")?;
            writeln!(
                f,
                "  {:<17} {:>10} {:>10} {:>8} {:>13} {:>12} {:>11} {:>11} {:>9} {:>10}",
                "",
                "count",
                "in C_δ",
                "skipped",
                "crossing/ρ_T",
                "growth/ρ_T",
                "band exit",
                "band |u|",
                "|u|/A",
                "violations"
            )?;
            for t in rows {
                let w = &t.worst;
                writeln!(
                    f,
                    "  {:<17} {:>10} {:>10} {:>8} {:>13.10} {:>12.3e} {:>11.9} {:>11.9} {:>9.6} {:>10}",
                    t.label,
                    t.count,
                    t.covered,
                    t.skipped,
                    w.crossing,
                    w.growth,
                    w.band_exit,
                    w.band_command,
                    w.command,
                    t.violations
                )?;
            }
            for t in rows {
                if let Some((v, case)) = t.first_violation {
                    writeln!(
                        f,
                        "  first violation ({}) in {}: {case:?}",
                        v.name(),
                        t.label
                    )?;
                }
            }
            Ok(())
        };
        let (cases, runs) = self.seconds;
        table(
            f,
            &format!(
                "one-period cases against {} profiles each, by stratum: {cases:.1} s",
                exact::menu(-1.0, 0.0, 1.0, 1.0).len()
            ),
            &self.cases,
        )?;
        if self.campaign.runs > 0 {
            table(
                f,
                &format!("full runs, by adversary: {runs:.1} s"),
                &self.runs,
            )?;
        }
        writeln!(
            f,
            "bounds: crossing ≤ ρ_T, no growth beyond max(|e| before, ρ_T), band |e| ≤ ρ_T and |ė| ≤ 2δh, \
             band |u| ≤ (3 − 2λ)δ, |u| ≤ A; each to {:e} ρ_T + 4ε A h² + {:e} of the start's scale",
            check::BAND_TOLERANCE,
            check::SCALE_TOLERANCE
        )
    }
}
