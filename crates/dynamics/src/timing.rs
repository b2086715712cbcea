//! A timing harness for the CLI's `oaca bench dynamics` command (and `examples/bench.rs`),
//! not part of the dynamics API: RNEA, CRBA and ABA on pre-drawn random states, median
//! over rounds.

use crate::{aba, crba, rnea, Data, Model};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::time::Instant;

/// Calls per round, rounds and random states used by `oaca bench dynamics`.
pub const DEFAULT_CALLS_PER_ROUND: usize = 100_000;
pub const DEFAULT_ROUNDS: usize = 5;
pub const DEFAULT_STATES: usize = 256;

/// Median time per call, in microseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BenchReport {
    pub rnea_us: f64,
    pub crba_us: f64,
    pub aba_us: f64,
}

impl std::fmt::Display for BenchReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "rnea {:.3} µs, crba {:.3} µs, aba {:.3} µs per call",
            self.rnea_us, self.crba_us, self.aba_us
        )
    }
}

/// Random joint positions within the limits (`[-π, π]` where a joint has none), velocities
/// within the velocity limits (±1 where none), accelerations in ±1 and torques within the
/// effort limits (±1 where none), flattened: state `s` is `[s * nv .. (s + 1) * nv]`.
fn random_states(model: &Model, states: usize, seed: u64) -> [Vec<f64>; 4] {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut uniform = |lo: f64, hi: f64| {
        lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
    };
    let nv = model.nv();
    let mut out: [Vec<f64>; 4] = std::array::from_fn(|_| Vec::with_capacity(states * nv));
    let bound = |b: f64| if b.is_finite() && b > 0.0 { b } else { 1.0 };
    for _ in 0..states {
        for j in model.joints() {
            let l = &j.limits;
            let (lo, hi) = l.sampling_range();
            out[0].push(uniform(lo, hi));
            let v = bound(l.velocity);
            out[1].push(uniform(-v, v));
            out[2].push(uniform(-1.0, 1.0));
            let e = bound(l.effort);
            out[3].push(uniform(-e, e));
        }
    }
    out
}

/// The median of timings (the CLI's bench harnesses report it).
pub fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(|a, b| a.total_cmp(b));
    let n = x.len();
    if n % 2 == 1 {
        x[n / 2]
    } else {
        0.5 * (x[n / 2 - 1] + x[n / 2])
    }
}

fn state(x: &[f64], s: usize, nv: usize) -> &[f64] {
    &x[s * nv..(s + 1) * nv]
}

/// Runs `op(s)` for `calls` calls, cycling `s` over `0..states`; microseconds per call.
fn time_calls(calls: usize, states: usize, mut op: impl FnMut(usize)) -> f64 {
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

/// Times `rnea`, `crba` and `aba`: `calls_per_round` calls per round, cycling over
/// `states` random states, `rounds` rounds (interleaved), median per call.
pub fn bench(model: &Model, calls_per_round: usize, rounds: usize, states: usize) -> BenchReport {
    let (calls, rounds, states) = (calls_per_round.max(1), rounds.max(1), states.max(1));
    let nv = model.nv();
    let [qs, vs, acc, taus] = random_states(model, states, 0x0ACA_D1A5);
    let mut data = Data::new(model);
    let round = |data: &mut Data, calls: usize| -> [f64; 3] {
        let r = time_calls(calls, states, |s| {
            black_box(rnea(
                model,
                data,
                black_box(state(&qs, s, nv)),
                black_box(state(&vs, s, nv)),
                black_box(state(&acc, s, nv)),
            ));
        });
        let c = time_calls(calls, states, |s| {
            black_box(crba(model, data, black_box(state(&qs, s, nv))));
        });
        let a = time_calls(calls, states, |s| {
            black_box(aba(
                model,
                data,
                black_box(state(&qs, s, nv)),
                black_box(state(&vs, s, nv)),
                black_box(state(&taus, s, nv)),
            ));
        });
        [r, c, a]
    };
    round(&mut data, (calls / 10).max(1)); // warm-up
    let mut samples: [Vec<f64>; 3] = Default::default();
    for _ in 0..rounds {
        for (s, t) in samples.iter_mut().zip(round(&mut data, calls)) {
            s.push(t);
        }
    }
    let [r, c, a] = samples;
    BenchReport {
        rnea_us: median(r),
        crba_us: median(c),
        aba_us: median(a),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_within_the_joint_limits() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/urdf/ur5_robot.urdf");
        let ur5 = Model::from_urdf_file(path).unwrap();
        let [q, ..] = random_states(&ur5, 16, 3);
        assert_eq!(q.len(), 16 * 6);
        for (k, x) in q.iter().enumerate() {
            let l = &ur5.joints()[k % 6].limits;
            assert!(
                l.lower <= *x && *x <= l.upper,
                "state within the joint limits"
            );
        }
    }
}
