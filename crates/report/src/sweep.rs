//! `oaca sweep report DIR`: a sweep's results as `report.md` and a self-contained
//! `report.html`. On top, per part and controller, the worst cases and how often each
//! thing went wrong; then OACA against the other controllers run for run; the figures
//! the sweep file asks for (or chosen from its axes); the worst runs, by number, so any
//! can be rerun; and the sweep's definition.

use crate::plot::{render, Figure, Heatmap, Panel, PlotError, Series, Style};
use crate::report::{number as f, Document};
use oaca_sweep::figure::{FigureSpec, Stat, DEFAULT_BY};
use oaca_sweep::plan::{KeyShape, SweepFile, PART};
use oaca_sweep::{Results, SweepError};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Overshoot above this counts as overshoot in the summary (rad or m): far above the
/// arm's crossing floor with an exact model (about 1e-5 rad at most, docs/guarantee.md).
pub const OVERSHOOT_COUNTED: f64 = 1e-4;

/// Two runs' values tie when they differ by at most this, absolute, plus this share of
/// the larger.
pub const TIE: (f64, f64) = (1e-9, 0.01);

/// A numeric key with more distinct values than this is put into [`BINS`] bins.
const MAX_LEVELS: usize = 12;
const BINS: usize = 10;

/// What a report wrote.
#[derive(Debug)]
pub struct Written {
    pub markdown: PathBuf,
    pub html: PathBuf,
    pub figures: usize,
}

#[derive(Debug, thiserror::Error)]
pub enum SweepReportError {
    #[error(transparent)]
    Sweep(#[from] SweepError),
    #[error("{0}")]
    Definition(String),
    #[error("figure: {0}")]
    Figure(#[from] PlotError),
    #[error("writing {}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
}

/// Writes `dir/report.md`, `dir/report.html` and the figures `dir/report-<k>.png` (and
/// `.svg`) from the finished sweep in `dir`.
pub fn write_sweep_report(dir: &Path) -> Result<Written, SweepReportError> {
    let results = oaca_sweep::results(dir)?;
    let file: SweepFile = oaca_lab::config::parse_toml(&results.definition)
        .map_err(|e| SweepReportError::Definition(format!("sweep.json's definition: {e}")))?;
    let data = Data::new(results);
    let mut d = Document::new(format!("Sweep {}", data.results.name));
    data.overview(&mut d);
    data.summary(&mut d);
    data.pairs(&mut d);
    let specs = if file.figures.is_empty() {
        data.default_figures()
    } else {
        file.figures.clone()
    };
    if !specs.is_empty() {
        d.h(1, "Figures");
    }
    let mut figures = 0;
    for spec in &specs {
        for (fig, caption) in data.figure(spec) {
            figures += 1;
            let stem = format!("report-{figures}");
            render(&fig, &dir.join(&stem))?;
            d.figure(stem, caption);
        }
    }
    remove_stale_figures(dir, figures);
    data.worst_cases(&mut d);
    d.h(1, "The sweep");
    d.p(format!(
        "{} runs{}. The sweep file, as run (relative paths are relative to it):",
        data.results.rows.len(),
        data.results
            .shard
            .map_or(String::new(), |s| format!(", shard {s}"))
    ));
    d.p(format!(
        "~~~~toml\n{}\n~~~~",
        data.results.definition.trim_end()
    ));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| SweepReportError::Io { path, error }
    };
    let markdown = dir.join("report.md");
    oaca_lab::output::write_atomic(&markdown, d.markdown().as_bytes()).map_err(io(&markdown))?;
    let html = dir.join("report.html");
    let page = d.html(dir).map_err(io(&html))?;
    oaca_lab::output::write_atomic(&html, page.as_bytes()).map_err(io(&html))?;
    Ok(Written {
        markdown,
        html,
        figures,
    })
}

/// Removes the figures of an earlier report that this one does not have.
fn remove_stale_figures(dir: &Path, figures: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let stale = name
            .to_str()
            .and_then(|n| n.strip_prefix("report-"))
            .and_then(|n| n.strip_suffix(".png").or_else(|| n.strip_suffix(".svg")))
            .and_then(|k| k.parse::<usize>().ok())
            .is_some_and(|k| k > figures);
        if stale {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The results with their columns by name.
struct Data {
    results: Results,
    index: HashMap<String, usize>,
    shapes: HashMap<String, KeyShape>,
    /// The key runs are grouped by, when it is swept.
    by: Option<String>,
}

/// Rows of one part, or of one group, by index.
type Rows = Vec<usize>;

impl Data {
    fn new(results: Results) -> Self {
        let index = results
            .layout
            .columns
            .iter()
            .enumerate()
            .map(|(i, c)| (c.name.clone(), i))
            .collect();
        let shapes = results
            .layout
            .keys
            .iter()
            .cloned()
            .zip(results.layout.shapes.iter().cloned())
            .collect();
        let by = results
            .layout
            .keys
            .iter()
            .find(|k| *k == DEFAULT_BY)
            .cloned();
        Self {
            results,
            index,
            shapes,
            by,
        }
    }

    fn cell(&self, row: usize, column: &str) -> Option<&str> {
        let i = *self.index.get(column)?;
        self.results.rows[row].get(i).filter(|s| !s.is_empty())
    }

    /// A metric of a run: its column, or the worst of its axes for a per-axis metric's
    /// name; NaN where the run has none.
    fn metric(&self, row: usize, name: &str) -> f64 {
        let parse = |s: &str| s.parse::<f64>().unwrap_or(f64::NAN);
        if self.index.contains_key(name) {
            return self.cell(row, name).map_or(f64::NAN, parse);
        }
        (1..)
            .map(|i| format!("{name}_{i}"))
            .take_while(|c| self.index.contains_key(c))
            .filter_map(|c| self.cell(row, &c).map(parse))
            .fold(f64::NAN, f64::max)
    }

    /// A swept key's value in a run, as text (a list as `[a, b]`); empty if not set.
    fn key(&self, row: usize, key: &str) -> String {
        match self.shapes.get(key) {
            Some(KeyShape::Floats(n)) => {
                let cells: Vec<&str> = (1..=*n)
                    .filter_map(|i| self.cell(row, &format!("{key}_{i}")))
                    .collect();
                match cells.is_empty() {
                    true => String::new(),
                    false => format!("[{}]", cells.join(", ")),
                }
            }
            _ => self.cell(row, key).unwrap_or_default().to_string(),
        }
    }

    fn is_numeric(&self, key: &str) -> bool {
        matches!(self.shapes.get(key), Some(KeyShape::Int | KeyShape::Float))
    }

    /// The rows by the value of `key`, in order of first appearance; all rows in one
    /// group named "" without a key.
    fn groups(&self, rows: &[usize], key: Option<&str>) -> Vec<(String, Rows)> {
        let mut groups: Vec<(String, Rows)> = Vec::new();
        for &r in rows {
            let name = key.map_or(String::new(), |k| self.key(r, k));
            match groups.iter_mut().find(|(n, _)| *n == name) {
                Some((_, g)) => g.push(r),
                None => groups.push((name, vec![r])),
            }
        }
        groups
    }

    /// The rows of each part (one part named "" without parts).
    fn parts(&self) -> Vec<(String, Rows)> {
        let all: Rows = (0..self.results.rows.len()).collect();
        let part = self.index.contains_key(PART).then_some(PART);
        self.groups(&all, part)
    }

    fn run(&self, row: usize) -> &str {
        self.results.rows[row].get(0).unwrap_or_default()
    }

    /// A run's swept values, for a table: `key = value, ...` without the part and `by`.
    fn values(&self, row: usize) -> String {
        self.results
            .layout
            .keys
            .iter()
            .filter(|k| k.as_str() != PART && Some(k.as_str()) != self.by.as_deref())
            .map(|k| (k, self.key(row, k)))
            .filter(|(_, v)| !v.is_empty())
            .map(|(k, v)| format!("{k} = {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The worst (largest) finite value of a metric over rows, with its row.
    fn worst(&self, rows: &[usize], metric: &str) -> Option<(f64, usize)> {
        rows.iter()
            .map(|&r| (self.metric(r, metric), r))
            .filter(|(v, _)| v.is_finite())
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    fn overview(&self, d: &mut Document) {
        let keys: Vec<String> = self
            .results
            .layout
            .keys
            .iter()
            .map(|k| format!("`{k}`"))
            .collect();
        d.p(format!(
            "{} runs over {}. Metrics are per run and, for a per-axis metric, the worst axis: overshoot, growth after arrival and MAE in rad (joint space), torques in N m. `oaca sweep config SWEEP.toml --run R` prints run R's config, for `oaca run`.",
            self.results.rows.len(),
            keys.join(", "),
        ));
    }

    fn summary(&self, d: &mut Document) {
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
        let mut rows = Vec::new();
        for (part, part_rows) in self.parts() {
            for (group, g) in self.groups(&part_rows, self.by.as_deref()) {
                let worst = |m: &str| {
                    self.worst(&g, m)
                        .map_or("–".into(), |(v, r)| format!("{} ({})", f(v), self.run(r)))
                };
                let count = |pred: &dyn Fn(usize) -> bool| g.iter().filter(|&&r| pred(r)).count();
                let stopped = count(&|r| self.cell(r, "stopped").is_some());
                let over = count(&|r| self.metric(r, "overshoot_joint") > OVERSHOOT_COUNTED);
                let violating = count(&|r| self.metric(r, "violations") > 0.0);
                let mut mae: Vec<f64> = g
                    .iter()
                    .map(|&r| self.metric(r, "mae_joint"))
                    .filter(|v| v.is_finite())
                    .collect();
                rows.push(vec![
                    part.clone(),
                    group.clone(),
                    g.len().to_string(),
                    stopped.to_string(),
                    worst("overshoot_joint"),
                    share(over, g.len()),
                    worst("growth_joint"),
                    share(violating, g.len()),
                    worst("peak_command"),
                    or_dash(Stat::Median.of(&mut mae)),
                    worst("mae_joint"),
                    or_dash(self.stat(&g, "time_within_joint", Stat::Median)),
                    share(
                        count(&|r| {
                            self.metric(r, "time_within_joint").is_nan()
                                && self.metric(r, "mae_joint").is_finite()
                        }),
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

    /// OACA against each other controller on the runs that differ in the controller
    /// alone.
    fn pairs(&self, d: &mut Document) {
        let Some(by) = self.by.as_deref() else {
            return;
        };
        let metrics = [
            ("overshoot_joint", "overshoot"),
            ("growth_joint", "growth"),
            ("mae_joint", "MAE"),
            ("peak_command", "peak command"),
            ("violations", "violations"),
        ];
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
                let pairs: Vec<(usize, usize)> = sets
                    .values()
                    .filter_map(|set| {
                        let find = |k: &str| set.iter().copied().find(|&r| self.key(r, by) == k);
                        Some((find("oaca")?, find(other)?))
                    })
                    .collect();
                if pairs.is_empty() {
                    continue;
                }
                for (metric, label) in metrics {
                    let (mut wins, mut losses, mut n, mut ratios) = (0, 0, 0, Vec::new());
                    let mut worst_loss: Option<(f64, usize, usize)> = None;
                    for &(o, p) in &pairs {
                        let (a, b) = (self.metric(o, metric), self.metric(p, metric));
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

    fn worst_cases(&self, d: &mut Document) {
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
            let mut rows = Vec::new();
            for (part, part_rows) in self.parts() {
                for (group, g) in self.groups(&part_rows, self.by.as_deref()) {
                    if let Some((v, r)) = self.worst(&g, metric) {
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

    /// The figures chosen from the axes: each numeric key against overshoot and MAE, a
    /// heatmap over the first two, and the distributions of both.
    fn default_figures(&self) -> Vec<FigureSpec> {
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
        let mut values: Vec<f64> = rows
            .iter()
            .filter_map(|&r| self.cell(r, key)?.parse().ok())
            .collect();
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
                Level::Value(v) => self.cell(r, key).and_then(|s| s.parse().ok()) == Some(*v),
                Level::Bin(a, b, last) => self
                    .cell(r, key)
                    .and_then(|s| s.parse::<f64>().ok())
                    .is_some_and(|x| x >= *a && (x < *b || (*last && x <= *b))),
            })
            .collect()
    }

    fn stat(&self, rows: &[usize], metric: &str, stat: Stat) -> f64 {
        let mut v: Vec<f64> = rows
            .iter()
            .map(|&r| self.metric(r, metric))
            .filter(|x| x.is_finite())
            .collect();
        stat.of(&mut v)
    }

    /// The figures of a spec with their captions: one (a heatmap: one per part), or none
    /// if no part sweeps its keys.
    fn figure(&self, spec: &FigureSpec) -> Vec<(Figure, String)> {
        let by = spec.by().or(self.by.as_deref());
        let metric = spec.metric();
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
                                let y = self.stat(&self.level_rows(&g, x, l), metric, *stat);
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
                            .map(|&r| self.metric(r, metric))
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
                        let mut values = Vec::with_capacity(xs.len() * ys.len());
                        for ly in &ys {
                            let in_y = self.level_rows(&g, y, ly);
                            for lx in &xs {
                                values.push(self.stat(
                                    &self.level_rows(&in_y, x, lx),
                                    metric,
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
                                values,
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

    /// The rows that set `key`.
    fn with_key(&self, rows: &[usize], key: &str) -> Rows {
        rows.iter()
            .copied()
            .filter(|&r| !self.key(r, key).is_empty())
            .collect()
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

/// A number, or a dash for none.
fn or_dash(v: f64) -> String {
    match v.is_finite() {
        true => f(v),
        false => "–".into(),
    }
}

fn group_name(group: &str) -> String {
    match group.is_empty() {
        true => "all runs".into(),
        false => group.into(),
    }
}

/// `k of n (p%)`.
fn share(k: usize, n: usize) -> String {
    match n {
        0 => "–".into(),
        n => format!("{k} ({:.1}%)", 100.0 * k as f64 / n as f64),
    }
}
