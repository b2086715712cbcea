//! `oaca paper`: every experiment of the article, its Table III and Figs. 4-11, and a
//! report that holds our numbers against the paper's claims.

use crate::beyond;
use crate::figures;
use crate::plot::{render, Figure};
use crate::report::{number as f, Document};
use oaca_lab::config::{ConfigError, ControllerKind, Experiment};
use oaca_lab::output::{run_csv, write_atomic};
use oaca_lab::run::{run, RunOutput};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The example configs are the paper's experiments: `oaca paper` runs exactly these.
pub const TABLE3: [&str; 6] = [
    include_str!("../../../examples/table3_alpha1.toml"),
    include_str!("../../../examples/table3_alpha4.toml"),
    include_str!("../../../examples/table3_alpha10.toml"),
    include_str!("../../../examples/table3_alpha40.toml"),
    include_str!("../../../examples/table3_alpha100.toml"),
    include_str!("../../../examples/table3_alpha400.toml"),
];
pub const FIG10: &str = include_str!("../../../examples/fig10_discontinuous.toml");
pub const FIG11: &str = include_str!("../../../examples/fig11_oaca_vs_pid.toml");

/// The paper's Table III: α, MAE in x, MAE in y.
pub const PAPER_TABLE3: [(f64, [f64; 2]); 6] = [
    (1.0, [0.359247, 0.905532]),
    (4.0, [0.070233, 0.275848]),
    (10.0, [0.023898, 0.101000]),
    (40.0, [0.002165, 0.015413]),
    (100.0, [0.000058, 0.001293]),
    (400.0, [0.000040, 0.000065]),
];

/// The α values and initial error of the extra experiments that start inside the
/// overshoot region, with `ė0 = -k α e0` for each `k` of [`REGION_RATES`].
pub const REGION_ALPHAS: [f64; 3] = [4.0, 10.0, 40.0];
pub const REGION_ERROR: f64 = 0.1;
/// `k = 1` is twice the speed the region's boundary allows, with the CEA stop time
/// `-2 e0/ė0 = 2/α` a whole number of periods; `k = 1.0437` puts it between samples
/// (479.06, 191.63 and 47.91 periods), where a CEA held over the last period turns back.
pub const REGION_RATES: [f64; 2] = [1.0, 1.0437];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Group {
    Table3(usize),
    Fig10,
    Fig11,
    Region,
}

/// What `oaca paper` produced, for the caller to print.
pub struct PaperSummary {
    pub out: PathBuf,
    pub table3: String,
    pub timings: Vec<(&'static str, f64)>,
    pub failures: Vec<String>,
}

#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    #[error("embedded experiment: {0}")]
    Config(#[from] ConfigError),
    #[error("writing {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("figure {stem}: {message}")]
    Plot { stem: String, message: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PaperError + '_ {
    move |source| PaperError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn parse(text: &str) -> Result<Experiment, ConfigError> {
    Experiment::from_toml(text, Path::new("examples"))
}

fn with_kind(exp: &Experiment, kind: ControllerKind) -> Experiment {
    let mut e = exp.clone();
    e.controller.kind = kind;
    e
}

/// Every run of the paper, tagged with what it is for.
fn experiments() -> Result<Vec<(Group, Experiment)>, ConfigError> {
    let mut all = Vec::new();
    for (i, text) in TABLE3.iter().enumerate() {
        let exp = parse(text)?;
        for kind in ControllerKind::ALL {
            all.push((Group::Table3(i + 1), with_kind(&exp, kind)));
        }
    }
    let fig10 = parse(FIG10)?;
    for kind in [ControllerKind::Oaca, ControllerKind::Pd] {
        all.push((Group::Fig10, with_kind(&fig10, kind)));
    }
    let fig11 = parse(FIG11)?;
    for kind in [ControllerKind::Oaca, ControllerKind::IjPid] {
        all.push((Group::Fig11, with_kind(&fig11, kind)));
    }
    let base = parse(TABLE3[0])?;
    for alpha in REGION_ALPHAS {
        for (i, rate) in REGION_RATES.iter().enumerate() {
            let mut e = base.clone();
            e.name = match i {
                0 => format!("region-alpha{alpha}"),
                _ => format!("region-offgrid-alpha{alpha}"),
            };
            e.duration = 2.0;
            e.controller.alpha = alpha;
            e.initial.error = vec![REGION_ERROR];
            e.initial.error_rate = vec![-rate * alpha * REGION_ERROR];
            for kind in [ControllerKind::Oaca, ControllerKind::Pd] {
                all.push((Group::Region, with_kind(&e, kind)));
            }
        }
    }
    Ok(all)
}

fn run_file(run: &RunOutput) -> String {
    format!(
        "{}-{}.csv",
        run.experiment.name,
        run.experiment.controller.kind.name()
    )
}

/// Runs the whole article into `out`, calling `log` with progress lines.
pub fn run_paper(out: &Path, log: &mut dyn FnMut(&str)) -> Result<PaperSummary, PaperError> {
    let mut timings = Vec::new();
    let mut clock = Instant::now();
    let mut lap =
        |name: &'static str, timings: &mut Vec<(&'static str, f64)>, log: &mut dyn FnMut(&str)| {
            let s = clock.elapsed().as_secs_f64();
            log(&format!("{name:<12} {:>7.3} s", s));
            timings.push((name, s));
            clock = Instant::now();
        };

    let plan = experiments()?;
    let results: Result<Vec<(Group, RunOutput)>, ConfigError> = plan
        .par_iter()
        .map(|(g, e)| run(e).map(|r| (*g, r)))
        .collect();
    let results = results?;
    // Beyond the paper: PD's peak command on each arm sets the torque-limited cases.
    let calibration: Result<Vec<RunOutput>, ConfigError> =
        beyond::calibration()?.par_iter().map(run).collect();
    let peaks: Vec<Vec<f64>> = calibration?
        .into_iter()
        .map(|r| r.metrics.peak_command)
        .collect();
    let planned = beyond::plan(&peaks)?;
    let beyond_runs: Result<Vec<RunOutput>, ConfigError> =
        planned.par_iter().map(|p| run(&p.experiment)).collect();
    let beyond_runs = beyond_runs?;
    let steps: usize = results
        .iter()
        .map(|(_, r)| r.record.len())
        .chain(beyond_runs.iter().map(|r| r.record.len()))
        .sum();
    lap("simulate", &mut timings, log);
    log(&format!(
        "             {} runs, {} control periods",
        results.len() + beyond_runs.len(),
        steps
    ));

    let runs_dir = out.join("runs");
    let all_runs: Vec<&RunOutput> = results.iter().map(|(_, r)| r).chain(&beyond_runs).collect();
    all_runs.par_iter().try_for_each(|r| {
        let path = runs_dir.join(run_file(r));
        write_atomic(&path, &run_csv(&r.record)).map_err(io(&path))
    })?;
    let table3 = table3_csv(&results);
    let path = out.join("table3.csv");
    write_atomic(&path, table3.as_bytes()).map_err(io(&path))?;
    lap("write runs", &mut timings, log);

    let figs = paper_figures(&results);
    figs.par_iter().try_for_each(|(stem, fig)| {
        render(fig, &out.join(stem))
            .map(|_| ())
            .map_err(|e| PaperError::Plot {
                stem: stem.to_string(),
                message: e.to_string(),
            })
    })?;
    lap("figures", &mut timings, log);

    let doc = report(&results, &planned, &beyond_runs, &timings);
    let md = out.join("report.md");
    write_atomic(&md, doc.markdown().as_bytes()).map_err(io(&md))?;
    let html_path = out.join("report.html");
    let html = doc.html(out).map_err(io(&html_path))?;
    write_atomic(&html_path, html.as_bytes()).map_err(io(&html_path))?;
    lap("report", &mut timings, log);

    let failures = all_runs
        .iter()
        .filter_map(|r| r.stop.as_ref().map(|f| format!("{}: {f}", run_file(r))))
        .collect();
    Ok(PaperSummary {
        out: out.to_path_buf(),
        table3: table3_text(&results),
        timings,
        failures,
    })
}

fn table3_runs(results: &[(Group, RunOutput)], kind: ControllerKind) -> Vec<&RunOutput> {
    results
        .iter()
        .filter(|(g, r)| matches!(g, Group::Table3(_)) && r.experiment.controller.kind == kind)
        .map(|(_, r)| r)
        .collect()
}

fn group(results: &[(Group, RunOutput)], g: Group) -> Vec<&RunOutput> {
    results
        .iter()
        .filter(|(gr, _)| *gr == g)
        .map(|(_, r)| r)
        .collect()
}

fn table3_csv(results: &[(Group, RunOutput)]) -> String {
    let mut s = String::from("experiment,alpha,controller,mae_x,mae_y,run\n");
    for (g, r) in results {
        if let Group::Table3(i) = g {
            let m = &r.metrics.task.mae;
            s += &format!(
                "{i},{},{},{},{},{}\n",
                r.experiment.controller.alpha,
                r.experiment.controller.kind.name(),
                m[0],
                m[1],
                run_file(r)
            );
        }
    }
    s
}

/// Our Table III beside the paper's, as printed text.
fn table3_text(results: &[(Group, RunOutput)]) -> String {
    let mut s = String::from(
        "Table III: MAE in x / y (m); joint-space errors, e0 = 1 rad, de0 = 0.1 rad/s\n",
    );
    s += &format!("{:>3} {:>6}  {:>21}", "exp", "alpha", "paper");
    for kind in ControllerKind::ALL {
        s += &format!("  {:>21}", kind.name());
    }
    s += "\n";
    for (i, (alpha, paper)) in PAPER_TABLE3.iter().enumerate() {
        s += &format!(
            "{:>3} {:>6}  {:>10.6}/{:<10.6}",
            i + 1,
            alpha,
            paper[0],
            paper[1]
        );
        for kind in ControllerKind::ALL {
            let r = &table3_runs(results, kind)[i];
            s += &format!(
                "  {:>10.6}/{:<10.6}",
                r.metrics.task.mae[0], r.metrics.task.mae[1]
            );
        }
        s += "\n";
    }
    s
}

fn paper_figures(results: &[(Group, RunOutput)]) -> Vec<(&'static str, Figure)> {
    let oaca = table3_runs(results, ControllerKind::Oaca);
    let picked: Vec<&RunOutput> = oaca
        .iter()
        .copied()
        .filter(|r| [1.0, 10.0, 400.0].contains(&r.experiment.controller.alpha))
        .collect();
    let by_controller = ControllerKind::ALL
        .iter()
        .map(|&k| {
            let points = table3_runs(results, k)
                .iter()
                .map(|r| {
                    (
                        r.experiment.controller.alpha,
                        [r.metrics.task.mae[0], r.metrics.task.mae[1]],
                    )
                })
                .collect();
            (k.name().to_string(), points)
        })
        .collect::<Vec<_>>();
    vec![
        ("fig04_desired_path", figures::desired_path(&picked)),
        (
            "fig05_x_tracking",
            figures::tracking_over_alpha(&oaca, 0, "Fig. 5: tracking in x for each alpha (OACA)"),
        ),
        (
            "fig06_y_tracking",
            figures::tracking_over_alpha(&oaca, 1, "Fig. 6: tracking in y for each alpha (OACA)"),
        ),
        (
            "fig07_torque_joint1",
            figures::torque_over_alpha(&oaca, 0, "Fig. 7: torque at joint 1 for each alpha (OACA)"),
        ),
        (
            "fig08_torque_joint2",
            figures::torque_over_alpha(&oaca, 1, "Fig. 8: torque at joint 2 for each alpha (OACA)"),
        ),
        (
            "fig09_mae_pd_vs_oaca",
            figures::mae_over_alpha(&by_controller, &PAPER_TABLE3),
        ),
        (
            "fig10_discontinuous",
            figures::joint_comparison(
                &group(results, Group::Fig10),
                &[0, 1],
                "Fig. 10: a reference with jumps and reversals, alpha = 40",
                true,
            ),
        ),
        (
            "fig11_oaca_vs_pid",
            figures::joint_comparison(
                &group(results, Group::Fig11),
                &[0],
                "Fig. 11: OACA against independent-joint PID on theta1, alpha = 10",
                false,
            ),
        ),
    ]
}

/// The first two values, as in the "θ1 / θ2" columns.
fn pair(v: &[f64]) -> String {
    format!("{} / {}", f(v[0]), f(v[1]))
}

/// The column heading of [`shares`]: the laws' names in the order of `Law::ALL`.
fn shares_heading() -> String {
    let names: Vec<_> = oaca_control::Law::ALL.iter().map(|l| l.name()).collect();
    format!("share {}", names.join("/"))
}

/// The share of samples under each law, in the order of `Law::ALL`.
fn shares(m: &oaca_lab::metrics::RunMetrics) -> String {
    m.law_share
        .iter()
        .map(|s| pct(*s))
        .collect::<Vec<_>>()
        .join(" / ")
}

fn stopped(r: &RunOutput) -> String {
    r.stop.as_ref().map(|f| f.to_string()).unwrap_or_default()
}

fn pct(v: f64) -> String {
    format!("{:.1}%", 100.0 * v)
}

fn report(
    results: &[(Group, RunOutput)],
    planned: &[beyond::Planned],
    beyond_runs: &[RunOutput],
    timings: &[(&str, f64)],
) -> Document {
    let laws = shares_heading();
    let mut d = Document::new("OACA on the two-link arm: the paper, reproduced");
    let total: f64 = timings.iter().map(|t| t.1).sum();
    d.p(format!(
        "Produced by `oaca paper`: {} simulated runs of the Sciavicco-Siciliano two-link arm (docs/paper.md §7, textbook model), control period h = 1 ms with the torque held between samples, {}, and {} runs beyond the paper on the two-link arm, the UR5 and the Panda. Wall time {:.2} s ({}).",
        results.len(),
        substeps_text(results),
        beyond_runs.len(),
        total,
        timings.iter().map(|(n, s)| format!("{n} {s:.3} s")).collect::<Vec<_>>().join(", ")
    ));

    d.h(1, "Controllers compared");
    d.list(
        ControllerKind::ALL
            .iter()
            .map(|k| format!("`{}`: {}", k.name(), k.describe()))
            .collect(),
    );
    d.p("The paper does not say how its PD computes torque. `pd` is the like-for-like baseline: the same model-based torque as OACA, driven by the same critically damped PD, with none of the overshoot logic. `ij-pd` and `ij-pid` are what an industrial drive would run. Every comparison below names its baseline.");

    d.h(1, "Table III");
    let mut rows = Vec::new();
    for (i, (alpha, paper)) in PAPER_TABLE3.iter().enumerate() {
        let mut row = vec![
            (i + 1).to_string(),
            alpha.to_string(),
            format!("{:.6}", paper[0]),
            format!("{:.6}", paper[1]),
        ];
        for kind in ControllerKind::ALL {
            let m = &table3_runs(results, kind)[i].metrics.task.mae;
            row.push(format!("{:.6}", m[0]));
            row.push(format!("{:.6}", m[1]));
        }
        rows.push(row);
    }
    d.table(
        &[
            "exp", "alpha", "paper x", "paper y", "oaca x", "oaca y", "pd x", "pd y", "ij-pd x",
            "ij-pd y", "ij-pid x", "ij-pid y",
        ],
        rows,
    );
    d.p("MAE in metres over the 10 s run (eq. 5, every 1 ms sample). Errors live in joint space with e0 = 1 rad and ė0 = 0.1 rad/s on both joints; the tip path is our own circle (the paper does not give its Fig. 4), so the numbers can only be compared in shape, not digit for digit.");

    claims(&mut d, results);

    d.h(1, "Figures");
    for (stem, caption) in [
        ("fig04_desired_path", "Fig. 4: the desired tip path, with the tip paths of OACA at alpha = 1, 10 and 400."),
        ("fig05_x_tracking", "Fig. 5: x against time for each alpha (OACA)."),
        ("fig06_y_tracking", "Fig. 6: y against time for each alpha (OACA)."),
        ("fig07_torque_joint1", "Fig. 7: torque at joint 1 for each alpha (OACA, no torque limit, as in the paper)."),
        ("fig08_torque_joint2", "Fig. 8: torque at joint 2 for each alpha (OACA)."),
        ("fig09_mae_pd_vs_oaca", "Fig. 9: MAE in x and y against alpha for every controller, with the paper's Table III."),
        ("fig10_discontinuous", "Fig. 10: the step reference with two reversals at alpha = 40, OACA against computed-torque PD, and the law OACA applied."),
        ("fig11_oaca_vs_pid", "Fig. 11: theta1 under OACA and under independent-joint PID, alpha = 10."),
    ] {
        d.figure(stem, caption);
    }

    beyond::report(&mut d, planned, beyond_runs);
    choices(&mut d, &substeps_text(results));

    d.h(1, "Every run");
    let mut rows = Vec::new();
    for (_, r) in results {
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
    d.table(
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
    );
    d.p("Overshoot is the largest excursion past zero error, against the sign the error had at the start of each stretch of the reference (stretches are split at reference jumps). Settling is the time after which |e| stays within 2% of its value at t = 0. Each run's samples are in `runs/`, with columns `t,q1,q2,dq1,dq2,q1_ref,q2_ref,x,y,x_ref,y_ref,tau1,tau2,tau_cmd1,tau_cmd2,law1,law2` (tau: the torque applied, tau_cmd: the controller's command before the plant clipped it; law: the law each axis held over the period that starts at the sample).");
    d
}

fn claims(d: &mut Document, results: &[(Group, RunOutput)]) {
    let laws = shares_heading();
    d.h(1, "The paper's claims, checked");
    let oaca = table3_runs(results, ControllerKind::Oaca);
    let pd = table3_runs(results, ControllerKind::Pd);
    let ij_pd = table3_runs(results, ControllerKind::IjPd);
    let mae = |r: &RunOutput| r.metrics.task.mae[0] + r.metrics.task.mae[1];

    d.h(2, "1. MAE falls as α rises, with diminishing returns");
    let falls = |runs: &[&RunOutput]| runs.windows(2).all(|w| mae(w[1]) < mae(w[0]));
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
    let paper_last = PAPER_TABLE3[4].1[0] / PAPER_TABLE3[5].1[0];
    // Diminishing returns: the last step of α buys less than 80% of its ratio.
    let last = &oaca[oaca.len() - 2..];
    let last_gain = (mae(last[0]) / mae(last[1]))
        / (last[1].experiment.controller.alpha / last[0].experiment.controller.alpha);
    d.p(format!(
        "**Falls: {}. Diminishing returns: {}.** With OACA the MAE (x + y) falls at every step: {}. A critically damped error has ∫|e| dt ≈ 4 e0 / α, so the MAE should fall in proportion to α; the last step of α gives {:.0}% of that. The paper's table falls faster than that between α = 40 and 100 (÷{:.0} in x for ×2.5 in α), which no critically damped error can do, and then almost stops (÷{:.1} in x from 100 to 400). Both suggest that its larger-α runs differ in setting (a shorter span, another step size or integrator) rather than a property of OACA.",
        if falls(&oaca) { "agrees" } else { "does not hold" },
        if last_gain < 0.8 { "seen" } else { "not seen" },
        steps.join("; "),
        100.0 * last_gain,
        PAPER_TABLE3[3].1[0] / PAPER_TABLE3[4].1[0],
        paper_last,
    ));

    d.h(2, "2. OACA has lower MAE than PD at every α (Fig. 9)");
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
        .map(|r| 1.0 - r.metrics.share(oaca_control::Law::Pd))
        .sum::<f64>()
        / oaca.len() as f64;
    let ij = |f: fn(f64, f64) -> f64, init: f64| {
        oaca.iter()
            .zip(&ij_pd)
            .map(|(o, p)| mae(p) / mae(o))
            .fold(init, f)
    };
    d.p(format!(
        "**{} against the like-for-like baseline.** From e0 = 1, ė0 = 0.1 the state is outside the overshoot region (ė/e = 0.1 > -α/2), and an exact computed-torque PD does not enter it, so OACA and `pd` give the same result: the largest relative MAE difference over the six α is {:.1e}. OACA leaves PD on {:.1}% of the samples on average, all late in the approach. The critically damped error tends to the region's boundary (its ė/e = -α/2 + 1/(t + e0/k) approaches -α/2 from above), so sampling residuals of order 1e-5 rad tip it across, and CEA then brakes with half the PD's acceleration for a while. At the largest α most of it is `stop` at the tracking floor: errors of 1e-9 to 1e-6 rad with a residual rate sit near the grid limit, where the clamp keeps the next sample from passing zero. Neither moves the MAE beyond the difference above. Against the independent-joint PD (`ij-pd`), OACA's MAE (x + y) is lower at {} of the {} α (ratio ij-pd / oaca from {:.2} to {:.2}), and where it is, the gap comes from the model-based torque, which `pd` has too, not from the overshoot logic.",
        if lower { "Reproduced" } else { "Not reproduced" },
        max_diff,
        100.0 * switched,
        oaca.iter().zip(&ij_pd).filter(|(o, p)| mae(o) < mae(p)).count(),
        oaca.len(),
        ij(f64::min, f64::INFINITY),
        ij(f64::max, 0.0),
    ));

    d.p("OACA does pay off where the PD would overshoot: initial states inside the region, and reference jumps that land there.");
    let mut rows = Vec::new();
    for alpha in REGION_ALPHAS {
        let runs = group(results, Group::Region)
            .into_iter()
            .filter(|r| r.experiment.controller.alpha == alpha);
        for r in runs {
            let m = &r.metrics;
            let stop_time = 2.0 * REGION_ERROR / -r.experiment.initial.error_rate[0];
            rows.push(vec![
                alpha.to_string(),
                format!("{:.2}", stop_time / r.experiment.period),
                r.experiment.controller.kind.name().to_string(),
                pair(&m.joint.overshoot),
                pair(&m.joint.growth),
                pair(&m.joint.mae),
                pair(&m.peak_torque),
                shares(m),
            ]);
        }
    }
    d.table(
        &[
            "alpha",
            "CEA stop time (periods)",
            "controller",
            "overshoot θ1/θ2 (rad)",
            "growth θ1/θ2 (rad)",
            "MAE θ1/θ2 (rad)",
            "peak τ1/τ2 (N m)",
            laws.as_str(),
        ],
        rows,
    );
    let offgrid = |kind: ControllerKind, worst: fn(f64, f64) -> f64, init: f64| {
        group(results, Group::Region)
            .into_iter()
            .filter(|r| {
                r.experiment.name.contains("offgrid") && r.experiment.controller.kind == kind
            })
            .flat_map(|r| r.metrics.joint.growth.clone())
            .fold(init, worst)
    };
    d.p(format!(
        "Initial states inside the overshoot region: e0 = {REGION_ERROR} rad and ė0 = -k α e0 on both joints, k = {} (twice the speed the boundary allows) and k = {}, tracking the Table III path for 2 s. *Growth* is the largest rise of |e| after the error first heads for zero: an arm that arrives and then backs away, which the overshoot column cannot see. From the off-grid starts, where CEA's stop time falls between samples, a CEA held over the whole last period turns the axis back and PD carries it away; the previous version of this law came back 1.5e-4 rad (0.15% of e0) there. OACA now plans the last periods on the sample grid (the `stop` law, docs/guarantee.md), and its growth is at most {} rad, against PD's {} rad or more. What remains is the arm's sampled-data residual (the held torque while B, C and g change within the period), not the law: in exact error space the growth is 0.",
        REGION_RATES[0],
        REGION_RATES[1],
        f(offgrid(ControllerKind::Oaca, f64::max, 0.0)),
        f(offgrid(ControllerKind::Pd, f64::min, f64::INFINITY)),
    ));
    let fig10 = group(results, Group::Fig10);
    let rows = fig10
        .iter()
        .map(|r| {
            let m = &r.metrics;
            vec![
                r.experiment.controller.kind.name().to_string(),
                pair(&m.joint.overshoot),
                pair(&m.joint.growth),
                pair(&m.joint.mae),
                pair(&m.peak_torque),
                shares(m),
            ]
        })
        .collect();
    d.table(
        &[
            "Fig. 10 run",
            "overshoot θ1/θ2 (rad)",
            "growth θ1/θ2 (rad)",
            "MAE θ1/θ2 (rad)",
            "peak τ1/τ2 (N m)",
            laws.as_str(),
        ],
        rows,
    );
    let (o, p) = (&fig10[0].metrics.joint, &fig10[1].metrics.joint);
    d.p(format!(
        "The Fig. 10 reference jumps at t = 1.15 s and 2.62 s to a target just ahead of the arm while it still moves towards the previous one. The computed-torque PD overshoots those targets by {} / {} rad; OACA switches to CEA there, and overshoots by {} / {} rad, with an MAE of {} / {} rad against the PD's {} / {} rad.",
        f(p.overshoot[0]), f(p.overshoot[1]), f(o.overshoot[0]), f(o.overshoot[1]), f(o.mae[0]), f(o.mae[1]), f(p.mae[0]), f(p.mae[1])
    ));

    d.h(2, "3. OACA tracks θ1 better than PID (Fig. 11)");
    let fig11 = group(results, Group::Fig11);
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
    d.table(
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
    let (o, p) = (&fig11[0].metrics.joint, &fig11[1].metrics.joint);
    let settle = |m: &oaca_lab::metrics::AxisMetrics| {
        m.settling_time[0]
            .map(|s| format!("{s:.2} s"))
            .unwrap_or("never".into())
    };
    d.p(format!(
        "**{} on MAE, {} on overshoot.** θ1's MAE is {} rad under OACA and {} rad under the independent-joint PID; the PID overshoots θ1 by {} rad ({:.0}% of e0) where OACA stays within {} rad, and settles to 2% in {} against OACA's {}. The PID's gains (a triple pole at -α/2) are stiffer than the PD's double pole: three times its kp (3α²/4 against α²/4). Without a model, it relies on the integral to undo the lag behind the moving reference, and the integral is what overshoots.",
        if o.mae[0] < p.mae[0] { "Agrees" } else { "Does not hold" },
        if o.overshoot[0] < p.overshoot[0] { "agrees" } else { "does not hold" },
        f(o.mae[0]),
        f(p.mae[0]),
        f(p.overshoot[0]),
        100.0 * p.overshoot[0] / fig11[1].experiment.initial.error[0].abs(),
        f(o.overshoot[0]),
        settle(p),
        settle(o),
    ));
}

/// The plant's RK4 substeps per period as the runs had them: the most common, and the
/// gains of the runs that had others (the fewest within 1e-10 rad per period there,
/// docs/dynamics.md "Plant substeps").
fn substeps_text(results: &[(Group, RunOutput)]) -> String {
    let mut by_substeps: std::collections::BTreeMap<usize, Vec<f64>> = Default::default();
    for (_, r) in results {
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

fn choices(d: &mut Document, substeps: &str) {
    d.h(1, "Choices made where the paper is silent");
    d.list(vec![
        "**Model**: the textbook two-link arm of docs/paper.md §7 (k_r2 not squared in b12), g = 9.81 along -y, no friction, no torque limits (as in the paper).".into(),
        "**Error space and units**: joint space, e0 = 1 rad and ė0 = 0.1 rad/s on both joints. Table III reports x and y MAE of the tip; joint-space errors explain why the paper's x and y MAE differ. Task-space control (`space = \"task\"`) is supported too.".into(),
        "**Desired path** (Fig. 4 is not given): a circle of radius 0.5 m around (1.0, 0.5) m, one lap in 10 s, starting at (1.5, 0.5). It is C∞, with exact feedforward velocity and acceleration; joint references come from analytic inverse kinematics (elbow down), q̇ = J⁻¹ẋ, q̈ = J⁻¹(ẍ - J̇q̇).".into(),
        format!("**Time**: 10 s runs for Table III and Fig. 11, 4 s for Fig. 10, 2 s from inside the region; control period h = 1 ms (α h ≤ 0.4, within OACA's α h ≤ 1, docs/guarantee.md §8), torque held between samples, {substeps}."),
        "**Torque computation**: computed torque, evaluated at the state predicted for mid-period so the held torque produces the commanded acceleration to O(h²).".into(),
        "**OACA on the sample grid**: the article's law (CEA in the overshoot region, PD elsewhere) is clamped each period into the held accelerations that keep a stop on the sample grid feasible without turning back (`stop`); where none exists within the bound the axis brakes as hard as allowed and reports `saturated` (docs/guarantee.md). For α h ≤ 1 a held PD never enters the region from outside, so the article's halving never fires; the interval's ends are what it would converge to.".into(),
        "**Fig. 10 reference**: joint-space steps with two reversals (examples/fig10_discontinuous.toml), initial error (0.5, -0.5) rad.".into(),
        "**Fig. 11**: α = 10 on the Table III setting; the PID is independent-joint with gravity compensation, triple pole at -α/2 through the diagonal inertia at the reference's start posture, conditional-integration anti-windup.".into(),
        "**Metrics**: MAE per eq. 5 over all samples; overshoot (the largest excursion past zero) and growth (the largest rise of |e| after the error first heads for zero) per stretch between reference jumps, at the samples; settling to 2% of the initial error.".into(),
    ]);
}
