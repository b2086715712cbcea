//! `oaca sweep`: run a sweep or a shard of it, merge shards, report, and print one run's
//! config.

use crate::args::{SweepCommand, SweepRunArgs};
use crate::progress::SweepProgress;
use anyhow::bail;
use std::io::Write;
use std::path::{Path, PathBuf};

pub fn run(command: SweepCommand, out: &mut dyn Write) -> anyhow::Result<()> {
    match command {
        SweepCommand::Run(args) => {
            let (dir, printed) = run_sweep(&args, out)?;
            // The report is work of its own: a closed stdout does not skip it.
            if args.report {
                report(&dir, out)?;
            }
            Ok(printed?)
        }
        SweepCommand::Merge { out: dir, dirs } => merge(&dir, &dirs, out),
        SweepCommand::Report { dir } => report(&dir, out),
        SweepCommand::Config { sweep, run } => config(&sweep, run, out),
    }
}

/// Runs the sweep; the directory its results are in, and whether its line was printed.
fn run_sweep(
    args: &SweepRunArgs,
    out: &mut dyn Write,
) -> anyhow::Result<(PathBuf, std::io::Result<()>)> {
    let plan = oaca_sweep::Plan::load(&args.sweep)?;
    let name = plan.file.name.clone();
    let opts = oaca_sweep::Options {
        out: args
            .out
            .clone()
            .unwrap_or_else(|| Path::new("results").join(&name)),
        jobs: args.jobs.map(usize::from),
        shard: args.shard,
        restart: args.restart,
    };
    let progress = SweepProgress::new(&name);
    let outcome = oaca_sweep::run(&plan, &opts, &progress);
    progress.finish();
    let o = outcome?;
    let part = args.shard.map_or(String::new(), |s| format!(" shard {s}"));
    let printed = writeln!(
        out,
        "sweep {name}{part}: {} runs, {} stopped, {} computed now in {:.1} s; results in {} (results.parquet, results.csv)",
        o.runs,
        o.stopped,
        o.computed,
        o.seconds,
        o.dir.display()
    );
    Ok((o.dir, printed))
}

fn report(dir: &Path, out: &mut dyn Write) -> anyhow::Result<()> {
    let w = oaca_report::sweep::write_sweep_report(dir)?;
    writeln!(
        out,
        "wrote {} and {} ({} figures)",
        w.markdown.display(),
        w.html.display(),
        w.figures
    )?;
    Ok(())
}

fn config(sweep: &Path, run: u64, out: &mut dyn Write) -> anyhow::Result<()> {
    let plan = oaca_sweep::Plan::load(sweep)?;
    if run >= plan.runs() {
        bail!(
            "--run: the sweep has runs 0 to {}, not {run}",
            plan.runs().saturating_sub(1)
        );
    }
    write!(out, "{}", plan.config(run)?)?;
    Ok(())
}

fn merge(dir: &Path, dirs: &[PathBuf], out: &mut dyn Write) -> anyhow::Result<()> {
    let o = oaca_sweep::merge(dir, dirs)?;
    writeln!(
        out,
        "merged {} shards: {} runs, {} stopped; wrote {} (results.parquet, results.csv)",
        dirs.len(),
        o.runs,
        o.stopped,
        o.dir.display()
    )?;
    Ok(())
}
