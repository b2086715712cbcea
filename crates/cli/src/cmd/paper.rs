//! `oaca paper`: every experiment of the article, Table III and the figures.

use crate::args::PaperArgs;
use anyhow::bail;
use oaca_report::paper::run_paper;
use std::io::Write;

pub fn run(args: &PaperArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let start = std::time::Instant::now();
    // Progress lines as the runs finish; a closed stdout stops them, not the paper.
    let mut printed = Ok(());
    let summary = run_paper(&args.out, &mut |line| {
        if printed.is_ok() {
            printed = writeln!(out, "{line}");
        }
    })?;
    let printed = printed.and_then(|()| {
        writeln!(out, "\n{}", summary.table3)?;
        writeln!(
            out,
            "wrote {} (report.html, report.md, table3.csv, runs/, fig04..fig11) in {:.2} s",
            summary.out.display(),
            start.elapsed().as_secs_f64()
        )
    });
    // The verdict first: a closed stdout does not hide it.
    if !summary.failures.is_empty() {
        bail!(
            "some runs stopped early:\n  {}",
            summary.failures.join("\n  ")
        );
    }
    Ok(printed?)
}
