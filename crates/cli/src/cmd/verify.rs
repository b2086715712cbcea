//! `oaca verify`: the guarantee checked at scale, on one axis, on a full arm, and with a
//! plant that brakes short. Each verdict is the exit code too.

use crate::args::{VerifyArmArgs, VerifyCommand};
use crate::progress;
use anyhow::{anyhow, bail};
use oaca_lab::robot::LoadedRobot;
use oaca_verify::arm::{campaign, ArmRobot, Bounds, Plan};
use oaca_verify::campaign::Campaign;
use std::io::Write;

pub fn run(command: VerifyCommand, out: &mut dyn Write) -> anyhow::Result<()> {
    match command {
        VerifyCommand::Axis {
            cases,
            runs,
            seed,
            disturbance,
        } => {
            let campaign = Campaign { cases, runs, seed };
            if disturbance {
                axis_disturbance(campaign, out)
            } else {
                axis(campaign, out)
            }
        }
        VerifyCommand::Arm(args) => arm(&args, out),
        VerifyCommand::Margin { starts, seed } => margin(starts, seed, out),
    }
}

/// The verdict, whatever became of the lines before it: a closed stdout does not hide it.
fn verdict(verdict: anyhow::Result<()>, printed: std::io::Result<()>) -> anyhow::Result<()> {
    verdict.and_then(|()| Ok(printed?))
}

/// One axis campaign: `run` with a progress bar over `items` cases and runs, its report
/// after a headline of `what` (the counts), and the verdict.
fn axis_campaign<R: std::fmt::Display>(
    campaign: Campaign,
    (name, what, guarantee): (&str, String, &str),
    items: u64,
    run: impl FnOnce(&(dyn Fn(u64) + Sync)) -> (R, u64),
    out: &mut dyn Write,
) -> anyhow::Result<()> {
    if campaign.cases == 0 && campaign.runs == 0 {
        bail!("--cases and --runs are both 0: nothing to check");
    }
    let start = std::time::Instant::now();
    let bar = progress::bar(items, "{bar:40} {pos}/{len} cases and runs, {eta} left");
    let (report, violations) = run(&|n| bar.inc(n));
    bar.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    let printed = writeln!(
        out,
        "oaca verify {name}: {what}, seed {}, {} threads, {seconds:.1} s",
        campaign.seed,
        rayon::current_num_threads(),
    )
    .and_then(|()| write!(out, "{report}"))
    .and_then(|()| match violations {
        0 => writeln!(out, "0 violations"),
        _ => Ok(()),
    });
    match violations {
        0 => verdict(Ok(()), printed),
        n => verdict(Err(anyhow!("{n} violations of {guarantee}")), printed),
    }
}

fn axis(campaign: Campaign, out: &mut dyn Write) -> anyhow::Result<()> {
    let (cases, runs) = (campaign.cases, campaign.runs);
    let what = format!("{cases} cases, {runs} runs and {runs} runs with joint limits");
    // The runs come twice: alone, and with a joint range and a speed limit.
    axis_campaign(
        campaign,
        ("axis", what, "the guarantee"),
        cases + 2 * runs,
        |progress| {
            let report = oaca_verify::campaign::run(campaign, progress);
            let violations = report.violations();
            (report, violations)
        },
        out,
    )
}

fn axis_disturbance(campaign: Campaign, out: &mut dyn Write) -> anyhow::Result<()> {
    let (cases, runs) = (campaign.cases, campaign.runs);
    axis_campaign(
        campaign,
        (
            "axis --disturbance",
            format!("{cases} cases, {runs} runs"),
            "the robust guarantee",
        ),
        cases + runs,
        |progress| {
            let report = oaca_verify::disturbance::run(campaign, progress);
            let violations = report.violations();
            (report, violations)
        },
        out,
    )
}

fn arm(args: &VerifyArmArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    if args.runs == 0 {
        bail!("--runs must be positive");
    }
    if let Err(e) = oaca_control::Oaca::new(1.0, oaca_verify::arm::PERIOD)
        .and_then(|l| l.with_disturbance(args.disturbance))
    {
        bail!("--disturbance {}", e.reason);
    }
    let robot = match args.robot.load(None)? {
        LoadedRobot::TwoLink(_) => ArmRobot::TwoLink,
        LoadedRobot::Urdf(r) => ArmRobot::Urdf(Box::new(r.model().clone())),
    };
    let bar = progress::bar(args.runs, "{bar:40} {pos}/{len} runs, {eta} left");
    let plan = Plan {
        disturbance: args.disturbance,
        floor: args.plan_floor,
    };
    let report = campaign(&robot, (args.runs, args.seed), plan, &|n| bar.inc(n));
    bar.finish_and_clear();
    let bounds = |b: Bounds| {
        format!(
            "crossing ≤ max({:e} |e_s|, {:e} rad), growth ≤ max({:e} |e_s|, {:e} rad)",
            b.crossing.0, b.crossing.1, b.growth.0, b.growth.1
        )
    };
    let mut print = || -> std::io::Result<()> {
        writeln!(
            out,
            "oaca verify arm {}: {} runs, seed {}, disturbance {}{}, {:.1} s\n  stated: {}\n  goal:   {}",
            args.robot.name(),
            report.runs,
            args.seed,
            args.disturbance,
            if args.plan_floor { ", the floor planned" } else { "" },
            report.seconds,
            bounds(Bounds::stated(plan))
                + if args.plan_floor {
                    ", or one band δh² of the largest drift δ planned for (column bands)"
                } else {
                    ""
                },
            bounds(Bounds::GOAL)
        )?;
        writeln!(
            out,
            "  {:<11} {:>9} {:>6} {:>24} {:>24} {:>9} {:>7} {:>8}  worst joint",
            "start",
            "alpha",
            "runs",
            "worst crossing",
            "worst growth",
            "over goal",
            "stated",
            "bands"
        )?;
        for row in report.rows.iter().filter(|r| r.runs > 0) {
            let kind = row.start.name();
            writeln!(
                out,
                "  {kind:<11} {:>4}-{:<4} {:>6} {:>9.2e} rad {:>9.2e} e_s {:>9.2e} rad {:>9.2e} e_s {:>9} {:>7} {:>8}  {}",
                row.alpha.0,
                row.alpha.1,
                row.runs,
                row.crossing.0,
                row.crossing.1,
                row.growth.0,
                row.growth.1,
                row.over_goal,
                row.over_stated,
                if args.plan_floor { format!("{:.2}", row.bands) } else { "-".into() },
                report.joint_names[row.joint]
            )?;
        }
        if report.first_over.is_none() {
            writeln!(out, "0 runs over the stated bounds")?;
        }
        Ok(())
    };
    let printed = print();
    match &report.first_over {
        None => verdict(Ok(()), printed),
        Some((case, outcome)) => verdict(
            Err(anyhow!(
                "{} runs over the stated bounds; the first: {outcome:?} for {case:?}",
                report.rows.iter().map(|r| r.over_stated).sum::<u64>()
            )),
            printed,
        ),
    }
}

fn margin(starts: usize, seed: u64, out: &mut dyn Write) -> anyhow::Result<()> {
    if starts == 0 {
        bail!("--starts must be at least 1");
    }
    let rows = oaca_verify::margin::study(starts, seed);
    let over = rows.iter().filter(|r| !r.within()).count();
    let mut print = || -> std::io::Result<()> {
        writeln!(out, "oaca verify margin: {starts} starts per row, seed {seed}; a plant that realises (1 - rho) of the command")?;
        writeln!(out, "  worst crossing / e0 over all starts and over those the margin can plan, and delta / e0 = 2 rho A h^2 / e0 where the margin covers rho")?;
        writeln!(out, "  last column: over starts of any bound and rate the margin can plan, the worst crossing / delta")?;
        writeln!(
            out,
            "  {:>7} {:>6} {:>6} {:>12} {:>12} {:>12} {:>10}",
            "alpha h", "margin", "rho", "all", "planned", "delta", "any / delta"
        )?;
        for r in &rows {
            writeln!(
                out,
                "  {:>7} {:>6} {:>6} {:>12.3e} {:>12.3e} {:>12} {:>10}{}",
                r.alpha_period,
                r.margin,
                r.shortfall,
                r.worst,
                r.worst_planned,
                r.allowed.map(|a| format!("{a:.3e}")).unwrap_or("-".into()),
                r.worst_share_any
                    .map(|s| format!("{s:.3}"))
                    .unwrap_or("-".into()),
                if r.within() { "" } else { "  OVER" }
            )?;
        }
        if over == 0 {
            writeln!(out, "every row the margin covers is within delta")?;
        }
        Ok(())
    };
    let printed = print();
    match over {
        0 => verdict(Ok(()), printed),
        n => verdict(Err(anyhow!("{n} rows over delta")), printed),
    }
}
