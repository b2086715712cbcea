//! The figure model: a [`Figure`] is a grid of [`Subplot`]s, [`Panel`]s of [`Series`]
//! and [`Heatmap`]s, with the checks that make a figure drawable.

use super::PlotError;

/// Smallest accepted panel size in pixels (width, height).
pub const MIN_PANEL_SIZE: (u32, u32) = (120, 90);
/// Largest accepted figure side in pixels.
pub const MAX_FIGURE_SIDE: u64 = 16_384;
/// Largest accepted figure area in pixels.
pub const MAX_FIGURE_PIXELS: u64 = 40_000_000;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// Solid line.
    #[default]
    Line,
    /// Dashed line. A series named "reference"/"desired" (a reference) is drawn black,
    /// on top of the others.
    Dashed,
    /// Markers only.
    Markers,
    /// Solid line with sparse markers.
    LineMarkers,
}

/// One data series of a panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Series {
    /// Legend entry (may be empty).
    pub name: String,
    /// `(x, y)` points, drawn in order.
    pub points: Vec<(f64, f64)>,
    /// How the series is drawn.
    pub style: Style,
}

impl Series {
    /// A series with an explicit style.
    pub fn new(name: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            name: name.into(),
            points,
            style,
        }
    }

    /// A solid line.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Line)
    }

    /// Markers only.
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Markers)
    }

    /// A line with markers.
    pub fn line_markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::LineMarkers)
    }

    /// A reference, drawn black and on top: a dashed series named "reference…" or
    /// "desired…".
    pub(super) fn is_reference(&self) -> bool {
        if self.style != Style::Dashed {
            return false;
        }
        let name = self.name.trim().to_lowercase();
        name.starts_with("reference") || name.starts_with("desired")
    }
}

/// One set of axes in a figure.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel caption (may be empty).
    pub title: String,
    /// X axis description (may be empty).
    pub x_label: String,
    /// Y axis description (may be empty).
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Equal aspect: a data unit spans as many pixels on both axes (a path in a plane
    /// keeps its shape); one axis's range is widened to fit. Linear axes only.
    pub equal_aspect: bool,
    /// The series, drawn in order (later on top), references last; the legend lists them
    /// in this order.
    pub series: Vec<Series>,
}

impl Panel {
    /// A linear panel without series.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }

    /// Adds a series (builder style).
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Sets the axis scales (builder style).
    pub fn with_log(mut self, log_x: bool, log_y: bool) -> Self {
        self.log_x = log_x;
        self.log_y = log_y;
        self
    }

    /// Gives the panel an equal aspect (builder style).
    pub fn with_equal_aspect(mut self) -> Self {
        self.equal_aspect = true;
        self
    }

    /// Adds a series.
    pub fn push(&mut self, series: Series) {
        self.series.push(series);
    }
}

/// A heatmap: a grid of cells coloured by their values, with categorical axes and a
/// colour bar. Cells are annotated with their values when they are large enough.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Heatmap {
    /// Panel caption (may be empty).
    pub title: String,
    /// X axis description (may be empty).
    pub x_label: String,
    /// Y axis description (may be empty).
    pub y_label: String,
    /// Column labels, left to right; at least one.
    pub x_ticks: Vec<String>,
    /// Row labels, bottom to top (row 0 is drawn at the bottom); at least one.
    pub y_ticks: Vec<String>,
    /// Cell values, row-major: `values[row * x_ticks.len() + col]`. NaN marks a missing
    /// cell.
    pub values: Vec<f64>,
    /// Logarithmic colour scale.
    pub log: bool,
    /// The values of the colour scale's ends (positive on a log scale), e.g. to give
    /// several heatmaps one scale (with [`Self::data_range`]). `None`: the smallest and
    /// largest finite values (positive ones on a log scale).
    pub range: Option<(f64, f64)>,
}

impl Heatmap {
    /// A heatmap with a linear colour scale over its own values.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
        x_ticks: impl IntoIterator<Item = impl Into<String>>,
        y_ticks: impl IntoIterator<Item = impl Into<String>>,
        values: Vec<f64>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            x_ticks: x_ticks.into_iter().map(Into::into).collect(),
            y_ticks: y_ticks.into_iter().map(Into::into).collect(),
            values,
            ..Self::default()
        }
    }

    /// Sets the colour scale (builder style).
    pub fn with_log(mut self, log: bool) -> Self {
        self.log = log;
        self
    }

    /// Sets the range of the colour scale (builder style).
    pub fn with_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    /// Number of (rows, columns).
    pub fn shape(&self) -> (usize, usize) {
        (self.y_ticks.len(), self.x_ticks.len())
    }

    /// The smallest and largest finite values (positive ones on a log scale), if any.
    pub fn data_range(&self) -> Option<(f64, f64)> {
        self.values
            .iter()
            .copied()
            .filter(|v| v.is_finite() && (!self.log || *v > 0.0))
            .fold(None, |r, v| match r {
                None => Some((v, v)),
                Some((lo, hi)) => Some((v.min(lo), v.max(hi))),
            })
    }

    /// The range of the colour scale before widening: [`Self::range`] or the data's.
    pub(super) fn scale_range(&self) -> Option<(f64, f64)> {
        self.range.or_else(|| self.data_range())
    }

    pub(super) fn validate(&self) -> Result<(), PlotError> {
        let invalid = |what: String| {
            Err(PlotError::InvalidFigure(format!(
                "heatmap {:?}: {what}",
                self.title
            )))
        };
        let (rows, cols) = self.shape();
        if rows == 0 || cols == 0 {
            return invalid(format!(
                "{rows} rows and {cols} columns, at least one of each is needed"
            ));
        }
        if rows.checked_mul(cols) != Some(self.values.len()) {
            return invalid(format!(
                "{} values for {rows} rows and {cols} columns",
                self.values.len()
            ));
        }
        if let Some((lo, hi)) = self.range {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return invalid(format!("range {lo}..{hi} is not a finite interval"));
            }
            if self.log && lo <= 0.0 {
                return invalid(format!("range {lo}..{hi} of a log scale is not positive"));
            }
        }
        Ok(())
    }
}

/// One cell of a figure's grid.
#[derive(Debug, Clone, PartialEq)]
pub enum Subplot {
    /// Lines and markers on axes.
    Lines(Panel),
    /// A heatmap.
    Heatmap(Heatmap),
}

impl From<Panel> for Subplot {
    fn from(panel: Panel) -> Self {
        Self::Lines(panel)
    }
}

impl From<Heatmap> for Subplot {
    fn from(map: Heatmap) -> Self {
        Self::Heatmap(map)
    }
}

/// A grid of panels with an overall title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (may be empty: no title band).
    pub title: String,
    /// Panels in row-major order.
    pub panels: Vec<Subplot>,
    /// Panels per row; 0 picks `ceil(sqrt(panels))`.
    pub columns: usize,
    /// Size of one panel in pixels (width, height).
    pub panel_size: (u32, u32),
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            panels: Vec::new(),
            columns: 2,
            panel_size: (560, 360),
        }
    }
}

impl Figure {
    /// An empty figure with 2 columns of 560x360 px panels.
    pub fn new(title: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            ..Self::default()
        }
    }

    /// Adds a panel or heatmap (builder style).
    pub fn with_panel(mut self, panel: impl Into<Subplot>) -> Self {
        self.panels.push(panel.into());
        self
    }

    /// Sets the number of columns (builder style).
    pub fn with_columns(mut self, columns: usize) -> Self {
        self.columns = columns;
        self
    }

    /// Sets the panel size in pixels (builder style).
    pub fn with_panel_size(mut self, width: u32, height: u32) -> Self {
        self.panel_size = (width, height);
        self
    }

    /// Adds a panel or heatmap.
    pub fn push(&mut self, panel: impl Into<Subplot>) {
        self.panels.push(panel.into());
    }

    /// Number of (columns, rows) of the grid; there is always at least one row.
    pub fn grid(&self) -> (usize, usize) {
        let n = self.panels.len();
        let columns = if self.columns == 0 {
            let mut c = 1;
            while c * c < n {
                c += 1;
            }
            c
        } else {
            self.columns.min(n.max(1))
        };
        let rows = n.div_ceil(columns).max(1);
        (columns, rows)
    }

    /// Size of the whole figure in pixels, after validation.
    pub fn size(&self) -> Result<(u32, u32), PlotError> {
        let (pw, ph) = self.panel_size;
        if pw < MIN_PANEL_SIZE.0 || ph < MIN_PANEL_SIZE.1 {
            return Err(PlotError::InvalidFigure(format!(
                "panel size {pw}x{ph} is smaller than the minimum {}x{}",
                MIN_PANEL_SIZE.0, MIN_PANEL_SIZE.1
            )));
        }
        let (columns, rows) = self.grid();
        let w = columns as u64 * u64::from(pw);
        let h = title_height(&self.title) as u64 + rows as u64 * u64::from(ph);
        if w > MAX_FIGURE_SIDE || h > MAX_FIGURE_SIDE || w * h > MAX_FIGURE_PIXELS {
            return Err(PlotError::InvalidFigure(format!(
                "figure size {w}x{h} exceeds the limits ({MAX_FIGURE_SIDE} px per side, \
                 {MAX_FIGURE_PIXELS} px in total)"
            )));
        }
        // Both fit in u32: bounded by MAX_FIGURE_SIDE.
        Ok((w as u32, h as u32))
    }
}

/// Height of the figure's title band in pixels (none for an empty title).
pub(super) fn title_height(title: &str) -> u32 {
    if title.trim().is_empty() {
        0
    } else {
        40
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{render, render_svg_string};

    #[test]
    fn malformed_heatmaps_are_errors() {
        let ok = Heatmap::new("m", "", "", ["a", "b"], ["r"], vec![1.0, 2.0]);
        render_svg_string(&Figure::new("").with_panel(ok.clone())).unwrap();
        let bad = [
            Heatmap {
                values: vec![1.0, 2.0, 3.0],
                ..ok.clone()
            },
            Heatmap {
                values: vec![],
                ..ok.clone()
            },
            Heatmap {
                x_ticks: vec![],
                values: vec![],
                ..ok.clone()
            },
            Heatmap {
                y_ticks: vec![],
                values: vec![],
                ..ok.clone()
            },
            ok.clone().with_range(2.0, 1.0),
            ok.clone().with_range(f64::NAN, 1.0),
            ok.clone().with_range(0.0, f64::INFINITY),
            ok.clone().with_log(true).with_range(0.0, 1.0),
        ];
        let dir = tempfile::tempdir().unwrap();
        for map in bad {
            let fig = Figure::new("")
                .with_panel(Panel::new("", "", ""))
                .with_panel(map.clone());
            let err = render_svg_string(&fig).unwrap_err();
            assert!(matches!(err, PlotError::InvalidFigure(_)), "{map:?}: {err}");
            assert!(err.to_string().contains("heatmap \"m\""), "{err}");
            assert!(render(&fig, &dir.path().join("bad")).is_err());
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
