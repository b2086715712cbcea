//! What a run's files hold: `run.csv`, its samples, and `summary.json`, its metrics.

use crate::run::RunOutput;
use oaca_control::Law;
use oaca_sim::Record;
use serde::Serialize;
use std::collections::BTreeMap;

/// Column names of a run CSV: `t, q1.., dq1.., q1_ref.., x, y[, z], x_ref.., tau1..,
/// tau_cmd1.., law1..`: `tau` is the torque applied, `tau_cmd` the controller's command
/// before the plant clipped it to the torque limits. A shaped reference (`kind = "ruckig"`)
/// adds its raw target last, `q1_target.., x_target..`, which the metrics measure against.
pub fn run_csv_header(record: &Record) -> Vec<String> {
    let task = ["x", "y", "z"];
    let n = record.dof;
    let mut h = vec!["t".to_string()];
    h.extend((1..=n).map(|i| format!("q{i}")));
    h.extend((1..=n).map(|i| format!("dq{i}")));
    h.extend((1..=n).map(|i| format!("q{i}_ref")));
    h.extend(task[..record.task_dim].iter().map(|s| s.to_string()));
    h.extend(task[..record.task_dim].iter().map(|s| format!("{s}_ref")));
    h.extend((1..=n).map(|i| format!("tau{i}")));
    h.extend((1..=n).map(|i| format!("tau_cmd{i}")));
    h.extend((1..=record.axes()).map(|i| format!("law{i}")));
    if record.target.is_some() {
        h.extend((1..=n).map(|i| format!("q{i}_target")));
        h.extend(
            task[..record.task_dim]
                .iter()
                .map(|s| format!("{s}_target")),
        );
    }
    h
}

/// The run as CSV text. The `law` columns name the law each axis held (`Law::name`).
pub fn run_csv(record: &Record) -> Vec<u8> {
    // About 24 bytes a value.
    let width = Record::width(record.dof, record.task_dim, record.axes())
        + (record.target.as_ref()).map_or(0, |_| Record::target_width(record.dof, record.task_dim));
    let mut out = Vec::with_capacity(record.len() * 24 * width);
    out.extend_from_slice(run_csv_header(record).join(",").as_bytes());
    out.push(b'\n');
    let mut buf = ryu::Buffer::new();
    let (n, m, a) = (record.dof, record.task_dim, record.axes());
    for k in 0..record.len() {
        let mut first = true;
        let mut put = |out: &mut Vec<u8>, v: f64| {
            if !first {
                out.push(b',');
            }
            first = false;
            if v.is_finite() {
                out.extend_from_slice(buf.format_finite(v).as_bytes());
            } else {
                out.extend_from_slice(b"NaN");
            }
        };
        put(&mut out, record.t[k]);
        for (values, w) in [
            (&record.q, n),
            (&record.dq, n),
            (&record.q_ref, n),
            (&record.x, m),
            (&record.x_ref, m),
            (&record.tau, n),
            (&record.tau_cmd, n),
        ] {
            for &v in &values[k * w..(k + 1) * w] {
                put(&mut out, v);
            }
        }
        for law in &record.laws[k * a..(k + 1) * a] {
            out.push(b',');
            out.extend_from_slice(law.name().as_bytes());
        }
        if let Some(target) = &record.target {
            for (values, w) in [(&target.q, n), (&target.x, m)] {
                for &v in &values[k * w..(k + 1) * w] {
                    put(&mut out, v);
                }
            }
        }
        out.push(b'\n');
    }
    out
}

/// `summary.json`: the run's metrics, its limits and how it ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub name: String,
    pub controller: &'static str,
    pub space: &'static str,
    pub alpha: f64,
    pub samples: usize,
    pub mae_joint: Vec<f64>,
    pub mae_task: Vec<f64>,
    pub overshoot_joint: Vec<f64>,
    pub overshoot_task: Vec<f64>,
    pub growth_joint: Vec<f64>,
    pub growth_task: Vec<f64>,
    pub settling_time_joint: Vec<Option<f64>>,
    pub settling_time_task: Vec<Option<f64>>,
    pub time_within_joint: Vec<Option<f64>>,
    pub peak_torque: Vec<f64>,
    pub rms_torque: Vec<f64>,
    pub peak_command: Vec<f64>,
    /// `null` where a joint has no such limit.
    pub limits: LimitsSummary,
    pub command_over_limit: f64,
    /// `within limits`, or how many violations there were.
    pub verdict: String,
    pub violations: Vec<ViolationSummary>,
    pub reference_beyond: Vec<f64>,
    /// The share of axis-samples under each law, by the law's name.
    pub law_share: BTreeMap<&'static str, f64>,
    /// Why the run stopped early, if it did.
    pub stopped: Option<String>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LimitsSummary {
    pub torque: Vec<Option<f64>>,
    pub lower: Vec<Option<f64>>,
    pub upper: Vec<Option<f64>>,
    pub velocity: Vec<Option<f64>>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ViolationSummary {
    pub joint: String,
    pub kind: &'static str,
    pub start: f64,
    pub end: f64,
    pub amount: f64,
}

impl Summary {
    pub fn of(run: &RunOutput) -> Self {
        let (exp, record, m) = (&run.experiment, &run.record, &run.metrics);
        let finite = |values: &[f64]| -> Vec<Option<f64>> {
            values.iter().map(|v| v.is_finite().then_some(*v)).collect()
        };
        Self {
            name: exp.name.clone(),
            controller: exp.controller.kind.name(),
            space: record.space.name(),
            alpha: exp.controller.alpha,
            samples: record.len(),
            mae_joint: m.joint.mae.clone(),
            mae_task: m.task.mae.clone(),
            overshoot_joint: m.joint.overshoot.clone(),
            overshoot_task: m.task.overshoot.clone(),
            growth_joint: m.joint.growth.clone(),
            growth_task: m.task.growth.clone(),
            settling_time_joint: m.joint.settling_time.clone(),
            settling_time_task: m.task.settling_time.clone(),
            time_within_joint: m.joint.time_within.clone(),
            peak_torque: m.peak_torque.clone(),
            rms_torque: m.rms_torque.clone(),
            peak_command: m.peak_command.clone(),
            limits: LimitsSummary {
                torque: finite(&record.limits.torque),
                lower: finite(&record.limits.lower),
                upper: finite(&record.limits.upper),
                velocity: finite(&record.limits.velocity),
            },
            command_over_limit: m.command_over_limit,
            verdict: match record.violations.len() {
                0 => "within limits".to_string(),
                n => format!("{n} limit violations"),
            },
            violations: record
                .violations
                .iter()
                .map(|v| ViolationSummary {
                    joint: record.joint_names[v.joint].clone(),
                    kind: v.kind.name(),
                    start: v.start,
                    end: v.end,
                    amount: v.amount,
                })
                .collect(),
            reference_beyond: record.reference_beyond.clone(),
            law_share: Law::ALL.iter().map(|&l| (l.name(), m.share(l))).collect(),
            stopped: run.halt.as_ref().map(|s| s.to_string()),
        }
    }
}
