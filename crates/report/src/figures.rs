//! The figures of the paper (its Figs. 4-11) and of single runs, built from records.

use crate::plot::{Figure, Panel, Series, Style};
use oaca_control::Law;
use oaca_controller::Space;
use oaca_lab::run::RunOutput;
use oaca_sim::Record;

/// Time series of column `i` of a flat per-sample array of width `width`.
pub fn series(
    name: &str,
    record: &Record,
    values: &[f64],
    width: usize,
    i: usize,
    style: Style,
) -> Series {
    let points = record
        .t
        .iter()
        .copied()
        .zip(Record::column(values, width, i))
        .collect();
    Series::new(name, points, style)
}

fn reference(record: &Record, values: &[f64], width: usize, i: usize) -> Series {
    series("reference", record, values, width, i, Style::Dashed)
}

const TASK_AXES: [&str; 3] = ["x", "y", "z"];

/// "overshoot …, growth …": what the guarantee is about, for a panel's title or a legend.
fn guarantee_note(overshoot: f64, growth: f64) -> String {
    let f = |v: f64| {
        if v == 0.0 {
            "0".to_string()
        } else {
            format!("{v:.1e}")
        }
    };
    format!("overshoot {}, growth {}", f(overshoot), f(growth))
}

/// One run: joint and tool tracking, torques and the law per axis.
pub fn run_figure(run: &RunOutput) -> Figure {
    let r = &run.record;
    let mut fig = Figure::new(format!(
        "{} ({}, alpha = {})",
        run.experiment.name,
        run.experiment.controller.kind.name(),
        run.experiment.controller.alpha
    ))
    .with_columns(2);
    let (joint, task) = (&run.metrics.joint, &run.metrics.task);
    for j in 0..r.dof {
        let name = &r.joint_names[j];
        let note = if r.space == Space::Joint {
            format!(" ({})", guarantee_note(joint.overshoot[j], joint.growth[j]))
        } else {
            String::new()
        };
        fig.push(
            Panel::new(format!("joint {name}{note}"), "t (s)", "rad")
                .with_series(reference(r, &r.q_ref, r.dof, j))
                .with_series(series("actual", r, &r.q, r.dof, j, Style::Line)),
        );
    }
    for i in 0..r.task_dim {
        let note = guarantee_note(task.overshoot[i], task.growth[i]);
        fig.push(
            Panel::new(format!("tool {} ({note})", TASK_AXES[i]), "t (s)", "m")
                .with_series(reference(r, &r.x_ref, r.task_dim, i))
                .with_series(series("actual", r, &r.x, r.task_dim, i, Style::Line)),
        );
    }
    let mut torque = Panel::new("joint torques", "t (s)", "N m");
    for j in 0..r.dof {
        torque.push(series(
            &format!("tau {}", r.joint_names[j]),
            r,
            &r.tau,
            r.dof,
            j,
            Style::Line,
        ));
    }
    fig.push(torque);
    fig.push(law_panel(r));
    fig
}

/// The law on each axis over time, coded by its place in `Law::ALL`.
pub fn law_panel(r: &Record) -> Panel {
    let axes = r.axes();
    let legend: Vec<_> = Law::ALL
        .iter()
        .map(|l| format!("{} {}", *l as u8, l.name()))
        .collect();
    let mut panel = Panel::new(
        format!("law per axis: {}", legend.join(", ")),
        "t (s)",
        "law",
    );
    for a in 0..axes {
        let points =
            r.t.iter()
                .zip(r.laws.iter().skip(a).step_by(axes))
                .map(|(&t, &l)| (t, l as u8 as f64 + 0.06 * a as f64))
                .collect();
        let name = match r.space {
            Space::Joint => r.joint_names[a].clone(),
            Space::Task => TASK_AXES[a].to_string(),
        };
        panel.push(Series::new(name, points, Style::Line));
    }
    panel
}

/// Fig. 4: the desired tip path, with the tip paths of a few runs.
pub fn desired_path(runs: &[&RunOutput]) -> Figure {
    let first = &runs[0].record;
    let xy = |values: &[f64], r: &Record| -> Vec<(f64, f64)> {
        (0..r.len())
            .map(|k| (values[2 * k], values[2 * k + 1]))
            .collect()
    };
    // Equal aspect: the circle is a circle.
    let mut panel = Panel::new("tip path in the x-y plane", "x (m)", "y (m)")
        .with_equal_aspect()
        .with_series(Series::new(
            "desired",
            xy(&first.x_ref, first),
            Style::Dashed,
        ));
    for run in runs {
        panel.push(Series::line(
            format!("OACA, alpha = {}", run.experiment.controller.alpha),
            xy(&run.record.x, &run.record),
        ));
    }
    Figure::new("Fig. 4: the desired tip trajectory (a circle, 10 s per lap)")
        .with_panel(panel)
        // The paths span about twice as much in y as in x.
        .with_panel_size(640, 760)
}

/// Figs. 5-6: one tool coordinate over α.
pub fn tracking_over_alpha(runs: &[&RunOutput], axis: usize, title: &str) -> Figure {
    let first = &runs[0].record;
    let mut panel = Panel::new("", "t (s)", format!("{} (m)", TASK_AXES[axis])).with_series(
        series("desired", first, &first.x_ref, 2, axis, Style::Dashed),
    );
    for run in runs {
        panel.push(series(
            &format!("alpha = {}", run.experiment.controller.alpha),
            &run.record,
            &run.record.x,
            2,
            axis,
            Style::Line,
        ));
    }
    Figure::new(title)
        .with_panel(panel)
        .with_panel_size(900, 480)
}

/// Figs. 7-8: the torque of one joint, one panel per α.
pub fn torque_over_alpha(runs: &[&RunOutput], joint: usize, title: &str) -> Figure {
    let mut fig = Figure::new(title).with_columns(3);
    for run in runs {
        let r = &run.record;
        fig.push(
            Panel::new(
                format!("alpha = {}", run.experiment.controller.alpha),
                "t (s)",
                "N m",
            )
            .with_series(series("", r, &r.tau, r.dof, joint, Style::Line)),
        );
    }
    fig
}

/// MAE in x and y at each α.
pub type MaeCurve = Vec<(f64, [f64; 2])>;

/// Fig. 9: MAE in x and y against α for each controller, with the paper's values.
pub fn mae_over_alpha(by_controller: &[(String, MaeCurve)], paper: &[(f64, [f64; 2])]) -> Figure {
    let mut fig = Figure::new("Fig. 9: mean absolute error against alpha").with_columns(2);
    for (axis, name) in ["x", "y"].iter().enumerate() {
        let mut panel =
            Panel::new(format!("MAE in {name}"), "alpha (1/s)", "MAE (m)").with_log(true, true);
        for (controller, points) in by_controller {
            panel.push(Series::line_markers(
                controller.clone(),
                points.iter().map(|(a, m)| (*a, m[axis])).collect(),
            ));
        }
        panel.push(Series::markers(
            "paper (Table III)",
            paper.iter().map(|(a, m)| (*a, m[axis])).collect(),
        ));
        fig.push(panel);
    }
    fig
}

/// A joint-angle comparison of several runs on the same reference, with their errors.
pub fn joint_comparison(
    runs: &[&RunOutput],
    joints: &[usize],
    title: &str,
    with_laws: bool,
) -> Figure {
    let first = &runs[0].record;
    let mut fig = Figure::new(title).with_columns(2);
    for &j in joints {
        let name = &first.joint_names[j];
        let mut angle = Panel::new(name.to_string(), "t (s)", "rad").with_series(reference(
            first,
            &first.q_ref,
            first.dof,
            j,
        ));
        let mut error = Panel::new(
            format!("error of {name} (reference - actual)"),
            "t (s)",
            "rad",
        );
        for run in runs {
            let r = &run.record;
            let label = run.experiment.controller.kind.name();
            angle.push(series(label, r, &r.q, r.dof, j, Style::Line));
            let e: Vec<(f64, f64)> = (0..r.len())
                .map(|k| (r.t[k], r.q_ref[k * r.dof + j] - r.q[k * r.dof + j]))
                .collect();
            let m = &run.metrics.joint;
            error.push(Series::line(
                format!("{label} ({})", guarantee_note(m.overshoot[j], m.growth[j])),
                e,
            ));
        }
        fig.push(angle);
        fig.push(error);
    }
    if with_laws {
        if let Some(oaca) = runs
            .iter()
            .find(|r| r.record.laws.iter().any(|&l| l != Law::Pd))
        {
            fig.push(law_panel(&oaca.record));
        }
    }
    fig
}
