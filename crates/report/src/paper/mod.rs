//! `oaca paper`: the runs of [`oaca_lab::paper`], written up. Table III as a CSV and as
//! printed text, every run's samples, Figs. 4-11, and a report that holds our numbers
//! against the paper's claims ([`article`], with the study past it in [`limits`]).

mod article;
mod limits;

use crate::figures;
use crate::plot::{render, Figure};
use crate::template::TemplateError;
use oaca_controller::Kind;
use oaca_lab::error::ConfigError;
use oaca_lab::output::run_csv;
use oaca_lab::paper::{Group, PaperRuns, PAPER_TABLE3};
use oaca_lab::run::RunOutput;
use oaca_store::write_atomic;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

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
    #[error("report: {0}")]
    Template(#[from] TemplateError),
    #[error("report: {0} does not start with a `# ` title")]
    Untitled(&'static str),
    #[error("report: the paper made no {0} run")]
    MissingRun(&'static str),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PaperError + '_ {
    move |source| PaperError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// A run's file under `runs/`.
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

    let runs = oaca_lab::paper::run()?;
    let steps: usize = runs.all().map(|r| r.record.len()).sum();
    lap("simulate", &mut timings, log);
    log(&format!(
        "             {} runs, {} control periods",
        runs.all().count(),
        steps
    ));

    let runs_dir = out.join("runs");
    let all: Vec<&RunOutput> = runs.all().collect();
    all.par_iter().try_for_each(|r| {
        let path = runs_dir.join(run_file(r));
        write_atomic(&path, &run_csv(&r.record)).map_err(io(&path))
    })?;
    let path = out.join("table3.csv");
    write_atomic(&path, table3_csv(&runs).as_bytes()).map_err(io(&path))?;
    lap("write runs", &mut timings, log);

    let figs = paper_figures(&runs);
    figs.par_iter().try_for_each(|(stem, fig)| {
        render(fig, &out.join(stem))
            .map(|_| ())
            .map_err(|e| PaperError::Plot {
                stem: stem.to_string(),
                message: e.to_string(),
            })
    })?;
    lap("figures", &mut timings, log);

    let doc = article::report(&runs, &timings)?;
    let md = out.join("report.md");
    write_atomic(&md, doc.markdown().as_bytes()).map_err(io(&md))?;
    let html_path = out.join("report.html");
    let html = doc.html(out).map_err(io(&html_path))?;
    write_atomic(&html_path, html.as_bytes()).map_err(io(&html_path))?;
    lap("report", &mut timings, log);

    let failures = all
        .iter()
        .filter_map(|r| r.halt.as_ref().map(|f| format!("{}: {f}", run_file(r))))
        .collect();
    Ok(PaperSummary {
        out: out.to_path_buf(),
        table3: table3_text(&runs),
        timings,
        failures,
    })
}

fn table3_csv(runs: &PaperRuns) -> String {
    let mut s = String::from("experiment,alpha,controller,mae_x,mae_y,run\n");
    for (g, r) in &runs.article {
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
fn table3_text(runs: &PaperRuns) -> String {
    let mut s = String::from(
        "Table III: MAE in x / y (m); joint-space errors, e0 = 1 rad, de0 = 0.1 rad/s\n",
    );
    s += &format!("{:>3} {:>6}  {:>21}", "exp", "alpha", "paper");
    for kind in Kind::ALL {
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
        for kind in Kind::ALL {
            let r = &runs.table3(kind)[i];
            s += &format!(
                "  {:>10.6}/{:<10.6}",
                r.metrics.task.mae[0], r.metrics.task.mae[1]
            );
        }
        s += "\n";
    }
    s
}

/// The paper's figures by file stem; `templates/paper.md` shows them by these stems.
fn paper_figures(runs: &PaperRuns) -> Vec<(&'static str, Figure)> {
    let oaca = runs.table3(Kind::Oaca);
    let picked: Vec<&RunOutput> = oaca
        .iter()
        .copied()
        .filter(|r| [1.0, 10.0, 400.0].contains(&r.experiment.controller.alpha))
        .collect();
    let by_controller = Kind::ALL
        .iter()
        .map(|&k| {
            let points = runs
                .table3(k)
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
                &runs.group(Group::Fig10),
                &[0, 1],
                "Fig. 10: a reference with jumps and reversals, alpha = 40",
                true,
            ),
        ),
        (
            "fig11_oaca_vs_pid",
            figures::joint_comparison(
                &runs.group(Group::Fig11),
                &[0],
                "Fig. 11: OACA against independent-joint PID on theta1, alpha = 10",
                false,
            ),
        ),
    ]
}
