//! OACA against each other controller, run for run: pairs of runs that set everything
//! alike but the controller.

use super::data::Data;
use super::{or_dash, share, TIE};
use crate::report::{number as f, Document};
use oaca_sweep::figure::Stat;
use std::collections::HashMap;

impl Data {
    /// OACA against each other controller on the runs that differ in the controller
    /// alone.
    pub(super) fn pairs(&self, d: &mut Document) {
        let Some(by) = self.by.as_deref() else {
            return;
        };
        let metrics = [
            ("overshoot_joint", "overshoot"),
            ("growth_joint", "growth"),
            ("mae_joint", "MAE"),
            ("peak_command", "peak command"),
            ("violations", "violations"),
        ]
        .map(|(name, label)| (self.results.metric(name), label));
        let mut rows = Vec::new();
        for (part, part_rows) in self.parts() {
            // Runs by everything else they set, but the keys that move with the
            // controller on its axis (such as OACA's margin).
            let along: Vec<String> = self
                .results
                .layout
                .together
                .iter()
                .find(|group| group.iter().any(|k| k == by))
                .cloned()
                .unwrap_or_else(|| vec![by.to_string()]);
            let mut sets: HashMap<String, Vec<usize>> = HashMap::new();
            for &r in &part_rows {
                let set: Vec<String> = self
                    .results
                    .layout
                    .keys
                    .iter()
                    .filter(|k| !along.contains(k))
                    .map(|k| self.key(r, k))
                    .collect();
                sets.entry(set.join("\u{0}")).or_default().push(r);
            }
            let others: Vec<String> = self
                .groups(&part_rows, Some(by))
                .into_iter()
                .map(|(g, _)| g)
                .filter(|g| g != "oaca")
                .collect();
            for other in &others {
                let mut pairs: Vec<(usize, usize)> = sets
                    .values()
                    .filter_map(|set| {
                        let find = |k: &str| set.iter().copied().find(|&r| self.key(r, by) == k);
                        Some((find("oaca")?, find(other)?))
                    })
                    .collect();
                // In run order, not the map's: of equal losses, the first is named.
                pairs.sort_unstable();
                if pairs.is_empty() {
                    continue;
                }
                for (metric, label) in &metrics {
                    let (mut wins, mut losses, mut n, mut ratios) = (0, 0, 0, Vec::new());
                    let mut worst_loss: Option<(f64, usize, usize)> = None;
                    for &(o, p) in &pairs {
                        let (a, b) = (metric[o], metric[p]);
                        if !(a.is_finite() && b.is_finite()) {
                            continue;
                        }
                        n += 1;
                        let tie = TIE.0 + TIE.1 * a.abs().max(b.abs());
                        if a < b - tie {
                            wins += 1;
                        } else if a > b + tie {
                            losses += 1;
                            if worst_loss.is_none_or(|(w, _, _)| a - b > w) {
                                worst_loss = Some((a - b, o, p));
                            }
                        }
                        if b > 0.0 {
                            ratios.push(a / b);
                        }
                    }
                    if n == 0 {
                        continue;
                    }
                    rows.push(vec![
                        part.clone(),
                        other.clone(),
                        label.to_string(),
                        n.to_string(),
                        share(wins, n),
                        share(n - wins - losses, n),
                        share(losses, n),
                        or_dash(Stat::Median.of(&mut ratios)),
                        worst_loss.map_or("–".into(), |(w, o, p)| {
                            format!("{} ({} vs {})", f(w), self.run(o), self.run(p))
                        }),
                    ]);
                }
            }
        }
        if rows.is_empty() {
            return;
        }
        d.h(1, "OACA against the others, run for run");
        d.p(format!(
            "Each pair is two runs that set everything alike but the controller (with `[random] common = true`, their random draws too). OACA wins a pair when its value is lower by more than {} + {}% of the larger, and loses it when higher by as much; the ratio is OACA's value over the other's, median over the pairs where the other's is positive. The largest loss gives both runs.",
            f(TIE.0),
            100.0 * TIE.1
        ));
        d.table(
            &[
                "part",
                "against",
                "metric",
                "pairs",
                "OACA lower",
                "tie",
                "OACA higher",
                "median ratio",
                "largest loss (runs)",
            ],
            rows,
        );
    }
}
