//! The report of `oaca paper`: `templates/paper.md`, filled from the article's runs.

use super::{limits, run_file, PaperError};
use crate::report::{list, number as f, table, Document};
use crate::template::Template;
use oaca_control::Law;
use oaca_controller::Kind;
use oaca_lab::metrics::{AxisMetrics, RunMetrics};
use oaca_lab::paper::{Group, PaperRuns, PAPER_TABLE3, REGION_ALPHAS, REGION_ERROR, REGION_RATES};
use oaca_lab::run::RunOutput;

const TEMPLATE: Template = Template {
    name: "templates/paper.md",
    text: include_str!("../../templates/paper.md"),
};

/// The first two values, as in the "θ1 / θ2" columns.
fn pair(v: &[f64]) -> String {
    format!("{} / {}", f(v[0]), f(v[1]))
}

/// The column heading of [`shares`]: the laws' names in the order of `Law::ALL`.
fn shares_heading() -> String {
    let names: Vec<_> = Law::ALL.iter().map(|l| l.name()).collect();
    format!("share {}", names.join("/"))
}

/// The share of samples under each law, in the order of `Law::ALL`.
fn shares(m: &RunMetrics) -> String {
    m.law_share
        .iter()
        .map(|s| pct(*s))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn stopped(r: &RunOutput) -> String {
    r.halt.as_ref().map(|f| f.to_string()).unwrap_or_default()
}

fn pct(v: f64) -> String {
    format!("{:.1}%", 100.0 * v)
}

fn verdict(holds: bool, yes: &str, no: &str) -> String {
    if holds { yes } else { no }.to_string()
}

/// The report, `timings` being the laps so far.
pub fn report(runs: &PaperRuns, timings: &[(&str, f64)]) -> Result<Document, PaperError> {
    let substeps = substeps_text(runs);
    let total: f64 = timings.iter().map(|t| t.1).sum();
    let laps: Vec<String> = timings
        .iter()
        .map(|(n, s)| format!("{n} {s:.3} s"))
        .collect();
    let controllers = Kind::ALL
        .iter()
        .map(|k| format!("`{}`: {}", k.name(), k.describe()))
        .collect();
    let mut values = vec![
        ("runs", runs.article.len().to_string()),
        ("substeps", substeps),
        ("limits_runs", runs.limits.len().to_string()),
        ("wall_time", format!("{total:.2}")),
        ("laps", laps.join(", ")),
        ("controllers", list(controllers)),
        ("table3", table3(runs)),
        ("limits", limits::section(runs)?),
        ("runs_table", every_run(runs)),
    ];
    values.extend(mae_falls(runs));
    values.extend(oaca_against_pd(runs));
    values.extend(region(runs));
    values.extend(fig10(runs)?);
    values.extend(fig11(runs)?);
    // Every block of a report ends in a blank line, the last one too.
    let markdown = TEMPLATE.fill(&values)? + "\n\n";
    Document::from_markdown(markdown).ok_or(PaperError::Untitled(TEMPLATE.name))
}

fn table3(runs: &PaperRuns) -> String {
    let mut rows = Vec::new();
    for (i, (alpha, paper)) in PAPER_TABLE3.iter().enumerate() {
        let mut row = vec![
            (i + 1).to_string(),
            alpha.to_string(),
            format!("{:.6}", paper[0]),
            format!("{:.6}", paper[1]),
        ];
        for kind in Kind::ALL {
            let m = &runs.table3(kind)[i].metrics.task.mae;
            row.push(format!("{:.6}", m[0]));
            row.push(format!("{:.6}", m[1]));
        }
        rows.push(row);
    }
    table(
        &[
            "exp", "alpha", "paper x", "paper y", "oaca x", "oaca y", "pd x", "pd y", "ij-pd x",
            "ij-pd y", "ij-pid x", "ij-pid y",
        ],
        rows,
    )
}

/// The MAE in x plus y.
fn mae(r: &RunOutput) -> f64 {
    r.metrics.task.mae[0] + r.metrics.task.mae[1]
}

type Values = Vec<(&'static str, String)>;

/// Claim 1: MAE falls as α rises, with diminishing returns.
fn mae_falls(runs: &PaperRuns) -> Values {
    let oaca = runs.table3(Kind::Oaca);
    let falls = oaca.windows(2).all(|w| mae(w[1]) < mae(w[0]));
    let steps: Vec<String> = oaca
        .windows(2)
        .map(|w| {
            let (a0, a1) = (
                w[0].experiment.controller.alpha,
                w[1].experiment.controller.alpha,
            );
            format!(
                "α {a0} → {a1} (×{:.1}): MAE ÷{:.2}",
                a1 / a0,
                mae(w[0]) / mae(w[1])
            )
        })
        .collect();
    // Diminishing returns: the last step of α buys less than 80% of its ratio.
    let last = &oaca[oaca.len() - 2..];
    let last_gain = (mae(last[0]) / mae(last[1]))
        / (last[1].experiment.controller.alpha / last[0].experiment.controller.alpha);
    vec![
        ("falls", verdict(falls, "agrees", "does not hold")),
        ("diminishing", verdict(last_gain < 0.8, "seen", "not seen")),
        ("mae_steps", steps.join("; ")),
        ("last_gain", format!("{:.0}", 100.0 * last_gain)),
        (
            "paper_fall",
            format!("{:.0}", PAPER_TABLE3[3].1[0] / PAPER_TABLE3[4].1[0]),
        ),
        (
            "paper_last_fall",
            format!("{:.1}", PAPER_TABLE3[4].1[0] / PAPER_TABLE3[5].1[0]),
        ),
    ]
}

/// Claim 2: OACA has lower MAE than PD at every α.
fn oaca_against_pd(runs: &PaperRuns) -> Values {
    let oaca = runs.table3(Kind::Oaca);
    let pd = runs.table3(Kind::Pd);
    let ij_pd = runs.table3(Kind::IjPd);
    let diffs: Vec<f64> = oaca
        .iter()
        .zip(&pd)
        .map(|(o, p)| (mae(p) - mae(o)) / mae(p))
        .collect();
    let max_diff = diffs.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
    // Reproduced: OACA's MAE is lower than PD's by more than 1% at every α.
    let lower = diffs.iter().all(|d| *d > 0.01);
    let switched = oaca
        .iter()
        .map(|r| 1.0 - r.metrics.share(Law::Pd))
        .sum::<f64>()
        / oaca.len() as f64;
    let ij = |f: fn(f64, f64) -> f64, init: f64| {
        oaca.iter()
            .zip(&ij_pd)
            .map(|(o, p)| mae(p) / mae(o))
            .fold(init, f)
    };
    let ij_lower = oaca.iter().zip(&ij_pd).filter(|(o, p)| mae(o) < mae(p));
    vec![
        ("reproduced", verdict(lower, "Reproduced", "Not reproduced")),
        ("max_difference", format!("{max_diff:.1e}")),
        ("switched", format!("{:.1}", 100.0 * switched)),
        ("ij_lower", ij_lower.count().to_string()),
        ("alphas", oaca.len().to_string()),
        (
            "ij_ratio_min",
            format!("{:.2}", ij(f64::min, f64::INFINITY)),
        ),
        ("ij_ratio_max", format!("{:.2}", ij(f64::max, 0.0))),
    ]
}

/// The headings of [`joint_cells`].
fn joint_columns() -> [String; 5] {
    [
        "overshoot θ1/θ2 (rad)".into(),
        "growth θ1/θ2 (rad)".into(),
        "MAE θ1/θ2 (rad)".into(),
        "peak τ1/τ2 (N m)".into(),
        shares_heading(),
    ]
}

/// What tells runs apart on both joints: overshoot, growth, MAE, peak torque, and the
/// share of each law.
fn joint_cells(m: &RunMetrics) -> [String; 5] {
    [
        pair(&m.joint.overshoot),
        pair(&m.joint.growth),
        pair(&m.joint.mae),
        pair(&m.peak_torque),
        shares(m),
    ]
}

/// `first` cells, then `rest`.
fn row(first: impl IntoIterator<Item = String>, rest: [String; 5]) -> Vec<String> {
    first.into_iter().chain(rest).collect()
}

/// The starts inside the overshoot region, where OACA pays off.
fn region(runs: &PaperRuns) -> Values {
    let region = runs.group(Group::Region);
    let mut rows = Vec::new();
    for alpha in REGION_ALPHAS {
        for r in region
            .iter()
            .filter(|r| r.experiment.controller.alpha == alpha)
        {
            let stop_time = 2.0 * REGION_ERROR / -r.experiment.initial.error_rate[0];
            let first = [
                alpha.to_string(),
                format!("{:.2}", stop_time / r.experiment.period),
                r.experiment.controller.kind.name().to_string(),
            ];
            rows.push(row(first, joint_cells(&r.metrics)));
        }
    }
    let header = row(
        ["alpha", "CEA stop time (periods)", "controller"].map(String::from),
        joint_columns(),
    );
    let region_table = table(&header, rows);
    let offgrid = |kind: Kind, worst: fn(f64, f64) -> f64, init: f64| {
        region
            .iter()
            .filter(|r| {
                r.experiment.name.contains("offgrid") && r.experiment.controller.kind == kind
            })
            .flat_map(|r| r.metrics.joint.growth.clone())
            .fold(init, worst)
    };
    vec![
        ("region_table", region_table),
        ("region_error", REGION_ERROR.to_string()),
        ("rate_on_grid", REGION_RATES[0].to_string()),
        ("rate_off_grid", REGION_RATES[1].to_string()),
        ("oaca_offgrid_growth", f(offgrid(Kind::Oaca, f64::max, 0.0))),
        (
            "pd_offgrid_growth",
            f(offgrid(Kind::Pd, f64::min, f64::INFINITY)),
        ),
    ]
}

/// The OACA and baseline runs of a figure, in that order, with their joint metrics.
type Pair<'a> = ([&'a RunOutput; 2], [&'a AxisMetrics; 2]);

fn oaca_and_baseline<'a>(
    runs: &'a PaperRuns,
    group: Group,
    name: &'static str,
) -> Result<Pair<'a>, PaperError> {
    match runs.group(group)[..] {
        [o, b] => Ok(([o, b], [&o.metrics.joint, &b.metrics.joint])),
        _ => Err(PaperError::MissingRun(name)),
    }
}

/// Fig. 10: reference jumps that land in the region.
fn fig10(runs: &PaperRuns) -> Result<Values, PaperError> {
    let (fig10, [o, p]) = oaca_and_baseline(runs, Group::Fig10, "Fig. 10")?;
    let rows = fig10
        .iter()
        .map(|r| {
            let kind = r.experiment.controller.kind.name().to_string();
            row([kind], joint_cells(&r.metrics))
        })
        .collect();
    let fig10_table = table(&row(["Fig. 10 run".into()], joint_columns()), rows);
    Ok(vec![
        ("fig10_table", fig10_table),
        ("fig10_pd_overshoot", pair(&p.overshoot)),
        ("fig10_oaca_overshoot", pair(&o.overshoot)),
        ("fig10_oaca_mae", pair(&o.mae)),
        ("fig10_pd_mae", pair(&p.mae)),
    ])
}

/// Claim 3: OACA tracks θ1 better than PID.
fn fig11(runs: &PaperRuns) -> Result<Values, PaperError> {
    let (fig11, [o, p]) = oaca_and_baseline(runs, Group::Fig11, "Fig. 11")?;
    let rows = fig11
        .iter()
        .map(|r| {
            let m = &r.metrics;
            vec![
                r.experiment.controller.kind.name().to_string(),
                f(m.joint.mae[0]),
                f(m.joint.overshoot[0]),
                f(m.joint.growth[0]),
                m.joint.settling_time[0]
                    .map(|s| format!("{s:.3}"))
                    .unwrap_or("-".into()),
                f(m.peak_torque[0]),
            ]
        })
        .collect();
    let fig11_table = table(
        &[
            "controller (alpha = 10)",
            "MAE θ1 (rad)",
            "overshoot θ1 (rad)",
            "growth θ1 (rad)",
            "settling θ1 (s)",
            "peak τ1 (N m)",
        ],
        rows,
    );
    let settle = |m: &AxisMetrics| {
        m.settling_time[0]
            .map(|s| format!("{s:.2} s"))
            .unwrap_or("never".into())
    };
    let e0 = fig11[1].experiment.initial.error[0].abs();
    Ok(vec![
        ("fig11_table", fig11_table),
        (
            "fig11_mae_verdict",
            verdict(o.mae[0] < p.mae[0], "Agrees", "Does not hold"),
        ),
        (
            "fig11_overshoot_verdict",
            verdict(o.overshoot[0] < p.overshoot[0], "agrees", "does not hold"),
        ),
        ("fig11_oaca_mae", f(o.mae[0])),
        ("fig11_pid_mae", f(p.mae[0])),
        ("fig11_pid_overshoot", f(p.overshoot[0])),
        (
            "fig11_pid_overshoot_share",
            format!("{:.0}", 100.0 * p.overshoot[0] / e0),
        ),
        ("fig11_oaca_overshoot", f(o.overshoot[0])),
        ("fig11_pid_settling", settle(p)),
        ("fig11_oaca_settling", settle(o)),
    ])
}

/// The table of every run of the article.
fn every_run(runs: &PaperRuns) -> String {
    let laws = shares_heading();
    let mut rows = Vec::new();
    for (_, r) in &runs.article {
        let m = &r.metrics;
        rows.push(vec![
            run_file(r),
            r.experiment.controller.alpha.to_string(),
            pair(&m.joint.mae),
            pair(&m.joint.overshoot),
            pair(&m.joint.growth),
            m.joint
                .settling_time
                .iter()
                .map(|s| s.map(|v| format!("{v:.3}")).unwrap_or("-".into()))
                .collect::<Vec<_>>()
                .join(" / "),
            pair(&m.peak_torque),
            pair(&m.rms_torque),
            shares(m),
            stopped(r),
        ]);
    }
    table(
        &[
            "run",
            "alpha",
            "MAE θ1/θ2 (rad)",
            "overshoot θ1/θ2 (rad)",
            "growth θ1/θ2 (rad)",
            "settling θ1/θ2 (s)",
            "peak τ1/τ2 (N m)",
            "RMS τ1/τ2 (N m)",
            laws.as_str(),
            "stopped",
        ],
        rows,
    )
}

/// The plant's RK4 substeps per period as the runs had them: the most common, and the
/// gains of the runs that had others (the fewest within 1e-10 rad per period there,
/// docs/dynamics.md "Plant substeps").
fn substeps_text(runs: &PaperRuns) -> String {
    let mut by_substeps: std::collections::BTreeMap<usize, Vec<f64>> = Default::default();
    for (_, r) in &runs.article {
        let alphas = by_substeps.entry(r.experiment.substeps).or_default();
        if !alphas.contains(&r.experiment.controller.alpha) {
            alphas.push(r.experiment.controller.alpha);
        }
    }
    let Some((&common, _)) = by_substeps.iter().max_by_key(|(_, alphas)| alphas.len()) else {
        return "RK4".into();
    };
    let plural = |n: usize| if n == 1 { "" } else { "s" };
    let others: Vec<String> = by_substeps
        .iter()
        .filter(|(&n, _)| n != common)
        .map(|(n, alphas)| {
            let alphas: Vec<String> = alphas.iter().map(|a| a.to_string()).collect();
            format!("{n} at α = {}", alphas.join(", "))
        })
        .collect();
    let mut text = format!("RK4 with {common} step{} per period", plural(common));
    if !others.is_empty() {
        text += &format!(
            " ({}: the fewest that keep the plant within 1e-10 rad per period)",
            others.join("; ")
        );
    }
    text
}
