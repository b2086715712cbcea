//! The campaign: many cases and runs over the strata, on all cores, reproducible from a
//! seed whatever the number of threads.

use crate::check::{full_run, one_period, Outcome, RunLimits, Violation};
use crate::limits::{draw_limited, limited_run, Edge};
use crate::strata::{draw, Case, Ranges, Stratum, Unit};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;
use std::fmt;

/// Cases per work item: each item has its own generator, seeded from the campaign's seed
/// and the item's index.
const CASES_PER_CHUNK: u64 = 1 << 16;
const RUNS_PER_CHUNK: u64 = 64;
/// The longest a full run may take to converge.
pub const MAX_RUN_PERIODS: u64 = 1_000_000;
/// One full run in this many has an arrival box, `position_tolerance` > 0.
const TOLERANCE_EVERY: u64 = 10;

/// What to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Campaign {
    pub cases: u64,
    pub runs: u64,
    pub seed: u64,
}

/// One stratum's tally.
#[derive(Clone, Debug, PartialEq)]
pub struct Tally {
    pub label: &'static str,
    pub count: u64,
    /// How many started in `S`.
    pub covered: u64,
    pub violations: u64,
    pub worst_crossing: f64,
    pub worst_growth: f64,
    /// The longest run, in periods.
    pub longest: u64,
    /// The first violation met (in index order), with its case.
    pub first_violation: Option<(Violation, Case)>,
    /// The case with the worst crossing or growth, whichever used more of its tolerance.
    pub worst_case: Option<Case>,
    worst_share: f64,
}

impl Tally {
    fn new(label: &'static str) -> Self {
        Self {
            label,
            count: 0,
            covered: 0,
            violations: 0,
            worst_crossing: 0.0,
            worst_growth: 0.0,
            longest: 0,
            first_violation: None,
            worst_case: None,
            worst_share: -1.0,
        }
    }

    fn add(&mut self, case: &Case, outcome: &Outcome, periods: u64) {
        self.count += 1;
        self.covered += u64::from(outcome.covered);
        self.worst_crossing = self.worst_crossing.max(outcome.crossing);
        self.worst_growth = self.worst_growth.max(outcome.growth);
        self.longest = self.longest.max(periods);
        let share = (outcome.crossing / crate::CROSSING_TOLERANCE)
            .max(outcome.growth / crate::GROWTH_TOLERANCE);
        if share > self.worst_share {
            self.worst_share = share;
            self.worst_case = Some(*case);
        }
        if let Some(v) = outcome.violation {
            self.violations += 1;
            self.first_violation = self.first_violation.or(Some((v, *case)));
        }
    }

    /// Merges a later tally of the same label (`other` comes after `self` in index order).
    fn merge(&mut self, other: Tally) {
        self.count += other.count;
        self.covered += other.covered;
        self.violations += other.violations;
        self.worst_crossing = self.worst_crossing.max(other.worst_crossing);
        self.worst_growth = self.worst_growth.max(other.worst_growth);
        self.longest = self.longest.max(other.longest);
        self.first_violation = self.first_violation.or(other.first_violation);
        if other.worst_share > self.worst_share {
            self.worst_share = other.worst_share;
            self.worst_case = other.worst_case;
        }
    }
}

/// The tallies of a campaign.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    pub campaign: Campaign,
    pub cases: Vec<Tally>,
    pub runs: Vec<Tally>,
    /// Full runs with a joint range and a speed limit besides the target, as many as
    /// `runs`; the starts neither can keep are not counted.
    pub limited: Vec<Tally>,
    /// Wall time of the cases, of the runs and of the limited runs (s).
    pub seconds: (f64, f64, f64),
}

impl Report {
    pub fn violations(&self) -> u64 {
        self.cases
            .iter()
            .chain(&self.runs)
            .chain(&self.limited)
            .map(|t| t.violations)
            .sum()
    }
}

const TOLERANCE_LABEL: &str = "with-tolerance";

fn tallies(labels: &[&'static str]) -> Vec<Tally> {
    labels.iter().map(|&l| Tally::new(l)).collect()
}

fn merge_all(mut a: Vec<Tally>, b: Vec<Tally>) -> Vec<Tally> {
    for (x, y) in a.iter_mut().zip(b) {
        x.merge(y);
    }
    a
}

pub(crate) fn generator(seed: u64, stream: u64, chunk: u64) -> Xoshiro256PlusPlus {
    // Distinct, well-mixed seeds per (stream, chunk); SplitMix-style constants.
    let mixed = seed
        ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ chunk.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    Xoshiro256PlusPlus::seed_from_u64(mixed)
}

/// `count` items in chunks of `per_chunk` on all cores, each chunk with its own generator
/// of `stream`, so the result does not depend on the number of threads: `item` adds the
/// `index`-th item to a chunk's tally, and the tallies are merged in index order.
pub(crate) fn in_parallel<T: Send>(
    (seed, stream): (u64, u64),
    (count, per_chunk): (u64, u64),
    progress: &(dyn Fn(u64) + Sync),
    empty: &(dyn Fn() -> T + Sync),
    item: &(dyn Fn(u64, &mut Xoshiro256PlusPlus, &mut T) + Sync),
    merge: &(dyn Fn(T, T) -> T + Sync),
) -> T {
    (0..count.div_ceil(per_chunk))
        .into_par_iter()
        .map(|chunk| {
            let mut rng = generator(seed, stream, chunk);
            let mut t = empty();
            let start = chunk * per_chunk;
            let end = (start + per_chunk).min(count);
            for index in start..end {
                item(index, &mut rng, &mut t);
            }
            progress(end - start);
            t
        })
        .reduce(empty, merge)
}

/// The stratum of the `index`-th case or run: round robin, so every stratum gets its share.
fn stratum_of(index: u64) -> Stratum {
    Stratum::ALL[(index % Stratum::ALL.len() as u64) as usize]
}

/// One checked case or run: the tally it goes to, the case, its outcome and its length;
/// `None` for a start outside what is checked.
type Checked = Option<(usize, Case, Outcome, u64)>;

/// `count` items in chunks of `per_chunk` on all cores, each chunk with its own generator
/// of `stream`. `item` checks the `index`-th item and says which tally (of `labels`) it
/// goes to.
fn tally_in_parallel(
    seed: u64,
    stream: u64,
    (count, per_chunk): (u64, u64),
    labels: &[&'static str],
    progress: &(dyn Fn(u64) + Sync),
    item: &(dyn Fn(u64, &mut Xoshiro256PlusPlus) -> Checked + Sync),
) -> Vec<Tally> {
    in_parallel(
        (seed, stream),
        (count, per_chunk),
        progress,
        &|| tallies(labels),
        &|index, rng, t: &mut Vec<Tally>| {
            if let Some((slot, case, outcome, periods)) = item(index, rng) {
                t[slot].add(&case, &outcome, periods);
            }
        },
        &merge_all,
    )
}

/// Runs the campaign. `progress` is called with the number of cases and runs finished
/// since its last call (from any thread).
pub fn run(campaign: Campaign, progress: &(dyn Fn(u64) + Sync)) -> Report {
    let strata: Vec<&'static str> = Stratum::ALL.iter().map(|s| s.name()).collect();
    let start = std::time::Instant::now();
    let cases = tally_in_parallel(
        campaign.seed,
        0,
        (campaign.cases, CASES_PER_CHUNK),
        &strata,
        progress,
        &|index, rng| {
            let stratum = stratum_of(index);
            let case = draw(stratum, rng, &Ranges::CASES);
            Some((stratum as usize, case, one_period(&case), 1))
        },
    );
    let cases_seconds = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let mut with_box = strata.clone();
    with_box.push(TOLERANCE_LABEL);
    let runs = tally_in_parallel(
        campaign.seed,
        1,
        (campaign.runs, RUNS_PER_CHUNK),
        &with_box,
        progress,
        &|index, rng| {
            let stratum = stratum_of(index / TOLERANCE_EVERY);
            let mut case = draw(stratum, rng, &Ranges::RUNS);
            let with_box = index % TOLERANCE_EVERY == TOLERANCE_EVERY - 1;
            if with_box {
                // A box of 1e-9 to 1e-2 of the initial error.
                let share = (1e-9f64.ln() + rng.unit() * (1e-2f64.ln() - 1e-9f64.ln())).exp();
                case.tolerance = share * case.e.abs().max(case.de.abs() * case.period);
            }
            let limits = RunLimits {
                max_periods: MAX_RUN_PERIODS,
            };
            let run = full_run(&case, limits);
            let slot = if with_box {
                Stratum::ALL.len()
            } else {
                stratum as usize
            };
            Some((slot, case, run.outcome, run.periods))
        },
    );
    let runs_seconds = start.elapsed().as_secs_f64();
    let start = std::time::Instant::now();
    let edges: Vec<&'static str> = Edge::ALL.iter().map(|e| e.name()).collect();
    let limited = tally_in_parallel(
        campaign.seed,
        2,
        (campaign.runs, RUNS_PER_CHUNK),
        &edges,
        progress,
        &|index, rng| {
            let edge = Edge::ALL[(index % Edge::ALL.len() as u64) as usize];
            let case = draw_limited(edge, rng);
            let (outcome, periods) = limited_run(&case, MAX_RUN_PERIODS)?;
            Some((edge as usize, case.case, outcome, periods))
        },
    );
    Report {
        campaign,
        cases,
        runs,
        limited,
        seconds: (cases_seconds, runs_seconds, start.elapsed().as_secs_f64()),
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let table = |f: &mut fmt::Formatter<'_>, title: &str, rows: &[Tally], runs: bool| {
            writeln!(f, "{title}")?;
            writeln!(
                f,
                "  {:<20} {:>12} {:>12} {:>15} {:>15} {:>10}{}",
                "stratum",
                "count",
                "in S",
                "worst crossing",
                "worst growth",
                "violations",
                if runs { "  longest" } else { "" }
            )?;
            for t in rows.iter().filter(|t| t.count > 0) {
                write!(
                    f,
                    "  {:<20} {:>12} {:>12} {:>15.3e} {:>15.3e} {:>10}",
                    t.label, t.count, t.covered, t.worst_crossing, t.worst_growth, t.violations
                )?;
                if runs {
                    write!(f, "  {:>7}", t.longest)?;
                }
                writeln!(f)?;
            }
            for t in rows {
                if let (Some(case), true) = (t.worst_case, t.worst_share > 0.0) {
                    writeln!(f, "  worst {}: {case:?}", t.label)?;
                }
                if let Some((v, case)) = t.first_violation {
                    writeln!(f, "  first {} violation in {}: {case:?}", v.name(), t.label)?;
                }
            }
            Ok(())
        };
        let (cases, runs, limited) = self.seconds;
        table(
            f,
            &format!(
                "one-period cases (the induction step), relative to the period's largest |e|: {cases:.1} s, {:.3e} cases/s",
                self.campaign.cases as f64 / cases
            ),
            &self.cases,
            false,
        )?;
        if self.campaign.runs > 0 {
            table(
                f,
                &format!("full runs, relative to s (the largest |e| before the approach starts): {runs:.1} s"),
                &self.runs,
                true,
            )?;
            table(
                f,
                &format!("full runs with a joint range and a speed limit (crossing: of the target or the range, relative to s): {limited:.1} s"),
                &self.limited,
                true,
            )?;
        }
        Ok(())
    }
}
