//! `[[figure]]`: the figures a sweep file asks `oaca sweep report` for. They are checked
//! with the sweep, before anything runs.

use crate::plan::KeyShape;
use crate::table::is_metric;
use oaca_lab::error::ConfigError;
use serde::Deserialize;

/// One figure of the report. `metric` is a result column (`overshoot_joint_2`,
/// `command_over_limit`) or a per-axis metric's name (`overshoot_joint`): the worst of
/// the run's axes. A sweep with parts draws each figure once per part.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum FigureSpec {
    /// The metric over two swept keys, one panel per value of `by`; each cell is `stat`
    /// of the runs it holds.
    Heatmap {
        x: String,
        y: String,
        metric: String,
        #[serde(default)]
        stat: Stat,
        by: Option<String>,
        /// A logarithmic colour scale.
        #[serde(default)]
        log: bool,
        title: Option<String>,
    },
    /// `stat` of the metric against one swept key (a number), one line per value of `by`.
    Lines {
        x: String,
        metric: String,
        #[serde(default)]
        stat: Stat,
        by: Option<String>,
        #[serde(default)]
        log_y: bool,
        title: Option<String>,
    },
    /// The share of runs at or below each value of the metric (the empirical CDF), one
    /// curve per value of `by`.
    Distribution {
        metric: String,
        by: Option<String>,
        #[serde(default)]
        log_x: bool,
        title: Option<String>,
    },
}

/// How a cell or a point sums up its runs.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Stat {
    /// The worst case: safety metrics are about the worst run.
    #[default]
    Max,
    Mean,
    Median,
    Min,
}

impl Stat {
    pub fn name(self) -> &'static str {
        match self {
            Self::Max => "max",
            Self::Mean => "mean",
            Self::Median => "median",
            Self::Min => "min",
        }
    }

    /// Of finite values; NaN if there are none.
    pub fn of(self, values: &mut [f64]) -> f64 {
        if values.is_empty() {
            return f64::NAN;
        }
        match self {
            Self::Max => values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            Self::Min => values.iter().copied().fold(f64::INFINITY, f64::min),
            Self::Mean => values.iter().sum::<f64>() / values.len() as f64,
            Self::Median => {
                values.sort_by(f64::total_cmp);
                let n = values.len();
                match n % 2 {
                    1 => values[n / 2],
                    _ => 0.5 * (values[n / 2 - 1] + values[n / 2]),
                }
            }
        }
    }
}

/// The key `by` defaults to: the controller, when it is swept.
pub const DEFAULT_BY: &str = "controller.kind";

impl FigureSpec {
    /// The swept keys it names, with their fields.
    fn keys(&self) -> Vec<(&'static str, &str)> {
        let mut keys = Vec::new();
        let by = match self {
            Self::Heatmap { x, y, by, .. } => {
                keys.push(("x", x.as_str()));
                keys.push(("y", y.as_str()));
                by
            }
            Self::Lines { x, by, .. } => {
                keys.push(("x", x.as_str()));
                by
            }
            Self::Distribution { by, .. } => by,
        };
        keys.extend(by.as_deref().map(|b| ("by", b)));
        keys
    }

    pub fn metric(&self) -> &str {
        match self {
            Self::Heatmap { metric, .. }
            | Self::Lines { metric, .. }
            | Self::Distribution { metric, .. } => metric,
        }
    }

    pub fn by(&self) -> Option<&str> {
        match self {
            Self::Heatmap { by, .. } | Self::Lines { by, .. } | Self::Distribution { by, .. } => {
                by.as_deref()
            }
        }
    }

    pub fn title(&self) -> Option<&str> {
        match self {
            Self::Heatmap { title, .. }
            | Self::Lines { title, .. }
            | Self::Distribution { title, .. } => title.as_deref(),
        }
    }

    /// Checks that it names swept keys and a metric; `field` is where it is written.
    pub fn check(
        &self,
        field: &str,
        keys: &[String],
        shapes: &[KeyShape],
    ) -> Result<(), ConfigError> {
        for (name, key) in self.keys() {
            if !keys.iter().any(|k| k == key) {
                return Err(ConfigError::new(
                    format!("{field}.{name}"),
                    format!("`{key}` is not a swept key (swept: {})", keys.join(", ")),
                ));
            }
        }
        if let Self::Lines { x, .. } = self {
            let at = keys.iter().position(|k| k == x).expect("checked");
            if !matches!(shapes[at], KeyShape::Int | KeyShape::Float) {
                return Err(ConfigError::new(
                    format!("{field}.x"),
                    format!("`{x}` does not hold numbers: lines need a numeric key (a heatmap takes any)"),
                ));
            }
        }
        if let Self::Heatmap { x, y, .. } = self {
            if x == y {
                return Err(ConfigError::new(
                    format!("{field}.y"),
                    "needs a key other than x",
                ));
            }
        }
        if !is_metric(self.metric()) {
            return Err(ConfigError::new(
                format!("{field}.metric"),
                format!(
                    "`{}` is not a metric: give a column of results.csv or a per-axis metric such as overshoot_joint",
                    self.metric()
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_runs() {
        assert_eq!(Stat::Max.of(&mut [1.0, 3.0, 2.0]), 3.0);
        assert_eq!(Stat::Min.of(&mut [1.0, 3.0, 2.0]), 1.0);
        assert_eq!(Stat::Mean.of(&mut [1.0, 3.0, 2.0]), 2.0);
        assert_eq!(Stat::Median.of(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(Stat::Median.of(&mut [4.0, 1.0, 3.0]), 3.0);
        assert!(Stat::Max.of(&mut []).is_nan());
    }

    #[test]
    fn a_figure_names_swept_keys_and_a_metric() {
        let keys = vec![
            "controller.alpha".to_string(),
            "plant.payload".to_string(),
            "controller.kind".to_string(),
        ];
        let shapes = [KeyShape::Float, KeyShape::Float, KeyShape::Text];
        let fig = |text: &str| -> FigureSpec { toml::from_str(text).unwrap() };
        let ok = fig("kind = \"heatmap\"\nx = \"controller.alpha\"\ny = \"plant.payload\"\nmetric = \"overshoot_joint\"\n");
        ok.check("figure[0]", &keys, &shapes).unwrap();
        for (text, field) in [
            ("kind = \"heatmap\"\nx = \"controller.alpha\"\ny = \"plant.mass_scale\"\nmetric = \"mae_joint\"\n", "figure[0].y"),
            ("kind = \"heatmap\"\nx = \"controller.alpha\"\ny = \"controller.alpha\"\nmetric = \"mae_joint\"\n", "figure[0].y"),
            ("kind = \"lines\"\nx = \"plant.payload\"\nmetric = \"overshot\"\n", "figure[0].metric"),
            ("kind = \"distribution\"\nmetric = \"growth_joint\"\nby = \"plant.mass_scale\"\n", "figure[0].by"),
            ("kind = \"lines\"\nx = \"controller.kind\"\nmetric = \"mae_joint\"\n", "figure[0].x"),
        ] {
            assert_eq!(fig(text).check("figure[0]", &keys, &shapes).unwrap_err().path, field, "{text}");
        }
        for metric in [
            "overshoot_joint_3",
            "command_over_limit",
            "violations",
            "law_share_cea",
            "time_within_joint",
        ] {
            assert!(is_metric(metric), "{metric}");
        }
        for metric in [
            "run",
            "stopped",
            "overshoot_joint_0",
            "overshoot_joint_x",
            "controller.alpha",
        ] {
            assert!(!is_metric(metric), "{metric}");
        }
    }
}
