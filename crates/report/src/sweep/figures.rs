//! The report's figures: those the sweep file asks for, or chosen from its axes, over the
//! levels of the swept keys.

use super::data::{self, Data, Rows};
use crate::plot::{Figure, Heatmap, Panel, Series, Style};
use crate::report::number as f;
use oaca_sweep::figure::{FigureSpec, Stat};

/// A numeric key with more distinct values than this is put into [`BINS`] bins.
const MAX_LEVELS: usize = 12;
const BINS: usize = 10;

impl Data {
    /// The figures chosen from the axes: each numeric key against overshoot and MAE, a
    /// heatmap over the first two, and the distributions of both.
    pub(super) fn default_figures(&self) -> Vec<FigureSpec> {
        let numeric: Vec<String> = self
            .results
            .layout
            .keys
            .iter()
            .filter(|k| self.is_numeric(k))
            .cloned()
            .collect();
        let mut specs = Vec::new();
        for x in &numeric {
            for (metric, stat) in [("overshoot_joint", Stat::Max), ("mae_joint", Stat::Mean)] {
                specs.push(FigureSpec::Lines {
                    x: x.clone(),
                    metric: metric.into(),
                    stat,
                    by: None,
                    log_y: false,
                    title: None,
                });
            }
        }
        if let [x, y, ..] = numeric.as_slice() {
            specs.push(FigureSpec::Heatmap {
                x: x.clone(),
                y: y.clone(),
                metric: "overshoot_joint".into(),
                stat: Stat::Max,
                by: None,
                log: false,
                title: None,
            });
        }
        for metric in ["overshoot_joint", "mae_joint"] {
            specs.push(FigureSpec::Distribution {
                metric: metric.into(),
                by: None,
                log_x: true,
                title: None,
            });
        }
        specs
    }

    /// The levels of `key` over rows: distinct values, or bins of a numeric key with many;
    /// each with its label and a test for a row.
    fn levels(&self, rows: &[usize], key: &str) -> Vec<Level> {
        if !self.is_numeric(key) {
            return self
                .groups(rows, Some(key))
                .into_iter()
                .map(|(label, _)| Level::Text(label))
                .collect();
        }
        let mut values: Vec<f64> = rows.iter().filter_map(|&r| self.number(r, key)).collect();
        values.sort_by(f64::total_cmp);
        values.dedup();
        match (values.first(), values.last()) {
            (Some(&lo), Some(&hi)) if values.len() > MAX_LEVELS => {
                let w = (hi - lo) / BINS as f64;
                (0..BINS)
                    .map(|i| Level::Bin(lo + w * i as f64, lo + w * (i + 1) as f64, i + 1 == BINS))
                    .collect()
            }
            _ => values.into_iter().map(Level::Value).collect(),
        }
    }

    fn level_rows(&self, rows: &[usize], key: &str, level: &Level) -> Rows {
        rows.iter()
            .copied()
            .filter(|&r| match level {
                Level::Text(t) => self.key(r, key) == *t,
                Level::Value(v) => self.number(r, key) == Some(*v),
                Level::Bin(a, b, last) => self
                    .number(r, key)
                    .is_some_and(|x| x >= *a && (x < *b || (*last && x <= *b))),
            })
            .collect()
    }

    /// The figures of a spec with their captions: one (a heatmap: one per part), or none
    /// if no part sweeps its keys.
    pub(super) fn figure(&self, spec: &FigureSpec) -> Vec<(Figure, String)> {
        let by = spec.by().or(self.by.as_deref());
        let metric = spec.metric();
        let values = self.results.metric(metric);
        let mut fig = Figure::new(spec.title().unwrap_or_default());
        let parts = self.parts();
        let label = |part: &str, group: &str| {
            [part, group]
                .iter()
                .filter(|s| !s.is_empty())
                .copied()
                .collect::<Vec<_>>()
                .join(", ")
        };
        let caption = match spec {
            FigureSpec::Lines { x, stat, log_y, .. } => {
                for (part, rows) in &parts {
                    let rows = self.with_key(rows, x);
                    if rows.is_empty() {
                        continue;
                    }
                    let levels = self.levels(&rows, x);
                    let mut panel = Panel::new(
                        label(part, ""),
                        x.as_str(),
                        format!("{metric}, {}", stat.name()),
                    )
                    .with_log(false, *log_y);
                    for (group, g) in self.groups(&rows, by) {
                        let points = levels
                            .iter()
                            .filter_map(|l| {
                                let y = data::stat(&self.level_rows(&g, x, l), &values, *stat);
                                Some((l.position()?, y)).filter(|(_, y)| y.is_finite())
                            })
                            .collect();
                        panel.push(Series::new(group_name(&group), points, Style::LineMarkers));
                    }
                    fig.push(panel);
                }
                format!(
                    "{} of {metric} against {x}, per {}.",
                    stat.name(),
                    by.unwrap_or("run")
                )
            }
            FigureSpec::Distribution { log_x, .. } => {
                for (part, rows) in &parts {
                    let mut panel =
                        Panel::new(label(part, ""), metric, "share of runs at or below")
                            .with_log(*log_x, false);
                    for (group, g) in self.groups(rows, by) {
                        let mut v: Vec<f64> = g
                            .iter()
                            .map(|&r| values[r])
                            .filter(|x| x.is_finite())
                            .collect();
                        v.sort_by(f64::total_cmp);
                        let n = v.len() as f64;
                        let points = v
                            .iter()
                            .enumerate()
                            .map(|(i, &x)| (x, (i + 1) as f64 / n))
                            .collect();
                        panel.push(Series::new(group_name(&group), points, Style::Line));
                    }
                    fig.push(panel);
                }
                let zeros = if *log_x {
                    " On the logarithmic axis, runs at exactly 0 are left of the panel; the curve starts at their share."
                } else {
                    ""
                };
                format!(
                    "The distribution of {metric} over the runs, per {}.{zeros}",
                    by.unwrap_or("run")
                )
            }
            FigureSpec::Heatmap {
                x, y, stat, log, ..
            } => {
                // One figure per part, a row of panels each: a tall grid of every part's
                // panels would make one image too large to view.
                let mut figures: Vec<(String, Vec<Heatmap>)> = Vec::new();
                for (part, rows) in &parts {
                    let rows = self.with_key(&self.with_key(rows, x), y);
                    if rows.is_empty() {
                        continue;
                    }
                    let (xs, ys) = (self.levels(&rows, x), self.levels(&rows, y));
                    let mut heat = Vec::new();
                    for (group, g) in self.groups(&rows, by) {
                        let mut cells = Vec::with_capacity(xs.len() * ys.len());
                        for ly in &ys {
                            let in_y = self.level_rows(&g, y, ly);
                            for lx in &xs {
                                cells.push(data::stat(
                                    &self.level_rows(&in_y, x, lx),
                                    &values,
                                    *stat,
                                ));
                            }
                        }
                        heat.push(
                            Heatmap::new(
                                label(part, &group),
                                x.as_str(),
                                y.as_str(),
                                xs.iter().map(Level::label),
                                ys.iter().map(Level::label),
                                cells,
                            )
                            .with_log(*log),
                        );
                    }
                    figures.push((part.clone(), heat));
                }
                // One colour scale for every panel of every part, so they compare.
                let range = figures
                    .iter()
                    .flat_map(|(_, h)| h.iter().filter_map(Heatmap::data_range))
                    .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
                let caption = format!(
                    "{} of {metric} over {x} and {y}, per {}; one colour scale for every part.",
                    stat.name(),
                    by.unwrap_or("run")
                );
                return figures
                    .into_iter()
                    .map(|(part, heat)| {
                        let mut fig = Figure::new(spec.title().unwrap_or_default());
                        fig.columns = heat.len().clamp(1, 4);
                        for h in heat {
                            fig.push(match range {
                                Some((lo, hi)) => h.with_range(lo, hi),
                                None => h,
                            });
                        }
                        let caption = match part.is_empty() {
                            true => caption.clone(),
                            false => format!("{caption} Part {part}."),
                        };
                        (fig, caption)
                    })
                    .collect();
            }
        };
        match fig.panels.is_empty() {
            true => Vec::new(),
            false => vec![(fig, caption)],
        }
    }
}

/// One level of a key on a figure's axis.
enum Level {
    Text(String),
    Value(f64),
    /// `[a, b)`, or `[a, b]` for the last bin.
    Bin(f64, f64, bool),
}

impl Level {
    fn label(&self) -> String {
        match self {
            Level::Text(t) => t.clone(),
            // Shortest round trip: a swept value as written.
            Level::Value(v) => format!("{v}"),
            Level::Bin(a, b, _) => format!("{}–{}", f(*a), f(*b)),
        }
    }

    /// Where it sits on a numeric axis.
    fn position(&self) -> Option<f64> {
        match self {
            Level::Text(_) => None,
            Level::Value(v) => Some(*v),
            Level::Bin(a, b, _) => Some(0.5 * (a + b)),
        }
    }
}

fn group_name(group: &str) -> String {
    match group.is_empty() {
        true => "all runs".into(),
        false => group.into(),
    }
}
