//! The report's section on the study past the paper: `templates/limits.md`, filled from
//! the runs of [`oaca_lab::paper::limits`].

use super::PaperError;
use crate::report::{cell, number as f, table};
use crate::template::Template;
use oaca_controller::Kind;
use oaca_lab::metrics::{RunMetrics, WITHIN};
use oaca_lab::paper::limits::{
    Case, Planned, FLOOR, GRAVITY_FLOOR, MARGIN, MASS_SCALES, ROBOTS, TORQUE_SHARES,
};
use oaca_lab::paper::PaperRuns;
use oaca_lab::run::RunOutput;

const TEMPLATE: Template = Template {
    name: "templates/limits.md",
    text: include_str!("../../templates/limits.md"),
};

fn worst(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, &x| m.max(x))
}

fn mean_mae(m: &RunMetrics) -> f64 {
    m.joint.mae.iter().sum::<f64>() / m.joint.mae.len() as f64
}

/// A goal's two cells: met or not, and the runs that break it (or what was seen when
/// none does).
fn goal(
    [met, seen]: [&'static str; 2],
    broken: Vec<String>,
    none: &str,
) -> [(&'static str, String); 2] {
    let (yes, seen_text) = if broken.is_empty() {
        ("yes", none.to_string())
    } else {
        ("**no**", broken.join("; "))
    };
    [(met, yes.to_string()), (seen, cell(&seen_text))]
}

/// The goals, checked on the runs: the cells of the template's goals table.
fn goals(runs: &[(Planned, RunOutput)]) -> Vec<(&'static str, String)> {
    let oaca = |exact: bool| {
        runs.iter().filter(move |(p, r)| {
            p.case.exact_model() == exact && r.experiment.controller.kind == Kind::Oaca
        })
    };
    let violations: Vec<String> = oaca(true)
        .filter(|(_, r)| r.metrics.position_violation > 0.0 || r.metrics.velocity_violation > 0.0)
        .map(|(p, r)| {
            format!(
                "{} {}: {} rad, {} rad/s",
                p.robot,
                p.case.name(),
                f(r.metrics.position_violation),
                f(r.metrics.velocity_violation)
            )
        })
        .collect();
    let crossings: Vec<String> = oaca(true)
        .filter(|(_, r)| {
            worst(&r.metrics.joint.overshoot).max(worst(&r.metrics.joint.growth)) > FLOOR
        })
        .map(|(p, r)| {
            format!(
                "{} {}: overshoot {} rad, growth {} rad",
                p.robot,
                p.case.name(),
                f(worst(&r.metrics.joint.overshoot)),
                f(worst(&r.metrics.joint.growth))
            )
        })
        .collect();
    let mut worse = Vec::new();
    for (p, o) in oaca(false) {
        let pd = runs.iter().find(|(q, r)| {
            q.robot == p.robot && q.case == p.case && r.experiment.controller.kind == Kind::Pd
        });
        if let Some((_, pd)) = pd {
            for (j, (a, b)) in o
                .metrics
                .joint
                .overshoot
                .iter()
                .zip(&pd.metrics.joint.overshoot)
                .enumerate()
            {
                if *a > b + FLOOR {
                    worse.push(format!(
                        "{} {} joint {}: {} against {} rad",
                        p.robot,
                        p.case.name(),
                        j + 1,
                        f(*a),
                        f(*b)
                    ));
                }
            }
        }
    }
    let over: Vec<String> = runs
        .iter()
        .filter(|(_, r)| {
            r.experiment.controller.kind == Kind::Oaca && r.metrics.command_over_limit > 1.0
        })
        .map(|(p, r)| {
            format!(
                "{} {}: {}",
                p.robot,
                p.case.name(),
                f(r.metrics.command_over_limit)
            )
        })
        .collect();
    [
        goal(
            ["positions_met", "positions_seen"],
            violations,
            "0 violations",
        ),
        goal(["crossings_met", "crossings_seen"], crossings, "none"),
        goal(
            ["model_error_met", "model_error_seen"],
            worse,
            "met on every joint",
        ),
        goal(
            ["commands_met", "commands_seen"],
            over,
            "largest |τ_cmd|/τ_max ≤ 1 in every run",
        ),
    ]
    .concat()
}

/// The section, as a block of the report.
pub fn section(runs: &PaperRuns) -> Result<String, PaperError> {
    let runs = &runs.limits;
    let find = |robot: &str, case: &Case, kind: Kind| {
        runs.iter()
            .find(|(p, r)| {
                p.robot == robot && p.case == *case && r.experiment.controller.kind == kind
            })
            .map(|(_, r)| &r.metrics)
            .ok_or(PaperError::MissingRun("UR5 nominal"))
    };
    let o = find("ur5", &Case::Nominal, Kind::Oaca)?;
    let p = find("ur5", &Case::Nominal, Kind::Pd)?;
    let percent: Vec<String> = TORQUE_SHARES
        .iter()
        .map(|s| format!("{:.0}%", 100.0 * s))
        .collect();
    let scales: Vec<String> = MASS_SCALES.iter().map(|s| s.to_string()).collect();
    let mut values = vec![
        ("margin", MARGIN.to_string()),
        ("torque_shares", percent.join(" and ")),
        ("gravity_floor", GRAVITY_FLOOR.to_string()),
        ("mass_scales", scales.join(" and ")),
        ("ur5_pd_peak", f(p.peak_command[0])),
        ("ur5_pd_over_limit", format!("{:.1}", p.command_over_limit)),
        ("ur5_pd_overshoot", f(worst(&p.joint.overshoot))),
        ("ur5_pd_speed_excess", f(p.velocity_violation)),
        ("ur5_oaca_over_limit", f(o.command_over_limit)),
        ("ur5_oaca_overshoot", f(worst(&o.joint.overshoot))),
        ("ur5_oaca_mae", f(mean_mae(o))),
        ("ur5_pd_mae", f(mean_mae(p))),
        ("floor", format!("{FLOOR:e}")),
        ("robots", robots(runs)),
        ("within", WITHIN.to_string()),
    ];
    values.extend(goals(runs));
    Ok(TEMPLATE.fill(&values)?)
}

/// A table of every run per robot, under its name.
fn robots(runs: &[(Planned, RunOutput)]) -> String {
    let mut blocks = Vec::new();
    for robot in ROBOTS.map(|a| a.name) {
        let rows = runs
            .iter()
            .filter(|(p, _)| p.robot == robot)
            .map(|(p, r)| {
                let m = &r.metrics;
                let within = m
                    .joint
                    .time_within
                    .iter()
                    .try_fold(0.0_f64, |a, t| t.map(|t| a.max(t)));
                vec![
                    p.case.name(),
                    r.experiment.controller.kind.name().to_string(),
                    f(worst(&m.joint.overshoot)),
                    f(worst(&m.joint.growth)),
                    format!("{} / {}", f(m.position_violation), f(m.velocity_violation)),
                    f(m.command_over_limit),
                    f(mean_mae(m)),
                    within.map(|t| format!("{t:.3}")).unwrap_or("never".into()),
                    f(m.reference_beyond),
                    r.halt.as_ref().map(|e| e.to_string()).unwrap_or_default(),
                ]
            })
            .collect();
        let header = [
            "case",
            "controller",
            "overshoot (rad)",
            "growth (rad)",
            "violation pos / vel (rad, rad/s)",
            "peak τ_cmd / τ_max",
            "mean MAE (rad)",
            "to 1e-3 rad (s)",
            "reference clamped by (rad)",
            "stopped",
        ];
        blocks.push(format!("### {robot}\n\n{}", table(&header, rows)));
    }
    blocks.join("\n\n")
}
