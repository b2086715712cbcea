//! `oaca bench`: quick timings of the dynamics, one control period and a sweep, each
//! through the one harness ([`crate::timing`]); the last line of each is JSON.

mod control;
mod dynamics;
mod sweep;

use crate::args::BenchCommand;
use std::io::Write;

pub fn run(command: BenchCommand, out: &mut dyn Write) -> anyhow::Result<()> {
    match command {
        BenchCommand::Dynamics {
            urdf,
            calls,
            rounds,
        } => dynamics::run(&urdf, calls, rounds, out),
        BenchCommand::Sweep {
            sweep,
            jobs,
            rounds,
        } => sweep::run(&sweep, jobs, rounds, out),
        BenchCommand::Control(args) => control::run(&args, out),
    }
}
