//! The report's tables of runs: the overview, the summary per part and controller, and
//! the worst runs.

use super::data::{stat, worst, Data};
use super::{or_dash, share, OVERSHOOT_COUNTED};
use crate::report::{number as f, Document};
use oaca_sweep::figure::Stat;

impl Data {
    pub(super) fn overview(&self, d: &mut Document) {
        let keys: Vec<String> = self
            .results
            .layout
            .keys
            .iter()
            .map(|k| format!("`{k}`"))
            .collect();
        d.p(format!(
            "{} runs over {}. Metrics are per run and, for a per-axis metric, the worst axis: overshoot, growth after arrival and MAE in rad (joint space), torques in N m. `oaca sweep config SWEEP.toml --run R` prints run R's config, for `oaca run`.",
            self.results.len(),
            keys.join(", "),
        ));
    }

    pub(super) fn summary(&self, d: &mut Document) {
        d.h(1, "Summary");
        let header = [
            "part",
            "controller",
            "runs",
            "stopped",
            "worst overshoot (run)",
            "runs overshooting",
            "worst growth (run)",
            "runs with violations",
            "worst peak command (run)",
            "median MAE",
            "worst MAE (run)",
            "median time to 1e-3 rad",
            "runs never within",
        ];
        let metric = |name| self.results.metric(name);
        let overshoot = metric("overshoot_joint");
        let growth = metric("growth_joint");
        let peak_command = metric("peak_command");
        let mae = metric("mae_joint");
        let violations = metric("violations");
        let time_within = metric("time_within_joint");
        let mut rows = Vec::new();
        for (part, part_rows) in self.parts() {
            for (group, g) in self.groups(&part_rows, self.by.as_deref()) {
                let worst = |m: &[f64]| {
                    worst(&g, m)
                        .map_or("–".into(), |(v, r)| format!("{} ({})", f(v), self.run(r)))
                };
                let count = |pred: &dyn Fn(usize) -> bool| g.iter().filter(|&&r| pred(r)).count();
                let stopped = count(&|r| self.text(r, "stopped").is_some());
                let over = count(&|r| overshoot[r] > OVERSHOOT_COUNTED);
                let violating = count(&|r| violations[r] > 0.0);
                rows.push(vec![
                    part.clone(),
                    group.clone(),
                    g.len().to_string(),
                    stopped.to_string(),
                    worst(&overshoot),
                    share(over, g.len()),
                    worst(&growth),
                    share(violating, g.len()),
                    worst(&peak_command),
                    or_dash(stat(&g, &mae, Stat::Median)),
                    worst(&mae),
                    or_dash(stat(&g, &time_within, Stat::Median)),
                    share(
                        count(&|r| time_within[r].is_nan() && mae[r].is_finite()),
                        g.len(),
                    ),
                ]);
            }
        }
        d.table(&header, rows);
        d.p(format!(
            "A run overshoots here when some joint passes its target by more than {} rad. Violations are samples beyond a position or velocity limit, as the plant saw them. The time to 1e-3 rad is the longest any stretch of the reference took to bring every joint within 1e-3 rad of its target for good; a run that ends outside is never within.",
            f(OVERSHOOT_COUNTED)
        ));
    }

    pub(super) fn worst_cases(&self, d: &mut Document) {
        d.h(1, "The worst runs");
        d.p("The worst run of each part and controller for each metric, with what the sweep set in it.");
        let metrics = [
            ("overshoot_joint", "overshoot (rad)"),
            ("growth_joint", "growth after arrival (rad)"),
            ("mae_joint", "MAE (rad)"),
            ("peak_command", "peak commanded torque (N m)"),
            ("command_over_limit", "command over the torque limit"),
            ("position_violation", "beyond a position limit (rad)"),
            ("velocity_violation", "beyond a velocity limit (rad/s)"),
        ];
        for (metric, label) in metrics {
            let metric = self.results.metric(metric);
            let mut rows = Vec::new();
            for (part, part_rows) in self.parts() {
                for (group, g) in self.groups(&part_rows, self.by.as_deref()) {
                    if let Some((v, r)) = worst(&g, &metric) {
                        rows.push(vec![
                            part.clone(),
                            group,
                            f(v),
                            self.run(r).to_string(),
                            self.values(r),
                        ]);
                    }
                }
            }
            if rows.iter().any(|r| r[2] != "0") {
                d.h(2, label);
                d.table(&["part", "controller", "worst", "run", "set"], rows);
            }
        }
    }
}
