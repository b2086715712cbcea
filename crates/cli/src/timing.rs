//! The timing harness of every `oaca bench` command: one round times each quantity once,
//! rounds repeat after a warm-up, and each quantity's rounds reduce to one figure. The
//! statistics of `cargo bench` are criterion's; this is the quick figure a command prints.

use std::time::Instant;

/// How a quantity's rounds reduce to the figure a command prints.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    /// The middle round: what a call costs as a rule.
    Median,
    /// The fastest round: a shared machine only slows a round down.
    Fastest,
}

/// Which round a round is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Round {
    /// Before the timed rounds, its figures dropped: the caches and the branch predictor
    /// learn the work, and the CPU leaves its idle clock.
    WarmUp,
    /// Timed round `k`, from 1.
    Timed(usize),
}

impl Round {
    /// How much of `work` (calls, runs) the round does: a tenth (at least one) warms up.
    pub fn share(self, work: usize) -> usize {
        match self {
            Round::WarmUp => (work / 10).max(1),
            Round::Timed(_) => work,
        }
    }
}

/// Runs `round` once to warm up if `warm_up`, then `rounds` times (at least once), and
/// reduces each of the `N` quantities it times by `pick`. One round times every quantity,
/// so a slow spell of the machine falls on all of them alike.
pub fn rounds<const N: usize, E>(
    rounds: usize,
    warm_up: bool,
    pick: Pick,
    mut round: impl FnMut(Round) -> Result<[f64; N], E>,
) -> Result<[f64; N], E> {
    if warm_up {
        round(Round::WarmUp)?;
    }
    let mut samples: [Vec<f64>; N] = std::array::from_fn(|_| Vec::new());
    for k in 1..=rounds.max(1) {
        for (s, t) in samples.iter_mut().zip(round(Round::Timed(k))?) {
            s.push(t);
        }
    }
    Ok(samples.map(|s| reduce(s, pick)))
}

fn reduce(mut x: Vec<f64>, pick: Pick) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len();
    match pick {
        Pick::Fastest => x[0],
        Pick::Median if n % 2 == 1 => x[n / 2],
        Pick::Median => 0.5 * (x[n / 2 - 1] + x[n / 2]),
    }
}

/// Microseconds per call of `op` over `calls` calls (at least one), `op(s)` cycling `s`
/// over `0..states`: states drawn beforehand keep their drawing out of the clock.
pub fn per_call(calls: usize, states: usize, mut op: impl FnMut(usize)) -> f64 {
    let (calls, states) = (calls.max(1), states.max(1));
    let start = Instant::now();
    let mut s = 0;
    for _ in 0..calls {
        op(s);
        s += 1;
        if s == states {
            s = 0;
        }
    }
    start.elapsed().as_secs_f64() * 1e6 / calls as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_reduce_by_the_pick_after_one_warm_up() {
        let times = [f64::NAN, 3.0, 1.0, 2.0, 9.0];
        let mut seen = Vec::new();
        let mut round = |r: Round| -> Result<[f64; 2], ()> {
            seen.push(r);
            let t = match r {
                Round::WarmUp => times[0],
                Round::Timed(k) => times[k],
            };
            Ok([t, -t])
        };
        assert_eq!(rounds(4, true, Pick::Median, &mut round), Ok([2.5, -2.5]));
        assert_eq!(rounds(3, false, Pick::Fastest, &mut round), Ok([1.0, -3.0]));
        assert_eq!(rounds(3, false, Pick::Median, &mut round), Ok([2.0, -2.0]));
        // No rounds asked for: one still runs.
        assert_eq!(rounds(0, false, Pick::Median, &mut round), Ok([3.0, -3.0]));
        assert_eq!(seen[..3], [Round::WarmUp, Round::Timed(1), Round::Timed(2)]);
        assert_eq!(seen.len(), 1 + 4 + 3 + 3 + 1);
        assert_eq!(
            rounds(2, false, Pick::Median, |_| Err::<[f64; 1], _>(7)),
            Err(7)
        );
    }

    #[test]
    fn calls_cycle_over_the_states() {
        let mut seen = Vec::new();
        let us = per_call(7, 3, |s| seen.push(s));
        assert_eq!(seen, [0, 1, 2, 0, 1, 2, 0]);
        assert!(us.is_finite() && us >= 0.0);
        assert_eq!(Round::WarmUp.share(100_000), 10_000);
        assert_eq!(Round::WarmUp.share(4), 1);
        assert_eq!(Round::Timed(2).share(4), 4);
    }
}
