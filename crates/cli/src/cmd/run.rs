//! `oaca run`: one experiment from its TOML file.

use crate::args::RunArgs;
use anyhow::{bail, Context};
use oaca_lab::config::Experiment;
use oaca_report::write_run;
use std::io::Write;
use std::path::Path;

pub fn run(args: &RunArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let config = &args.config;
    let text = std::fs::read_to_string(config)
        .with_context(|| format!("cannot read {}", config.display()))?;
    let base = config.parent().unwrap_or(Path::new("."));
    let exp = Experiment::from_toml(&text, base).with_context(|| config.display().to_string())?;
    let dir = args
        .out
        .clone()
        .or(exp.output.clone())
        .unwrap_or_else(|| Path::new("results").join(&exp.name));
    let result = oaca_lab::run::run(&exp).with_context(|| config.display().to_string())?;
    let summary = write_run(&result, &dir)?;
    let printed = writeln!(out, "{summary}").and_then(|()| {
        writeln!(
            out,
            "wrote {} (run.csv, summary.json, tracking.png/svg)",
            dir.display()
        )
    });
    // The verdict first: a closed stdout does not hide it.
    if let Some(stop) = result.halt {
        bail!(
            "{stop} (the samples up to then are in {})",
            dir.join("run.csv").display()
        );
    }
    Ok(printed?)
}
