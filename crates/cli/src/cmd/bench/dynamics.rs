//! `oaca bench dynamics`: RNEA, CRBA and ABA of a URDF robot on states drawn beforehand,
//! median over rounds.

use crate::timing::{per_call, rounds, Pick};
use anyhow::{bail, Context};
use oaca_dynamics::{aba, crba, rnea, Data, Model};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::hint::black_box;
use std::io::Write;
use std::path::Path;

/// Random states cycled through: more than a cache of one state would flatter, few enough
/// to stay in the caches as a control loop's state does.
const STATES: usize = 256;

/// The states' seed: every run times the same states.
const SEED: u64 = 0x0ACA_D1A5;

pub fn run(urdf: &Path, calls: usize, rounds: usize, out: &mut dyn Write) -> anyhow::Result<()> {
    if calls == 0 || rounds == 0 {
        bail!("--calls and --rounds must be positive");
    }
    let model =
        Model::from_urdf_file(urdf).with_context(|| format!("--urdf {}", urdf.display()))?;
    writeln!(
        out,
        "{}: nv = {}, {calls} calls per round over {STATES} random states, median of {rounds} rounds",
        urdf.display(),
        model.nv()
    )?;
    let [rnea_us, crba_us, aba_us] = time(&model, calls, rounds);
    writeln!(out, "rnea {rnea_us:>8.3} us/call")?;
    writeln!(out, "crba {crba_us:>8.3} us/call (full symmetric matrix)")?;
    writeln!(out, "aba  {aba_us:>8.3} us/call")?;
    writeln!(
        out,
        "{}",
        serde_json::json!({"rnea_us": rnea_us, "crba_us": crba_us, "aba_us": aba_us})
    )?;
    Ok(())
}

/// Microseconds per call of `rnea`, `crba` and `aba`: `calls` calls per round cycling over
/// [`STATES`] random states, median of `rounds` rounds after a warm-up.
fn time(model: &Model, calls: usize, count: usize) -> [f64; 3] {
    let nv = model.nv();
    let [qs, vs, accs, taus] = random_states(model, STATES, SEED);
    let mut data = Data::new(model);
    let timed = rounds(count, true, Pick::Median, |round| {
        let calls = round.share(calls);
        let r = per_call(calls, STATES, |s| {
            black_box(rnea(
                model,
                &mut data,
                black_box(state(&qs, s, nv)),
                black_box(state(&vs, s, nv)),
                black_box(state(&accs, s, nv)),
            ));
        });
        let c = per_call(calls, STATES, |s| {
            black_box(crba(model, &mut data, black_box(state(&qs, s, nv))));
        });
        let a = per_call(calls, STATES, |s| {
            black_box(aba(
                model,
                &mut data,
                black_box(state(&qs, s, nv)),
                black_box(state(&vs, s, nv)),
                black_box(state(&taus, s, nv)),
            ));
        });
        Ok::<_, std::convert::Infallible>([r, c, a])
    });
    let Ok(times) = timed;
    times
}

/// State `s` of a flattened list (see [`random_states`]).
fn state(x: &[f64], s: usize, nv: usize) -> &[f64] {
    &x[s * nv..(s + 1) * nv]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_within_the_joint_limits() {
        let ur5 = Model::from_urdf_str(oaca_dynamics::robots::UR5_URDF).unwrap();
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

    #[test]
    fn every_algorithm_takes_time_per_call() {
        let ur5 = Model::from_urdf_str(oaca_dynamics::robots::UR5_URDF).unwrap();
        for t in time(&ur5, 200, 3) {
            assert!(t.is_finite() && t > 0.0, "{t}");
        }
        // A robot without moving joints times too.
        let xml = r#"<robot name="statue"><link name="base"/><link name="head">
            <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
            <joint name="neck" type="fixed"><parent link="base"/><child link="head"/></joint></robot>"#;
        let statue = Model::from_urdf_str(xml).unwrap();
        assert!(time(&statue, 10, 1).iter().all(|t| *t >= 0.0));
    }
}
