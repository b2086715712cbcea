//! `oaca bench sweep`: a sweep run with one worker and with J, alternating, in temporary
//! directories; the fastest round of each.

use crate::timing::{rounds as time_rounds, Pick, Round};
use anyhow::Context;
use std::io::Write;
use std::path::Path;

pub fn run(
    sweep: &Path,
    jobs: Option<u16>,
    rounds: u16,
    out: &mut dyn Write,
) -> anyhow::Result<()> {
    let plan = oaca_sweep::Plan::load(sweep)?;
    let jobs = jobs.map_or_else(rayon::current_num_threads, usize::from);
    let tmp = tempfile::tempdir().context("a temporary directory")?;
    writeln!(
        out,
        "{}: {} runs, 1 worker and {jobs}, {rounds} rounds each",
        sweep.display(),
        plan.runs()
    )?;
    // Seconds of each round with 1 worker and with `jobs`; no warm-up, a sweep is long.
    let fastest = time_rounds(usize::from(rounds), false, Pick::Fastest, |round| {
        let round = match round {
            Round::Timed(k) => format!("round {k}"),
            Round::WarmUp => "warm-up".into(),
        };
        let mut seconds = [0.0; 2];
        for (s, j) in seconds.iter_mut().zip([1, jobs]) {
            let opts = oaca_sweep::Options {
                out: tmp.path().join(j.to_string()),
                jobs: Some(j),
                shard: None,
                restart: true,
            };
            let o = oaca_sweep::run(&plan, &opts, &())?;
            *s = o.seconds;
            writeln!(
                out,
                "{round}, {j} worker(s): {:.2} s, {:.0} runs/s, {} stopped",
                o.seconds,
                o.runs as f64 / o.seconds,
                o.stopped
            )?;
        }
        anyhow::Ok(seconds)
    })?;
    let best = fastest.map(|s| plan.runs() as f64 / s);
    let speedup = best[1] / best[0];
    writeln!(
        out,
        "fastest: {:.0} runs/s with 1 worker, {:.0} with {jobs}: speed-up {speedup:.2}x",
        best[0], best[1]
    )?;
    writeln!(
        out,
        "{}",
        serde_json::json!({"runs": plan.runs(), "jobs": jobs, "runs_per_s_1": best[0], "runs_per_s_jobs": best[1], "speedup": speedup})
    )?;
    Ok(())
}
