//! Static figures (PNG + SVG) for experiment reports.
//!
//! A [`Figure`] is a grid of [`Subplot`]s: [`Panel`]s, each with its own axes, title,
//! axis labels and legend, holding any number of [`Series`], and [`Heatmap`]s, a grid
//! of coloured cells with categorical axes and a colour bar. [`render`] writes
//! `<stem>.png` and `<stem>.svg` atomically; [`render_svg_string`] returns the
//! SVG text for inlining into HTML.
//!
//! Text is rendered with the embedded DejaVu Sans font (no system fonts are
//! needed). Rendering never panics: invalid figures and drawing failures are
//! reported as [`PlotError`]. Output is deterministic: the same figure always
//! produces the same SVG bytes.
//!
//! Data handling:
//! - non-finite points (NaN, ±inf) are skipped;
//! - on a logarithmic axis, points with a non-positive coordinate on that
//!   axis are skipped; if no point is left the axis falls back to linear;
//! - a log axis shows the top 250 decades of its data at most, a linear one
//!   values up to ±f64::MAX / 2: points beyond are skipped;
//! - axis ranges come from the data with a small margin; degenerate ranges
//!   (constant values, a single point, no data) are widened;
//! - series longer than [`DOWNSAMPLE_THRESHOLD`] points are reduced to at most
//!   [`DOWNSAMPLE_TARGET`] points by min/max decimation (see [`downsample`]),
//!   so peaks survive and SVGs stay small;
//! - heatmap cells with a non-finite value are drawn light grey, without a number; on a
//!   logarithmic colour scale, values at or below zero get the lowest colour (the colour
//!   bar says so), and values outside a given range the colour of its nearest end.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::ImageEncoder as _;
use oaca_lab::output::write_atomic;
use plotters::chart::SeriesAnno;
use plotters::coord::combinators::{BindKeyPoints, IntoLogRange, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{
    BoldPoints, DefaultFormatting, KeyPointHint, LightPoints, Ranged, ValueFormatter,
};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_backend::{BackendCoord, DrawingErrorKind};

/// Series longer than this are downsampled before drawing.
pub const DOWNSAMPLE_THRESHOLD: usize = 4000;
/// Maximum number of points drawn for a downsampled series.
pub const DOWNSAMPLE_TARGET: usize = 2000;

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

    /// A dashed line.
    pub fn dashed(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Dashed)
    }

    /// Markers only.
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::Markers)
    }

    /// A line with markers.
    pub fn line_markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self::new(name, points, Style::LineMarkers)
    }

    /// A black dashed series named "reference", drawn on top of the others.
    pub fn reference(points: Vec<(f64, f64)>) -> Self {
        Self::new("reference", points, Style::Dashed)
    }

    /// Builds the points from a sample slice `ys` at times `t0 + i * dt`.
    pub fn from_samples(
        name: impl Into<String>,
        t0: f64,
        dt: f64,
        ys: &[f64],
        style: Style,
    ) -> Self {
        let points = ys
            .iter()
            .enumerate()
            .map(|(i, &y)| (t0 + i as f64 * dt, y))
            .collect();
        Self::new(name, points, style)
    }

    /// Builds the points by zipping `xs` and `ys` (truncated to the shorter).
    pub fn from_xy(name: impl Into<String>, xs: &[f64], ys: &[f64], style: Style) -> Self {
        let points = xs.iter().copied().zip(ys.iter().copied()).collect();
        Self::new(name, points, style)
    }

    fn is_reference(&self) -> bool {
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
    /// several heatmaps one scale (see [`Figure::share_heatmap_range`]). `None`: the
    /// smallest and largest finite values (positive ones on a log scale).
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
    fn scale_range(&self) -> Option<(f64, f64)> {
        self.range.or_else(|| self.data_range())
    }

    fn validate(&self) -> Result<(), PlotError> {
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

    /// Gives the heatmaps one colour scale: sets each one's [`Heatmap::range`] to the
    /// union of their ranges (given or from their data), the log scales' apart from the
    /// linear ones'. Call it after the last heatmap is added.
    pub fn share_heatmap_range(&mut self) {
        for log in [false, true] {
            let maps = || {
                self.panels.iter().filter_map(|p| match p {
                    Subplot::Heatmap(m) if m.log == log => Some(m),
                    _ => None,
                })
            };
            let union = maps()
                .filter_map(Heatmap::scale_range)
                .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)));
            for p in &mut self.panels {
                if let Subplot::Heatmap(m) = p {
                    if m.log == log && union.is_some() {
                        m.range = union;
                    }
                }
            }
        }
    }

    /// [`Self::share_heatmap_range`] (builder style).
    pub fn with_shared_heatmap_range(mut self) -> Self {
        self.share_heatmap_range();
        self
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

/// Errors from rendering a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The figure cannot be drawn (bad size, ...).
    #[error("invalid figure: {0}")]
    InvalidFigure(String),
    /// The embedded font could not be registered with plotters.
    #[error("failed to register the embedded DejaVu font")]
    Font,
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// Reading or writing a file failed.
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
}

/// Writes `<stem>.png` and `<stem>.svg`, each atomically (with
/// [`write_atomic`]), returns the two paths.
///
/// The extensions are appended to `stem` (`out/fig.v2` gives `out/fig.v2.png`).
/// Missing parent directories are created.
pub fn render(fig: &Figure, stem: &Path) -> Result<[PathBuf; 2], PlotError> {
    let prepared = prepare(fig)?;
    let file_name = stem.file_name().filter(|n| !n.is_empty()).ok_or_else(|| {
        PlotError::InvalidFigure(format!("output stem {} has no file name", stem.display()))
    })?;
    let dir = match stem.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let with_ext = |ext: &str| {
        let mut name = file_name.to_os_string();
        name.push(ext);
        dir.join(name)
    };
    let write = |path: PathBuf, bytes: &[u8]| {
        write_atomic(&path, bytes).map_err(|source| PlotError::Io {
            path: path.clone(),
            source,
        })?;
        Ok::<_, PlotError>(path)
    };
    // SVG first: it is cheap and validates the drawing.
    let svg = write(with_ext(".svg"), draw_svg(&prepared)?.as_bytes())?;
    let png = write(with_ext(".png"), &draw_png(&prepared)?)?;
    Ok([png, svg])
}

/// The SVG text only (for inlining in HTML), same drawing as [`render`].
pub fn render_svg_string(fig: &Figure) -> Result<String, PlotError> {
    draw_svg(&prepare(fig)?)
}

/// Min/max decimation: returns at most `max(max_points, 4)` points: the first
/// and the last ones and, for each of `(max_points - 2) / 2` buckets of
/// consecutive points, the points with the smallest and largest `y`, in their
/// original order (so peaks survive). Shorter series are returned unchanged.
pub fn downsample(points: &[(f64, f64)], max_points: usize) -> Vec<(f64, f64)> {
    let n = points.len();
    if n <= max_points.max(4) {
        return points.to_vec();
    }
    let buckets = ((max_points.max(4) - 2) / 2).max(1);
    let mut out = Vec::with_capacity(2 * buckets + 2);
    out.push(points[0]);
    let inner = &points[1..n - 1];
    let m = inner.len();
    for b in 0..buckets {
        let start = b * m / buckets;
        let end = ((b + 1) * m / buckets).min(m);
        if start >= end {
            continue;
        }
        let chunk = &inner[start..end];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        let (a, b) = (imin.min(imax), imin.max(imax));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out.push(points[n - 1]);
    out
}

// ---------------------------------------------------------------------------
// Fonts, files.

const FONT_FAMILY: &str = "sans-serif";

fn ensure_fonts() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let regular =
            plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let bold =
            plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold());
        regular.is_ok() && bold.is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

// ---------------------------------------------------------------------------
// Data preparation (shared by both backends).

/// Okabe-Ito palette (colour-blind friendly), black excluded: it is reserved
/// for references. Yellow is darkened for contrast on white.
const PALETTE: [RGBColor; 7] = [
    RGBColor(0, 114, 178),   // blue
    RGBColor(213, 94, 0),    // vermillion
    RGBColor(0, 158, 115),   // bluish green
    RGBColor(204, 121, 167), // reddish purple
    RGBColor(86, 180, 233),  // sky blue
    RGBColor(230, 159, 0),   // orange
    RGBColor(181, 165, 0),   // dark yellow
];

const TITLE_FONT_SIZE: f64 = 22.0;
const CAPTION_FONT_SIZE: f64 = 17.0;
const TICK_FONT_SIZE: f64 = 14.0;
const DESC_FONT_SIZE: f64 = 15.0;
const LEGEND_FONT_SIZE: f64 = 14.0;
const LINE_WIDTH: u32 = 2;
const MARKER_RADIUS: i32 = 3;
/// Target number of markers drawn on a `LineMarkers` series.
const LINE_MARKERS: usize = 40;

fn title_height(title: &str) -> u32 {
    if title.trim().is_empty() {
        0
    } else {
        40
    }
}

struct PreparedFigure<'a> {
    fig: &'a Figure,
    size: (u32, u32),
    grid: (usize, usize),
    panels: Vec<PreparedSubplot<'a>>,
}

enum PreparedSubplot<'a> {
    Lines(PreparedPanel<'a>),
    Heatmap(PreparedHeatmap<'a>),
}

struct PreparedHeatmap<'a> {
    map: &'a Heatmap,
    /// The colour scale: its ends, its ticks on the colour bar.
    scale: Axis,
    /// A log scale with values at or below zero, drawn in the lowest colour.
    floor: bool,
    /// Some cells have no (finite) value.
    missing: bool,
}

struct PreparedPanel<'a> {
    panel: &'a Panel,
    x: Axis,
    y: Axis,
    series: Vec<PreparedSeries<'a>>,
    has_data: bool,
    legend: Option<SeriesLabelPosition>,
}

struct PreparedSeries<'a> {
    series: &'a Series,
    /// Drawn black, after the other series.
    reference: bool,
    label: Option<String>,
    color: RGBColor,
    points: Vec<(f64, f64)>,
}

fn prepare(fig: &Figure) -> Result<PreparedFigure<'_>, PlotError> {
    ensure_fonts()?;
    let size = fig.size()?;
    let grid = fig.grid();
    let (pw, ph) = fig.panel_size;
    let n_x = (pw as usize / 90).clamp(2, 8);
    let n_y = (ph as usize / 55).clamp(2, 8);
    let n_bar = (ph as usize / 70).clamp(2, 6);
    let panels = fig
        .panels
        .iter()
        .map(|p| match p {
            Subplot::Lines(p) => Ok(PreparedSubplot::Lines(prepare_panel(p, n_x, n_y))),
            Subplot::Heatmap(m) => prepare_heatmap(m, n_bar).map(PreparedSubplot::Heatmap),
        })
        .collect::<Result<_, _>>()?;
    Ok(PreparedFigure {
        fig,
        size,
        grid,
        panels,
    })
}

/// Whether `v` can be shown on an axis whose values start at `floor`: linear axes stop at
/// ±f64::MAX / 2 (plotters' tick search never ends on an infinite span), log axes at
/// `floor` (plotters' log coordinate needs a finite ratio of its ends).
fn usable(v: f64, log: bool, floor: f64) -> bool {
    if log {
        v > 0.0 && v >= floor && v.is_finite()
    } else {
        v.abs() <= f64::MAX / 2.0
    }
}

/// Log axes show at most this many decades, the top ones: with the margins, the ratio of
/// the axis's ends stays a finite f64.
const LOG_DECADES: i32 = 250;

fn prepare_panel(panel: &Panel, n_x: usize, n_y: usize) -> PreparedPanel<'_> {
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let any = |pred: &dyn Fn(&(f64, f64)) -> bool| {
        panel
            .series
            .iter()
            .any(|s| s.points.iter().any(|p| finite(p) && pred(p)))
    };
    // Fall back to linear when a log axis has nothing positive to show.
    let log_x = panel.log_x && any(&|p| p.0 > 0.0);
    let log_y = panel.log_y && any(&|p| p.1 > 0.0);
    let floor = |log: bool, f: fn(&(f64, f64)) -> f64| {
        let points = panel.series.iter().flat_map(|s| &s.points);
        let top = points.filter(|p| finite(p)).map(f).fold(0.0, f64::max);
        if log {
            top * 10f64.powi(-LOG_DECADES)
        } else {
            0.0
        }
    };
    let (floor_x, floor_y) = (floor(log_x, |p| p.0), floor(log_y, |p| p.1));

    let mut bounds = Bounds::default();
    let mut series = Vec::with_capacity(panel.series.len());
    let show_legend = panel.series.len() > 1
        || panel
            .series
            .first()
            .is_some_and(|s| !s.name.trim().is_empty());
    let mut colour_index = 0;
    for (i, s) in panel.series.iter().enumerate() {
        let kept: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|&(x, y)| usable(x, log_x, floor_x) && usable(y, log_y, floor_y))
            .collect();
        for &(x, y) in &kept {
            bounds.add(x, y);
        }
        let points = if kept.len() > DOWNSAMPLE_THRESHOLD {
            downsample(&kept, DOWNSAMPLE_TARGET)
        } else {
            kept
        };
        let reference = s.is_reference();
        let color = if reference {
            BLACK
        } else {
            let c = PALETTE[colour_index % PALETTE.len()];
            colour_index += 1;
            c
        };
        let label = show_legend.then(|| {
            let name = s.name.trim();
            if name.is_empty() {
                format!("series {}", i + 1)
            } else {
                name.to_string()
            }
        });
        series.push(PreparedSeries {
            series: s,
            reference,
            label,
            color,
            points,
        });
    }

    let has_data = bounds.count > 0;
    let x = Axis::from_data(bounds.x(), log_x, 0.02, n_x);
    let y = Axis::from_data(bounds.y(), log_y, 0.05, n_y);
    let legend = show_legend.then(|| legend_position(&series, &x, &y));
    PreparedPanel {
        panel,
        x,
        y,
        series,
        has_data,
        legend,
    }
}

fn prepare_heatmap(map: &Heatmap, n: usize) -> Result<PreparedHeatmap<'_>, PlotError> {
    map.validate()?;
    // As on log axes, at most the top LOG_DECADES decades (plotters' log coordinate,
    // which places the colour bar's ticks, needs a finite ratio of the ends).
    let range = map.scale_range().map(|(lo, hi)| {
        if map.log {
            (lo.max(hi * 10f64.powi(-LOG_DECADES)), hi)
        } else {
            (lo, hi)
        }
    });
    Ok(PreparedHeatmap {
        map,
        scale: Axis::from_data(range, map.log, 0.0, n),
        floor: map.log && map.values.iter().any(|v| v.is_finite() && *v <= 0.0),
        missing: map.values.iter().any(|v| !v.is_finite()),
    })
}

impl PreparedHeatmap<'_> {
    /// The colour of a cell's value; `None` for a missing (non-finite) one.
    fn color(&self, v: f64) -> Option<RGBColor> {
        if !v.is_finite() {
            None
        } else if self.scale.log && v <= 0.0 {
            Some(colormap(0.0))
        } else {
            Some(colormap(self.scale.unit(v)))
        }
    }
}

/// Viridis (matplotlib's perceptually uniform colour map), 9 stops from dark purple to
/// yellow, its lightness increasing throughout.
const VIRIDIS: [RGBColor; 9] = [
    RGBColor(0x44, 0x01, 0x54),
    RGBColor(0x47, 0x2D, 0x7B),
    RGBColor(0x3B, 0x52, 0x8B),
    RGBColor(0x2C, 0x72, 0x8E),
    RGBColor(0x21, 0x90, 0x8C),
    RGBColor(0x27, 0xAD, 0x81),
    RGBColor(0x5D, 0xC8, 0x63),
    RGBColor(0xAA, 0xDC, 0x32),
    RGBColor(0xFD, 0xE7, 0x25),
];

/// Heatmap cells without a value.
const MISSING: RGBColor = RGBColor(221, 221, 221);

/// The colour at `t` in `[0, 1]` (clamped; NaN gives the middle) of [`VIRIDIS`],
/// interpolated between its stops.
fn colormap(t: f64) -> RGBColor {
    let t = if t.is_nan() { 0.5 } else { t.clamp(0.0, 1.0) };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let i = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Relative luminance (WCAG 2) of an sRGB colour, in `[0, 1]`.
fn luminance(c: RGBColor) -> f64 {
    let linear = |u: u8| {
        let s = f64::from(u) / 255.0;
        if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * linear(c.0) + 0.7152 * linear(c.1) + 0.0722 * linear(c.2)
}

/// Black or white, whichever contrasts more with `background`.
fn text_color(background: RGBColor) -> RGBColor {
    let l = luminance(background);
    if (l + 0.05) / 0.05 >= 1.05 / (l + 0.05) {
        BLACK
    } else {
        WHITE
    }
}

/// A cell's value in at most about 3 significant digits: `0`, `0.45`, `12.3`, `1234`,
/// `1.2e-3`, `5e6`.
fn short_number(v: f64) -> String {
    let trim = |s: &str| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s.to_string()
        }
    };
    let a = v.abs();
    if !v.is_finite() {
        String::new()
    } else if a == 0.0 {
        "0".into()
    } else if (1e-2..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        trim(&format!("{v:.decimals$}"))
    } else {
        let s = format!("{v:.1e}");
        match s.split_once('e') {
            Some((m, e)) => format!("{}e{e}", trim(m)),
            None => s,
        }
    }
}

#[derive(Default)]
struct Bounds {
    count: usize,
    x: (f64, f64),
    y: (f64, f64),
}

impl Bounds {
    fn add(&mut self, x: f64, y: f64) {
        if self.count == 0 {
            self.x = (x, x);
            self.y = (y, y);
        } else {
            self.x = (self.x.0.min(x), self.x.1.max(x));
            self.y = (self.y.0.min(y), self.y.1.max(y));
        }
        self.count += 1;
    }

    fn x(&self) -> Option<(f64, f64)> {
        (self.count > 0).then_some(self.x)
    }

    fn y(&self) -> Option<(f64, f64)> {
        (self.count > 0).then_some(self.y)
    }
}

/// Picks the corner whose neighbourhood holds the fewest drawn points.
fn legend_position(series: &[PreparedSeries<'_>], x: &Axis, y: &Axis) -> SeriesLabelPosition {
    // Order = preference on ties.
    let mut counts = [
        (SeriesLabelPosition::UpperRight, 0usize),
        (SeriesLabelPosition::UpperLeft, 0),
        (SeriesLabelPosition::LowerRight, 0),
        (SeriesLabelPosition::LowerLeft, 0),
    ];
    let mut count = |u: f64, v: f64| {
        let right = u > 0.55;
        let left = u < 0.45;
        let top = v > 0.6;
        let bottom = v < 0.4;
        for (pos, count) in counts.iter_mut() {
            let hit = match pos {
                SeriesLabelPosition::UpperRight => right && top,
                SeriesLabelPosition::UpperLeft => left && top,
                SeriesLabelPosition::LowerRight => right && bottom,
                _ => left && bottom,
            };
            if hit {
                *count += 1;
            }
        }
    };
    for s in series {
        let units: Vec<(f64, f64)> = s
            .points
            .iter()
            .map(|p| (x.unit(p.0), y.unit(p.1)))
            .collect();
        for &(u, v) in &units {
            count(u, v);
        }
        // Sparse lines: also count points along the segments.
        if s.series.style != Style::Markers && units.len() < 500 {
            for w in units.windows(2) {
                let (du, dv) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
                let steps = (du.hypot(dv) * 20.0).clamp(0.0, 20.0) as usize;
                for k in 1..steps {
                    let t = k as f64 / steps as f64;
                    count(w[0].0 + du * t, w[0].1 + dv * t);
                }
            }
        }
    }
    let mut best = 0;
    for i in 1..counts.len() {
        if counts[i].1 < counts[best].1 {
            best = i;
        }
    }
    counts[best].0.clone()
}

// ---------------------------------------------------------------------------
// Axes: plotters' linear and log coordinates (`RangedCoordf64`, `LogCoord`), its
// tick positions and its label formatter hooks; the ranges and label texts are ours.

#[derive(Debug, Clone, Copy, PartialEq)]
struct Axis {
    /// Range ends, in data values (both positive on log axes).
    lo: f64,
    hi: f64,
    log: bool,
    /// Number of labelled ticks asked of plotters.
    n: usize,
}

impl Axis {
    /// The range of `data`, widened by `margin` of its span (of its decades on log axes).
    /// plotters takes a range as given (and maps a zero-width one to a single pixel), so
    /// a degenerate range is widened here: by half a decade on log axes, by 10 % of the
    /// value (±1 around zero) on linear ones. Linear ranges stay within ±f64::MAX / 2
    /// (see [`usable`]).
    fn from_data(data: Option<(f64, f64)>, log: bool, margin: f64, n: usize) -> Self {
        let (a, b) = match data {
            None => (0.0, 1.0), // 1..10 on log axes
            Some((a, b)) if log => (a.log10(), b.log10()),
            Some(ab) => ab,
        };
        let scale = a.abs().max(b.abs());
        let half_span = b / 2.0 - a / 2.0; // no overflow
        let (lo, hi) = if half_span > 1e-12 * scale && half_span > 0.0 {
            let m = half_span * (2.0 * margin);
            (a - m, b + m)
        } else {
            let c = a / 2.0 + b / 2.0;
            let d = match (log, c == 0.0) {
                (true, _) => 0.5,
                (false, true) => 1.0,
                (false, false) => c.abs() * 0.1,
            };
            (c - d, c + d)
        };
        let (lo, hi) = if log {
            // Subnormal ends are fine, zero and infinity are not.
            let tiny = f64::from_bits(1);
            (
                10f64.powf(lo).clamp(tiny, f64::MAX),
                10f64.powf(hi).clamp(tiny, f64::MAX),
            )
        } else {
            let max = f64::MAX / 2.0;
            (lo.clamp(-max, max), hi.clamp(-max, max))
        };
        Self { lo, hi, log, n }
    }

    /// Position of `v` in `[0, 1]` over the axis range (halved to avoid overflow).
    fn unit(&self, v: f64) -> f64 {
        let f = |v: f64| if self.log { v.log10() } else { v };
        let (t, lo, hi) = (f(v), f(self.lo), f(self.hi));
        (t / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0)
    }

    /// The labelled ticks: plotters' positions (see [`Self::log_coord`]).
    fn ticks(&self) -> Vec<f64> {
        if self.log {
            self.log_coord().key_points(BoldPoints(self.n))
        } else {
            self.linear().key_points(BoldPoints(self.n))
        }
    }

    fn linear(&self) -> RangedCoordf64 {
        (self.lo..self.hi).into()
    }

    /// plotters' log coordinate with its own ticks, except on less than about a decade,
    /// where it finds at most one (a power of ten) and an axis would have no scale: there
    /// the labelled ticks are plotters' linear ones over the same values.
    fn log_coord(&self) -> WithKeyPoints<LogCoord<f64>> {
        let coord: LogCoord<f64> = (self.lo..self.hi).log_scale().into();
        let mut bold = coord.key_points(BoldPoints(self.n));
        if bold.len() < 2 {
            bold = self.linear().key_points(BoldPoints(self.n));
            bold.retain(|v| *v > 0.0);
        }
        let mut light = coord.key_points(LightPoints::new(self.n, self.n * LIGHT_LINES));
        light.dedup_by(|a, b| close(*a, *b));
        (self.lo..self.hi)
            .log_scale()
            .with_key_points(bold)
            .with_light_points(light)
    }
}

/// Light grid lines per labelled tick on log axes (none on linear ones).
const LIGHT_LINES: usize = 10;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The labels of an axis's `ticks`, all in one form, for plotters' label formatter
/// hooks. plotters' own labels do not fit a report: on a log axis they are `{:?}` of the
/// value (`1e-5`, `0.0001`, `100.0` side by side), on a linear one at most five decimals
/// whatever the step (`0.00000` for steps of 1e-6, `20000000.0` for 2e7).
///
/// Powers of ten on a log axis read `0.001` … `10000`, or all `1eK` past that; other
/// ticks get the decimals of their step, in scientific form when the largest is below
/// 1e-4 or from 1e6 on.
fn tick_labels(ticks: &[f64], log: bool) -> impl Fn(&f64) -> String {
    let exponent = |v: f64| (v.abs().log10() + 1e-9).floor();
    let scale = ticks.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    let step = ticks
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(scale, f64::min);
    let step = if step > 0.0 && step.is_finite() {
        step
    } else {
        1.0
    };
    let decades = log
        && ticks
            .iter()
            .all(|t| (t.log10() - t.log10().round()).abs() < 1e-9);
    let plain = ticks.iter().all(|t| (1e-3..=1e4).contains(t));
    let sci = scale != 0.0 && !(1e-4..1e6).contains(&scale);
    let fixed = (-exponent(step)).clamp(0.0, 10.0) as usize;
    let mantissa = (exponent(scale) - exponent(step)).clamp(0.0, 6.0) as usize;
    move |&v| {
        if !v.is_finite() {
            String::new()
        } else if decades {
            let k = v.log10().round() as i32;
            if plain {
                format!("{v:.*}", (-k).max(0) as usize)
            } else {
                format!("1e{k}")
            }
        } else if v.abs() < step * 1e-9 {
            // Zero, or a rounding residue of it ("-0.0").
            if sci {
                "0".into()
            } else {
                format!("{:.fixed$}", 0.0)
            }
        } else if sci {
            format!("{v:.mantissa$e}")
        } else {
            format!("{v:.fixed$}")
        }
    }
}

/// Widens one of two linear ranges about its centre so that a data unit spans as many
/// pixels on both axes of a `plot` of that many pixels (plotters has no aspect option).
fn equal_aspect(x: (f64, f64), y: (f64, f64), plot: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (f64::from(plot.0.max(1)), f64::from(plot.1.max(1)));
    let per_pixel = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let widen = |(lo, hi): (f64, f64), pixels: f64| {
        let (c, half) = (lo / 2.0 + hi / 2.0, per_pixel * pixels / 2.0);
        if half > (hi - lo) / 2.0 {
            (c - half, c + half)
        } else {
            (lo, hi)
        }
    };
    (widen(x, w), widen(y, h))
}

// ---------------------------------------------------------------------------
// Drawing.

fn draw_err(e: impl std::fmt::Display) -> PlotError {
    PlotError::Draw(e.to_string())
}

/// Runs `f`, turning a panic inside the drawing library into an error.
fn guarded<T>(f: impl FnOnce() -> Result<T, PlotError>) -> Result<T, PlotError> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let msg = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        Err(PlotError::Draw(format!("plotting library panicked: {msg}")))
    })
}

fn draw_svg(prepared: &PreparedFigure<'_>) -> Result<String, PlotError> {
    guarded(|| {
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, prepared.size).into_drawing_area();
            draw_figure(&root, prepared, false)?;
            root.present().map_err(draw_err)?;
        }
        Ok(svg)
    })
}

/// The PNG bytes: drawn into an RGB buffer, encoded with plotters' own encoder (`image`).
fn draw_png(prepared: &PreparedFigure<'_>) -> Result<Vec<u8>, PlotError> {
    let (w, h) = prepared.size;
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    guarded(|| {
        let root = BitMapBackend::with_buffer(&mut rgb, prepared.size).into_drawing_area();
        draw_figure(&root, prepared, true)?;
        root.present().map_err(draw_err)
    })?;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&rgb, w, h, image::ColorType::Rgb8)
        .map_err(draw_err)?;
    Ok(png)
}

fn font(size: f64) -> FontDesc<'static> {
    FontDesc::new(FontFamily::SansSerif, size, FontStyle::Normal)
}

/// Draws the figure; `bitmap`: for plotters' bitmap backend (see [`draw_line`]).
fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    prepared: &PreparedFigure<'_>,
    bitmap: bool,
) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let title_h = title_height(&prepared.fig.title);
    let body = if title_h > 0 {
        let (top, body) = root.split_vertically(title_h);
        let style = FontDesc::new(FontFamily::SansSerif, TITLE_FONT_SIZE, FontStyle::Bold)
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Center));
        let (w, _) = top.dim_in_pixel();
        top.draw_text(
            prepared.fig.title.trim(),
            &style,
            (w as i32 / 2, title_h as i32 / 2),
        )
        .map_err(draw_err)?;
        body
    } else {
        root.clone()
    };
    let (columns, rows) = prepared.grid;
    let areas = body.split_evenly((rows, columns));
    for (panel, area) in prepared.panels.iter().zip(areas.iter()) {
        match panel {
            PreparedSubplot::Lines(p) => draw_panel(area, p, bitmap)?,
            PreparedSubplot::Heatmap(h) => draw_heatmap(area, h)?,
        }
    }
    Ok(())
}

/// A panel's area inside its grid cell: margins and caption taken off (as plotters'
/// ChartBuilder would lay them), so that the plotting area's size is known before the
/// axes are.
fn panel_area<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, PlotError> {
    let area = area.margin(10, 10, 10, 18);
    if title.trim().is_empty() {
        Ok(area)
    } else {
        area.titled(title.trim(), font(CAPTION_FONT_SIZE))
            .map_err(draw_err)
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    bitmap: bool,
) -> Result<(), PlotError> {
    let panel = p.panel;
    // An equal aspect needs the plotting area's size.
    let area = panel_area(area, &panel.title)?;
    let (mut x, mut y) = (p.x, p.y);
    if panel.equal_aspect && !x.log && !y.log {
        let (w, h) = area.dim_in_pixel();
        let x_area = x_label_area(&panel.x_label);
        let mut y_area = y_label_area(panel, &y.linear(), &y)?;
        // The y labels' width depends on the range it sets: a few rounds settle it.
        for _ in 0..3 {
            let plot = (w.saturating_sub(y_area), h.saturating_sub(x_area));
            let (xr, yr) = equal_aspect((p.x.lo, p.x.hi), (p.y.lo, p.y.hi), plot);
            (x.lo, x.hi, y.lo, y.hi) = (xr.0, xr.1, yr.0, yr.1);
            let next = y_label_area(panel, &y.linear(), &y)?;
            if next == y_area {
                break;
            }
            y_area = next;
        }
    }
    match (x.log, y.log) {
        (false, false) => draw_chart(&area, p, (&x, x.linear()), (&y, y.linear()), bitmap),
        (false, true) => draw_chart(&area, p, (&x, x.linear()), (&y, y.log_coord()), bitmap),
        (true, false) => draw_chart(&area, p, (&x, x.log_coord()), (&y, y.linear()), bitmap),
        (true, true) => draw_chart(&area, p, (&x, x.log_coord()), (&y, y.log_coord()), bitmap),
    }
}

/// Height of the x label area: tick labels and the axis description `x_label`.
fn x_label_area(x_label: &str) -> u32 {
    24 + if x_label.trim().is_empty() { 0 } else { 22 }
}

/// Width of the y label area: the widest tick label and the axis description.
fn y_label_area<R: Ranged<ValueType = f64>>(
    panel: &Panel,
    coord: &R,
    axis: &Axis,
) -> Result<u32, PlotError> {
    let ticks = coord.key_points(BoldPoints(axis.n));
    let label = tick_labels(&ticks, axis.log);
    let labels: Vec<String> = ticks.iter().map(label).collect();
    label_area_width(&labels, &panel.y_label)
}

/// Width of a y label area with these tick labels and axis description `y_label`.
fn label_area_width(labels: &[String], y_label: &str) -> Result<u32, PlotError> {
    let width = text_width(labels, TICK_FONT_SIZE)?;
    let desc = if y_label.trim().is_empty() { 0 } else { 24 };
    Ok(width.max(10) + 14 + desc)
}

/// Width in pixels of the widest of `texts` at font size `size`.
fn text_width(texts: &[String], size: f64) -> Result<u32, PlotError> {
    let font = font(size);
    let mut width = 0;
    for t in texts {
        width = width.max(font.box_size(t).map_err(draw_err)?.0);
    }
    Ok(width)
}

fn draw_chart<DB, X, Y>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    (x, x_coord): (&Axis, X),
    (y, y_coord): (&Axis, Y),
    bitmap: bool,
) -> Result<(), PlotError>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64> + ValueFormatter<f64>,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let panel = p.panel;
    let x_label = tick_labels(&x_coord.key_points(BoldPoints(x.n)), x.log);
    let y_label = tick_labels(&y_coord.key_points(BoldPoints(y.n)), y.log);
    let y_area = y_label_area(panel, &y_coord, y)?;
    let mut chart = ChartBuilder::on(area)
        .x_label_area_size(x_label_area(&panel.x_label))
        .y_label_area_size(y_area)
        .build_cartesian_2d(x_coord, y_coord)
        .map_err(draw_err)?;

    let tick_font = font(TICK_FONT_SIZE);
    {
        let light = |log: bool| if log { LIGHT_LINES } else { 0 };
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(x.n)
            .y_labels(y.n)
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .x_max_light_lines(light(x.log))
            .y_max_light_lines(light(y.log))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.05))
            .axis_style(BLACK.mix(0.8))
            .label_style(tick_font.clone())
            .axis_desc_style(font(DESC_FONT_SIZE));
        if !panel.x_label.trim().is_empty() {
            mesh.x_desc(panel.x_label.trim());
        }
        if !panel.y_label.trim().is_empty() {
            mesh.y_desc(panel.y_label.trim());
        }
        mesh.draw().map_err(draw_err)?;
    }

    if !p.has_data {
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let style = tick_font
            .color(&BLACK.mix(0.5))
            .pos(Pos::new(HPos::Center, VPos::Center));
        chart
            .plotting_area()
            .strip_coord_spec()
            .draw_text("no data", &style, (w as i32 / 2, h as i32 / 2))
            .map_err(draw_err)?;
    }

    // References go on top of the series they are for, but keep their place in the
    // legend: there they are entries without points, drawn after the rest.
    for s in &p.series {
        let points: &[(f64, f64)] = if s.reference { &[] } else { &s.points };
        draw_series(&mut chart, s, points, true, bitmap)?;
    }
    for s in p.series.iter().filter(|s| s.reference) {
        draw_series(&mut chart, s, &s.points, false, bitmap)?;
    }

    if let Some(position) = &p.legend {
        chart
            .configure_series_labels()
            .position(position.clone())
            .margin(8)
            .legend_area_size(28)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(font(LEGEND_FONT_SIZE))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Draws `points` in the style of `s`, and its legend entry when `labelled`.
fn draw_series<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    s: &PreparedSeries<'_>,
    pts: &[(f64, f64)],
    labelled: bool,
    bitmap: bool,
) -> Result<(), PlotError>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let line = s.color.stroke_width(LINE_WIDTH);
    let fill = s.color.filled();
    let (dash, gap) = (8, 5);
    let anno = match s.series.style {
        Style::Line => draw_line(chart, pts, line, bitmap)?,
        Style::Dashed => chart
            .draw_series(DashedLineSeries::new(pts.iter().copied(), dash, gap, line))
            .map_err(draw_err)?,
        Style::Markers => chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, MARKER_RADIUS, fill)))
            .map_err(draw_err)?,
        Style::LineMarkers => {
            draw_line(chart, pts, line, bitmap)?;
            let every = pts.len().div_ceil(LINE_MARKERS).max(1);
            chart
                .draw_series(
                    pts.iter()
                        .step_by(every)
                        .map(|&p| Circle::new(p, MARKER_RADIUS, fill)),
                )
                .map_err(draw_err)?
        }
    };
    if let (true, Some(label)) = (labelled, &s.label) {
        let glyph = LegendGlyph {
            at: (0, 0),
            style: s.series.style,
            line,
            fill,
        };
        anno.label(label.as_str())
            .legend(move |at| LegendGlyph { at, ..glyph });
    }
    Ok(())
}

/// A solid line through `pts`: one path in SVG, one path per segment in a bitmap.
/// plotters' bitmap backend fills a thick path as one polygon whose inner corner at a
/// hairpin turn (a jump there and back within a pixel or two) lies far away, so that
/// spikes cross the whole figure (plotters-backend 0.3.7, `rasterizer::polygonize`).
fn draw_line<'a, 'b, DB, X, Y>(
    chart: &'b mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    pts: &[(f64, f64)],
    line: ShapeStyle,
    bitmap: bool,
) -> Result<&'b mut SeriesAnno<'a, DB>, PlotError>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    if bitmap {
        let segments = pts
            .windows(2)
            .map(|w| PathElement::new(vec![w[0], w[1]], line));
        chart.draw_series(segments)
    } else {
        chart.draw_series(LineSeries::new(pts.iter().copied(), line))
    }
    .map_err(draw_err)
}

/// The legend sample of a series. Not generic over the backend, unlike
/// plotters' composed elements, so it works with non-`'static` backends.
#[derive(Debug, Clone, Copy)]
struct LegendGlyph {
    at: BackendCoord,
    style: Style,
    line: ShapeStyle,
    fill: ShapeStyle,
}

impl<'a> PointCollection<'a, BackendCoord> for &'a LegendGlyph {
    type Point = &'a BackendCoord;
    type IntoIter = std::iter::Once<&'a BackendCoord>;

    fn point_iter(self) -> Self::IntoIter {
        std::iter::once(&self.at)
    }
}

impl<DB: DrawingBackend> Drawable<DB> for LegendGlyph {
    fn draw<I: Iterator<Item = BackendCoord>>(
        &self,
        mut pos: I,
        backend: &mut DB,
        _parent_dim: (u32, u32),
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else {
            return Ok(());
        };
        let segment = |backend: &mut DB, a: i32, b: i32| {
            backend.draw_path([(x + a, y), (x + b, y)], &self.line)
        };
        match self.style {
            Style::Line => segment(backend, 0, 22),
            Style::Dashed => {
                segment(backend, 0, 8)?;
                segment(backend, 14, 22)
            }
            Style::Markers => {
                backend.draw_circle((x + 11, y), MARKER_RADIUS as u32, &self.fill, true)
            }
            Style::LineMarkers => {
                segment(backend, 0, 22)?;
                backend.draw_circle((x + 11, y), MARKER_RADIUS as u32, &self.fill, true)
            }
        }
    }
}

/// Width of a heatmap's colour bar, and its distance from the cells.
const COLOUR_BAR_WIDTH: i32 = 14;
const COLOUR_BAR_GAP: i32 = 14;
/// Height of a sample below the colour bar ("≤ 0", "missing").
const SWATCH_HEIGHT: i32 = 18;
/// Narrowest cell annotated with its value, in pixels.
const MIN_ANNOTATED_CELL: f64 = 28.0;
/// Font sizes tried for cell annotations, largest first: the first at which all fit.
const CELL_FONT_SIZES: [f64; 4] = [13.0, 12.0, 11.0, 10.0];

/// The label of the category at `v` (a cell's centre) on a heatmap axis.
fn category(ticks: &[String], v: f64) -> String {
    ticks
        .get(v.floor().max(0.0) as usize)
        .cloned()
        .unwrap_or_default()
}

/// A heatmap axis: `n` cells over `0..n`, labelled at the centres of every `stride`-th.
/// (plotters' `WithKeyPoints` over an f64 range has no formatter hook for the mesh.)
struct Cells {
    n: usize,
    stride: usize,
}

impl Ranged for Cells {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    /// As plotters maps f64 ranges.
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        let t = v / self.n as f64;
        let length = f64::from(limit.1 - limit.0);
        if length >= 0.0 {
            limit.0 + (length * t + 1e-3).floor() as i32
        } else {
            limit.0 + (length * t - 1e-3).ceil() as i32
        }
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            return Vec::new();
        }
        (0..self.n)
            .step_by(self.stride.max(1))
            .map(|i| i as f64 + 0.5)
            .collect()
    }

    fn range(&self) -> std::ops::Range<f64> {
        0.0..self.n as f64
    }
}

/// A heatmap: categorical axes as plotters' mesh on cells `0..cols` by `0..rows`, the
/// cells as rectangles, the colour bar beside them in pixels.
fn draw_heatmap<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedHeatmap<'_>,
) -> Result<(), PlotError> {
    let map = p.map;
    let (rows, cols) = map.shape();
    let area = panel_area(area, &map.title)?;

    // The colour bar's labels set its width.
    let ticks = p.scale.ticks();
    let label = tick_labels(&ticks, p.scale.log);
    let mut swatches = Vec::new();
    if p.floor {
        swatches.push((colormap(0.0), "≤ 0".to_string()));
    }
    if p.missing {
        swatches.push((MISSING, "missing".to_string()));
    }
    let mut texts: Vec<String> = ticks.iter().map(&label).collect();
    texts.extend(swatches.iter().map(|s| s.1.clone()));
    let bar_width =
        (COLOUR_BAR_GAP + COLOUR_BAR_WIDTH + 7) as u32 + text_width(&texts, TICK_FONT_SIZE)?;
    let (w, h) = area.dim_in_pixel();
    let (main, bar) = area.split_horizontally(w.saturating_sub(bar_width));

    // Every label that fits: a stride over the categories, from the cells' size.
    let x_area = x_label_area(&map.x_label);
    let y_area = label_area_width(&map.y_ticks, &map.y_label)?;
    let plot = (
        f64::from(main.dim_in_pixel().0.saturating_sub(y_area)),
        f64::from(h.saturating_sub(x_area)),
    );
    let stride = |needed: f64, cell: f64| (needed / cell).ceil().max(1.0) as usize;
    let x_stride = stride(
        f64::from(text_width(&map.x_ticks, TICK_FONT_SIZE)?) + 8.0,
        plot.0 / cols as f64,
    );
    let y_stride = stride(TICK_FONT_SIZE + 4.0, plot.1 / rows as f64);
    let mut chart = ChartBuilder::on(&main)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area)
        .build_cartesian_2d(
            Cells {
                n: cols,
                stride: x_stride,
            },
            Cells {
                n: rows,
                stride: y_stride,
            },
        )
        .map_err(draw_err)?;
    {
        let x_label = |v: &f64| category(&map.x_ticks, *v);
        let y_label = |v: &f64| category(&map.y_ticks, *v);
        let mut mesh = chart.configure_mesh();
        mesh.disable_mesh()
            .x_labels(cols)
            .y_labels(rows)
            .x_label_formatter(&x_label)
            .y_label_formatter(&y_label)
            .axis_style(BLACK.mix(0.8))
            .label_style(font(TICK_FONT_SIZE))
            .axis_desc_style(font(DESC_FONT_SIZE));
        if !map.x_label.trim().is_empty() {
            mesh.x_desc(map.x_label.trim());
        }
        if !map.y_label.trim().is_empty() {
            mesh.y_desc(map.y_label.trim());
        }
        mesh.draw().map_err(draw_err)?;
    }

    let cells = || (0..rows).flat_map(move |r| (0..cols).map(move |c| (r, c)));
    chart
        .draw_series(cells().map(|(r, c)| {
            let color = p.color(map.values[r * cols + c]).unwrap_or(MISSING);
            let (x, y) = (c as f64, r as f64);
            Rectangle::new([(x, y), (x + 1.0, y + 1.0)], color.filled())
        }))
        .map_err(draw_err)?;

    // The values, if the cells are large enough for all of them.
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let cell = (f64::from(pw) / cols as f64, f64::from(ph) / rows as f64);
    if cell.0 >= MIN_ANNOTATED_CELL {
        let numbers: Vec<String> = map.values.iter().map(|v| short_number(*v)).collect();
        let mut size = None;
        for s in CELL_FONT_SIZES {
            if s + 4.0 <= cell.1 && f64::from(text_width(&numbers, s)?) + 4.0 <= cell.0 {
                size = Some(s);
                break;
            }
        }
        if let Some(size) = size {
            for (r, c) in cells() {
                let i = r * cols + c;
                let Some(background) = p.color(map.values[i]) else {
                    continue;
                };
                let style = font(size)
                    .color(&text_color(background))
                    .pos(Pos::new(HPos::Center, VPos::Center));
                let at = (c as f64 + 0.5, r as f64 + 0.5);
                chart
                    .plotting_area()
                    .draw(&Text::new(numbers[i].as_str(), at, style))
                    .map_err(draw_err)?;
            }
        }
    }

    // The colour bar, level with the cells, the samples at its foot.
    let (_, plot_y) = chart.plotting_area().get_pixel_range();
    let base_y = bar.get_base_pixel().1;
    let (x0, x1) = (COLOUR_BAR_GAP, COLOUR_BAR_GAP + COLOUR_BAR_WIDTH);
    let foot = plot_y.end - base_y;
    let top = plot_y.start - base_y;
    let bottom = foot - swatches.len() as i32 * SWATCH_HEIGHT;
    let frame = BLACK.mix(0.8).stroke_width(1);
    let text = |s: &str, at: (i32, i32)| {
        let style = font(TICK_FONT_SIZE)
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        bar.draw_text(s, &style, at).map_err(draw_err)
    };
    let height = bottom - top;
    if height >= 20 {
        let bands = height.min(96);
        for k in 0..bands {
            let (a, b) = (top + height * k / bands, top + height * (k + 1) / bands);
            let t = 1.0 - (f64::from(k) + 0.5) / f64::from(bands);
            bar.draw(&Rectangle::new([(x0, a), (x1, b)], colormap(t).filled()))
                .map_err(draw_err)?;
        }
        bar.draw(&Rectangle::new([(x0, top), (x1, bottom)], frame))
            .map_err(draw_err)?;
        for t in &ticks {
            let u = p.scale.unit(*t);
            if !(-1e-6..=1.0 + 1e-6).contains(&u) {
                continue;
            }
            let y = bottom - (u * f64::from(height)).round() as i32;
            bar.draw(&PathElement::new(vec![(x1, y), (x1 + 4, y)], frame))
                .map_err(draw_err)?;
            text(&label(t), (x1 + 7, y))?;
        }
    }
    for (i, (color, name)) in swatches.iter().enumerate() {
        let y = bottom + i as i32 * SWATCH_HEIGHT + 6;
        bar.draw(&Rectangle::new([(x0, y), (x1, y + 12)], color.filled()))
            .map_err(draw_err)?;
        bar.draw(&Rectangle::new([(x0, y), (x1, y + 12)], frame))
            .map_err(draw_err)?;
        text(name, (x1 + 7, y + 6))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `i`-th subplot, a panel of lines.
    fn lines<'b, 'a>(prepared: &'b PreparedFigure<'a>, i: usize) -> &'b PreparedPanel<'a> {
        match &prepared.panels[i] {
            PreparedSubplot::Lines(p) => p,
            PreparedSubplot::Heatmap(_) => panic!("subplot {i} is a heatmap"),
        }
    }

    fn sine(n: usize, amp: f64, phase: f64) -> Vec<(f64, f64)> {
        (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * 10.0;
                (t, amp * (t + phase).sin())
            })
            .collect()
    }

    fn sample_figure() -> Figure {
        let step: Vec<(f64, f64)> = (0..500)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t, if t < 0.5 { 0.0 } else { 1.0 })
            })
            .collect();
        let resp: Vec<(f64, f64)> = step
            .iter()
            .map(|&(t, _)| {
                let tt = (t - 0.5).max(0.0);
                (t, 1.0 - (-4.0 * tt).exp() * (8.0 * tt).cos())
            })
            .collect();
        let err: Vec<(f64, f64)> = (1..200)
            .map(|i| (i as f64, 10f64.powf(-(i as f64) / 40.0) + 1e-6))
            .collect();
        Figure::new("Joint tracking: step response")
            .with_columns(2)
            .with_panel(
                Panel::new("Joint 1 position", "time [s]", "q1 [rad]")
                    .with_series(Series::reference(step.clone()))
                    .with_series(Series::line("PD", resp.clone()))
                    .with_series(Series::line_markers(
                        "OACA",
                        resp.iter().map(|&(t, q)| (t, q.min(1.0))).collect(),
                    )),
            )
            .with_panel(
                Panel::new("Tracking error", "iteration", "|e|")
                    .with_log(false, true)
                    .with_series(Series::markers("error norm", err)),
            )
            .with_panel(
                Panel::new("Torques", "time [s]", "tau [N m]")
                    .with_series(Series::line("tau1", sine(300, 3.0, 0.0)))
                    .with_series(Series::dashed("tau2", sine(300, 2.0, 1.0)))
                    .with_series(Series::line("", sine(300, 1.0, 2.0))),
            )
            .with_panel(Panel::new("Empty", "x", "y"))
    }

    #[test]
    fn render_writes_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let fig = sample_figure();
        let [png, svg] = render(&fig, &dir.path().join("fig")).unwrap();
        assert_eq!(png, dir.path().join("fig.png"));
        assert_eq!(svg, dir.path().join("fig.svg"));
        let bytes = std::fs::read(&png).unwrap();
        assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"));
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg"));
        for needle in [
            "Joint tracking: step response",
            "Joint 1 position",
            "Tracking error",
            "reference",
            "PD",
            "OACA",
            "error norm",
            "tau2",
            "series 3",
            "time [s]",
            "no data",
        ] {
            assert!(text.contains(needle), "missing {needle:?} in SVG");
        }
        // No leftover temporary files.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
        // Re-rendering over existing files works.
        render(&fig, &dir.path().join("fig")).unwrap();
    }

    #[test]
    fn render_creates_parent_and_keeps_dots_in_stem() {
        let dir = tempfile::tempdir().unwrap();
        let stem = dir.path().join("sub/dir/fig.v2");
        let [png, svg] = render(&sample_figure(), &stem).unwrap();
        assert!(png.ends_with("sub/dir/fig.v2.png") && png.is_file());
        assert!(svg.ends_with("sub/dir/fig.v2.svg") && svg.is_file());
    }

    #[test]
    fn svg_string_matches_file_and_is_deterministic() {
        let fig = sample_figure();
        let a = render_svg_string(&fig).unwrap();
        let b = render_svg_string(&fig.clone()).unwrap();
        assert_eq!(a, b);
        let dir = tempfile::tempdir().unwrap();
        let [_, svg] = render(&fig, &dir.path().join("f")).unwrap();
        assert_eq!(std::fs::read_to_string(svg).unwrap(), a);
    }

    fn degenerate_panels() -> Vec<Panel> {
        let nan_pts = vec![
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
            (1.0, 2.0),
            (f64::NEG_INFINITY, 0.0),
            (2.0, f64::NAN),
            (3.0, 1.0),
        ];
        vec![
            Panel::new("", "", ""),
            Panel::new("empty series", "x", "y").with_series(Series::line("a", vec![])),
            Panel::new("nan", "x", "y").with_series(Series::line("nan", nan_pts)),
            Panel::new("all nan", "x", "y")
                .with_series(Series::line("n", vec![(f64::NAN, f64::NAN); 5])),
            Panel::new("constant", "x", "y").with_series(Series::line(
                "c",
                (0..50).map(|i| (i as f64, 3.5)).collect(),
            )),
            Panel::new("zero constant", "x", "y")
                .with_series(Series::markers("z", (0..50).map(|_| (0.0, 0.0)).collect())),
            Panel::new("single", "x", "y").with_series(Series::markers("p", vec![(2.0, -7.0)])),
            Panel::new("log zeros", "x", "y")
                .with_log(true, true)
                .with_series(Series::line(
                    "z",
                    (0..50).map(|i| (i as f64, (i % 3) as f64)).collect(),
                )),
            Panel::new("log nothing positive", "x", "y")
                .with_log(true, true)
                .with_series(Series::line("neg", vec![(-1.0, 0.0), (0.0, -2.0)])),
            Panel::new("log constant", "x", "y")
                .with_log(false, true)
                .with_series(Series::line("c", vec![(0.0, 5.0), (1.0, 5.0)])),
            Panel::new("log narrow", "x", "y")
                .with_log(true, true)
                .with_series(Series::line("n", vec![(2.0, 3.0), (3.0, 4.5)])),
            Panel::new("log wide", "x", "y")
                .with_log(true, true)
                .with_series(Series::line("w", vec![(1e-300, 1e-200), (1e300, 1e250)])),
            Panel::new("huge", "x", "y").with_series(Series::line(
                "h",
                vec![(-f64::MAX, f64::MAX), (f64::MAX, -f64::MAX), (0.0, 0.0)],
            )),
            Panel::new("tiny span", "x", "y").with_series(Series::line(
                "t",
                vec![(1.0, 1e9), (1.0 + 1e-14, 1e9 + 1e-6)],
            )),
            Panel::new("subnormal", "x", "y")
                .with_log(false, true)
                .with_series(Series::line("s", vec![(0.0, 5e-324), (1.0, 1e-310)])),
            Panel::new("many unnamed", "x", "y")
                .with_series(Series::new("", vec![(0.0, 1.0), (1.0, 0.0)], Style::Dashed))
                .with_series(Series::new(
                    "",
                    vec![(0.0, 0.0), (1.0, 1.0)],
                    Style::Markers,
                )),
        ]
    }

    #[test]
    fn degenerate_inputs_render() {
        let cases = degenerate_panels();
        for panel in cases {
            let title = panel.title.clone();
            let fig = Figure::new("degenerate").with_columns(1).with_panel(panel);
            let svg = render_svg_string(&fig).unwrap_or_else(|e| panic!("{title}: {e}"));
            assert!(svg.contains("degenerate"));
        }
        // Whole-figure edge cases.
        let empty = Figure::default();
        render_svg_string(&empty).unwrap();
        let auto = Figure {
            columns: 0,
            panels: vec![Panel::default().into(); 5],
            ..Figure::default()
        };
        assert_eq!(auto.grid(), (3, 2));
        render_svg_string(&auto).unwrap();
        let dir = tempfile::tempdir().unwrap();
        render(&auto, &dir.path().join("auto")).unwrap();
    }

    #[test]
    fn invalid_figures_are_errors() {
        let tiny = Figure::new("t").with_panel_size(10, 10);
        assert!(matches!(
            render_svg_string(&tiny),
            Err(PlotError::InvalidFigure(_))
        ));
        let huge = Figure {
            panels: vec![Panel::default().into(); 100],
            columns: 100,
            panel_size: (u32::MAX, u32::MAX),
            ..Figure::default()
        };
        assert!(matches!(
            render_svg_string(&huge),
            Err(PlotError::InvalidFigure(_))
        ));
        let dir = tempfile::tempdir().unwrap();
        assert!(render(&Figure::default(), &dir.path().join("..")).is_err());
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, b"x").unwrap();
        assert!(matches!(
            render(&Figure::default(), &blocker.join("fig")),
            Err(PlotError::Io { .. })
        ));
    }

    #[test]
    fn downsampling_keeps_extremes() {
        let mut pts: Vec<(f64, f64)> = (0..10_000)
            .map(|i| (i as f64, (i as f64 * 0.01).sin()))
            .collect();
        pts[1234].1 = 50.0;
        pts[7777].1 = -40.0;
        pts[5000].1 = 0.999_999;
        let d = downsample(&pts, 2000);
        assert!(d.len() <= 2000, "{}", d.len());
        assert!(d.len() > 1000);
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        assert!(d.contains(&(1234.0, 50.0)));
        assert!(d.contains(&(7777.0, -40.0)));
        // Order preserved.
        assert!(d.windows(2).all(|w| w[0].0 < w[1].0));
        // Short series untouched.
        assert_eq!(downsample(&pts[..100], 2000), pts[..100].to_vec());
        assert_eq!(downsample(&[], 10), vec![]);
        // Tiny targets still behave.
        assert!(downsample(&pts, 0).len() <= 4);

        // Through the renderer: the spike survives in the drawn SVG, which stays small.
        let fig = Figure::new("long").with_panel(
            Panel::new("p", "x", "y")
                .with_series(Series::line("a", pts.clone()))
                .with_series(Series::markers("b", pts.clone())),
        );
        let prepared = prepare(&fig).unwrap();
        let drawn = &lines(&prepared, 0).series[0].points;
        assert!(drawn.len() <= DOWNSAMPLE_TARGET);
        assert!(drawn.contains(&(1234.0, 50.0)));
        let y = lines(&prepared, 0).y;
        assert!(y.hi > 50.0 && y.lo < -40.0);
        let svg = render_svg_string(&fig).unwrap();
        assert!(svg.len() < 400_000, "{}", svg.len());
    }

    fn labels(axis: &Axis) -> Vec<String> {
        let ticks = axis.ticks();
        let label = tick_labels(&ticks, axis.log);
        ticks.iter().map(label).collect()
    }

    #[test]
    fn linear_ticks_and_labels() {
        let a = Axis::from_data(Some((0.0, 1.0)), false, 0.0, 6);
        assert_eq!(labels(&a), ["0.0", "0.2", "0.4", "0.6", "0.8", "1.0"]);
        let a = Axis::from_data(Some((-2e7, 3e7)), false, 0.0, 6);
        assert_eq!(labels(&a), ["-2e7", "-1e7", "0", "1e7", "2e7", "3e7"]);
        let a = Axis::from_data(Some((-0.35, 0.35)), false, 0.0, 8);
        assert_eq!(
            labels(&a),
            ["-0.3", "-0.2", "-0.1", "0.0", "0.1", "0.2", "0.3"]
        );
        let a = Axis::from_data(Some((0.0, 4e-6)), false, 0.0, 5);
        assert_eq!(labels(&a), ["0", "1e-6", "2e-6", "3e-6", "4e-6"]);
    }

    #[test]
    fn log_axes_over_decades_label_their_powers_of_ten() {
        let a = Axis::from_data(Some((1e-6, 1.0)), true, 0.02, 6);
        assert_eq!(
            labels(&a),
            ["1e-6", "1e-5", "1e-4", "1e-3", "1e-2", "1e-1", "1e0"]
        );
        let a = Axis::from_data(Some((1e-3, 1e2)), true, 0.02, 6);
        assert_eq!(labels(&a), ["0.001", "0.01", "0.1", "1", "10", "100"]);
        // Fig. 9's alpha axis, with its margin.
        let a = Axis::from_data(Some((1.0, 400.0)), true, 0.02, 6);
        assert_eq!(labels(&a), ["1", "10", "100"]);
        // Twenty decades: every third one (plotters' stride, from the first decade).
        let a = Axis::from_data(Some((1e-10, 1e10)), true, 0.02, 6);
        assert_eq!(
            labels(&a),
            ["1e-10", "1e-7", "1e-4", "1e-1", "1e2", "1e5", "1e8"]
        );
        // Light grid lines at 2..9 times each power of ten, once each.
        let light = Axis::from_data(Some((1.0, 100.0)), true, 0.02, 6)
            .log_coord()
            .key_points(LightPoints::new(6, 60));
        assert!(light.iter().any(|v| close(*v, 2.0)) && light.iter().any(|v| close(*v, 90.0)));
        assert!(light.windows(2).all(|w| !close(w[0], w[1])), "{light:?}");
    }

    #[test]
    fn log_axes_under_a_decade_still_have_ticks() {
        // plotters' log ticks are powers of ten: none here.
        let a = Axis::from_data(Some((2.0, 4.5)), true, 0.02, 6);
        assert_eq!(labels(&a), ["2.0", "2.5", "3.0", "3.5", "4.0", "4.5"]);
        let a = Axis::from_data(Some((0.02, 0.08)), true, 0.05, 4);
        assert_eq!(labels(&a), ["0.02", "0.04", "0.06", "0.08"]);
    }

    #[test]
    fn equal_aspect_widens_the_narrow_axis() {
        // 2 by 1 data units in a 400 by 400 plot: y widens to 2 units about its centre.
        let (x, y) = equal_aspect((0.0, 2.0), (5.0, 6.0), (400, 400));
        assert_eq!((x, y), ((0.0, 2.0), (4.5, 6.5)));
        // A wide plot widens x instead.
        let (x, y) = equal_aspect((0.0, 1.0), (0.0, 1.0), (600, 300));
        assert_eq!((x, y), ((-0.5, 1.5), (0.0, 1.0)));
        assert_eq!((x.1 - x.0) / 600.0, (y.1 - y.0) / 300.0);
    }

    /// The points of the SVG polylines drawn in `stroke`, longest first.
    fn polylines(svg: &str, stroke: &str) -> Vec<Vec<(f64, f64)>> {
        let mut out: Vec<Vec<(f64, f64)>> = svg
            .split("<polyline")
            .skip(1)
            .filter(|e| e.contains(&format!("stroke=\"{stroke}\"")))
            .filter_map(|e| e.split("points=\"").nth(1)?.split('"').next())
            .map(|pts| {
                pts.split_whitespace()
                    .filter_map(|p| {
                        let (x, y) = p.split_once(',')?;
                        Some((x.parse().ok()?, y.parse().ok()?))
                    })
                    .collect()
            })
            .collect();
        out.sort_by_key(|p| std::cmp::Reverse(p.len()));
        out
    }

    #[test]
    fn a_path_with_equal_aspect_keeps_its_shape() {
        let circle: Vec<(f64, f64)> = (0..=200)
            .map(|i| {
                let t = i as f64 / 200.0 * std::f64::consts::TAU;
                (1.0 + 0.5 * t.cos(), 0.5 + 0.5 * t.sin())
            })
            .collect();
        // A tall path beside it, so that the circle alone does not set the ranges.
        let tall = vec![(1.0, -1.5), (1.2, 1.0)];
        let extent = |equal: bool| {
            let mut panel = Panel::new("", "x", "y")
                .with_series(Series::line("circle", circle.clone()))
                .with_series(Series::line("tall", tall.clone()));
            panel.equal_aspect = equal;
            let fig = Figure::new("").with_panel(panel).with_panel_size(900, 400);
            let svg = render_svg_string(&fig).unwrap();
            let line = &polylines(&svg, "#0072B2")[0];
            let span = |f: fn(&(f64, f64)) -> f64| {
                let v: Vec<f64> = line.iter().map(f).collect();
                v.iter().fold(f64::MIN, |a, b| a.max(*b))
                    - v.iter().fold(f64::MAX, |a, b| a.min(*b))
            };
            (span(|p| p.0), span(|p| p.1))
        };
        let (w, h) = extent(true);
        assert!((w / h - 1.0).abs() < 0.02, "{w} x {h} px");
        let (w, h) = extent(false);
        assert!(
            w / h > 2.0,
            "without it the circle is stretched: {w} x {h} px"
        );
    }

    #[test]
    fn references_are_drawn_last_and_listed_first() {
        let fig = Figure::new("").with_panel(
            Panel::new("", "t", "x")
                .with_series(Series::new(
                    "desired",
                    vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)],
                    Style::Dashed,
                ))
                .with_series(Series::line("a", vec![(0.0, 0.0), (1.0, 1.0), (2.0, 0.5)]))
                .with_series(Series::line("b", vec![(0.0, 0.1), (1.0, 0.9), (2.0, 0.4)])),
        );
        let prepared = prepare(&fig).unwrap();
        let refs: Vec<bool> = lines(&prepared, 0)
            .series
            .iter()
            .map(|s| s.reference)
            .collect();
        assert_eq!(refs, [true, false, false]);
        assert_eq!(lines(&prepared, 0).series[0].color, BLACK);
        let svg = render_svg_string(&fig).unwrap();
        // The reference's dashes come after both series' lines, its legend entry before theirs.
        let b_line = svg
            .find("stroke=\"#D55E00\" stroke-width=\"2\" points=")
            .unwrap();
        let first_dash = svg.find("opacity=\"1\" stroke=\"#000000\"").unwrap();
        assert!(first_dash > b_line);
        let (d, a, b) = (
            svg.find("\ndesired\n").unwrap(),
            svg.find("\na\n").unwrap(),
            svg.find("\nb\n").unwrap(),
        );
        assert!(d < a && a < b);
    }

    #[test]
    fn hairpins_stay_inside_the_panel_in_png() {
        // Jumps there and back within a sample, as the law panel and reference jumps have.
        let pts: Vec<(f64, f64)> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.01;
                (
                    t,
                    if i % 37 == 0 {
                        3.0
                    } else {
                        (i % 2) as f64 * 0.01
                    },
                )
            })
            .collect();
        let fig = Figure::new("")
            .with_panel(Panel::new("", "t", "law").with_series(Series::line("", pts)))
            .with_panel_size(400, 300);
        let png = draw_png(&prepare(&fig).unwrap()).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        // The margin around the panel (10 px) stays white.
        let blue = |x: u32, y: u32| img.get_pixel(x, y).0 != [255, 255, 255];
        let (w, h) = img.dimensions();
        let outside = (0..w)
            .flat_map(|x| [(x, 0), (x, 5), (x, h - 1)])
            .chain((0..h).map(|y| (w - 1, y)))
            .filter(|&(x, y)| blue(x, y))
            .count();
        assert_eq!(outside, 0);
    }

    /// The i-th subplot, a heatmap.
    fn heatmap<'b, 'a>(prepared: &'b PreparedFigure<'a>, i: usize) -> &'b PreparedHeatmap<'a> {
        match &prepared.panels[i] {
            PreparedSubplot::Heatmap(h) => h,
            PreparedSubplot::Lines(_) => panic!("subplot {i} is a panel of lines"),
        }
    }

    /// Whether `text` is the content of a text element of `svg`.
    fn has_text(svg: &str, text: &str) -> bool {
        svg.contains(&format!("\n{text}\n"))
    }

    #[test]
    fn the_colour_map_is_viridis_and_grows_lighter() {
        assert_eq!(colormap(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(colormap(1.0), RGBColor(0xFD, 0xE7, 0x25));
        assert_eq!(colormap(0.5), RGBColor(0x21, 0x90, 0x8C));
        assert_eq!(colormap(-3.0), colormap(0.0));
        assert_eq!(colormap(7.0), colormap(1.0));
        assert_eq!(colormap(f64::NAN), colormap(0.5));
        let l: Vec<f64> = (0..=64)
            .map(|i| luminance(colormap(i as f64 / 64.0)))
            .collect();
        assert!(l.windows(2).all(|w| w[0] < w[1]), "{l:?}");
        // Black or white text, whichever reads better, always reads well (WCAG AA: 4.5).
        for i in 0..=64 {
            let bg = colormap(i as f64 / 64.0);
            let (a, b) = (luminance(bg), luminance(text_color(bg)));
            let contrast = (a.max(b) + 0.05) / (a.min(b) + 0.05);
            assert!(contrast >= 4.5, "{bg:?}: {contrast}");
        }
        assert_eq!(text_color(colormap(0.0)), WHITE);
        assert_eq!(text_color(colormap(1.0)), BLACK);
    }

    #[test]
    fn cell_numbers_are_short() {
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (0.45, "0.45"),
            (1.0, "1"),
            (0.01, "0.01"),
            (12.34, "12.3"),
            (-123.4, "-123"),
            (1234.0, "1234"),
            (1.2e-3, "1.2e-3"),
            (-1.234e-3, "-1.2e-3"),
            (5e6, "5e6"),
            (f64::NAN, ""),
        ];
        for (v, text) in cases {
            assert_eq!(short_number(v), text, "{v}");
        }
    }

    #[test]
    fn a_log_scale_gives_each_decade_the_same_share_of_colours() {
        let values: Vec<f64> = (0..=6).map(|k| 10f64.powi(k - 6)).collect();
        let ticks: Vec<String> = (0..=6).map(|k| format!("c{k}")).collect();
        let log = Heatmap::new("log", "", "", ticks.clone(), ["r"], values.clone()).with_log(true);
        let linear = Heatmap {
            log: false,
            ..log.clone()
        };
        let fig = Figure::new("").with_panel(log).with_panel(linear);
        let prepared = prepare(&fig).unwrap();
        let (log, linear) = (heatmap(&prepared, 0), heatmap(&prepared, 1));
        for (k, v) in values.iter().enumerate() {
            let t = k as f64 / 6.0;
            assert!((log.scale.unit(*v) - t).abs() < 1e-9, "{v}");
            assert_eq!(log.color(*v), Some(colormap(t)), "{v}");
        }
        // On a linear scale the four lowest decades share the lowest colour.
        assert!(values[..4]
            .iter()
            .all(|v| linear.color(*v) == Some(colormap(0.0))));
        // Values at or below zero get the lowest colour, and the colour bar says so.
        assert_eq!(log.color(0.0), Some(colormap(0.0)));
        assert_eq!(log.color(-1.0), Some(colormap(0.0)));
        assert!(!log.floor);
        let mut with_zero = values.clone();
        with_zero[3] = 0.0;
        let map = Heatmap::new("z", "", "", ticks, ["r"], with_zero).with_log(true);
        let fig = Figure::new("").with_panel(map);
        assert!(heatmap(&prepare(&fig).unwrap(), 0).floor);
        let svg = render_svg_string(&fig).unwrap();
        assert!(has_text(&svg, "≤ 0"));
        assert!(
            has_text(&svg, "1e-6") && has_text(&svg, "1e0"),
            "colour bar ticks"
        );
    }

    fn two_heatmaps_and_lines() -> Figure {
        let gains = ["Kp = 1", "Kp = 10", "Kp = 100"];
        let alphas = ["alpha 1", "alpha 5"];
        let error = Heatmap::new(
            "MAE (m)",
            "gain",
            "alpha",
            gains,
            alphas,
            vec![0.45, 1.2e-3, 0.0, 3.5e-2, f64::NAN, 0.2],
        );
        let error_2 = Heatmap::new(
            "MAE, second arm (m)",
            "gain",
            "alpha",
            gains,
            alphas,
            vec![0.5, 0.25, 0.125, 0.0625, 0.03125, 0.9],
        );
        Figure::new("Sweep")
            .with_columns(3)
            .with_panel(error)
            .with_panel(error_2)
            .with_panel(
                Panel::new("a line", "t (s)", "m")
                    .with_series(Series::line("q", sine(100, 1.0, 0.0))),
            )
            .with_shared_heatmap_range()
    }

    #[test]
    fn heatmaps_and_lines_share_a_figure() {
        let fig = two_heatmaps_and_lines();
        for p in &fig.panels[..2] {
            let Subplot::Heatmap(m) = p else {
                panic!("not a heatmap")
            };
            assert_eq!(m.range, Some((0.0, 0.9)));
        }
        let dir = tempfile::tempdir().unwrap();
        let [png, svg] = render(&fig, &dir.path().join("sweep")).unwrap();
        let img = image::open(&png).unwrap();
        assert_eq!(img.width(), 3 * 560);
        let svg = std::fs::read_to_string(svg).unwrap();
        for text in [
            "Sweep", "MAE (m)", "a line", "Kp = 1", "Kp = 10", "Kp = 100", "alpha 1", "alpha 5",
            "gain", "0.45", "1.2e-3", "0", "0.035", "0.2", "0.0625", "0.9", "missing", "q",
        ] {
            assert!(has_text(&svg, text), "missing {text:?} in SVG");
        }
        // The colour bar's ticks, with the axes' labels.
        for text in ["0.0", "0.2", "0.4", "0.6", "0.8"] {
            assert!(has_text(&svg, text), "missing colour bar tick {text:?}");
        }
        assert!(!svg.contains("NaN") && !svg.contains("inf"));
        // Both ends of the scale, and the missing cell.
        for colour in ["#440154", "#FDE725", "#DDDDDD"] {
            assert!(svg.contains(colour), "missing {colour}");
        }
        // Light text on the darkest cell, dark text on the lightest.
        let fill_of = |text: &str| {
            let at = svg.find(&format!("\n{text}\n")).unwrap();
            let element = &svg[svg[..at].rfind("<text").unwrap()..at];
            element.split("fill=\"").nth(1).unwrap()[..7].to_string()
        };
        assert_eq!(fill_of("1.2e-3"), "#FFFFFF");
        assert_eq!(fill_of("0.9"), "#000000");
        assert_eq!(render_svg_string(&fig).unwrap(), svg, "deterministic");
    }

    #[test]
    fn small_cells_are_not_annotated() {
        let n = 40;
        let cols: Vec<String> = (0..n).map(|i| i.to_string()).collect();
        let map = Heatmap::new("", "", "", cols, ["a", "b"], vec![0.45; 2 * n]);
        let svg = render_svg_string(&Figure::new("").with_panel(map)).unwrap();
        assert!(!has_text(&svg, "0.45"));
        // Labels thinned out to fit: the first one stays, not every one.
        assert!(has_text(&svg, "0") && !(0..n).all(|i| has_text(&svg, &i.to_string())));
    }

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

    #[test]
    fn degenerate_heatmaps_render() {
        let map = |title: &str, values: Vec<f64>| {
            let cols: Vec<String> = (0..values.len()).map(|i| format!("c{i}")).collect();
            Heatmap::new(title, "x", "y", cols, ["row"], values)
        };
        let cases = [
            map("all nan", vec![f64::NAN; 3]),
            map("constant", vec![3.5; 3]),
            map("zero constant", vec![0.0; 3]),
            map("single", vec![-2.0]),
            map("infinities", vec![f64::INFINITY, 1.0, f64::NEG_INFINITY]),
            map("huge", vec![f64::MAX, -f64::MAX, 0.0]),
            map("log constant", vec![5.0; 3]).with_log(true),
            map("log nothing positive", vec![0.0, -1.0, f64::NAN]).with_log(true),
            map("log wide", vec![1e-300, 1.0, 1e300]).with_log(true),
            map("subnormal", vec![5e-324, 1e-310]).with_log(true),
            map("given range", vec![-5.0, 0.5, 7.0]).with_range(0.0, 1.0),
            map("constant range", vec![1.0, 2.0]).with_range(1.5, 1.5),
        ];
        for case in cases {
            let title = case.title.clone();
            let fig = Figure::new("degenerate")
                .with_panel(case)
                .with_panel_size(300, 200);
            let svg = render_svg_string(&fig).unwrap_or_else(|e| panic!("{title}: {e}"));
            assert!(has_text(&svg, &title), "{title}");
            for text in ["NaN", "inf", "-inf"] {
                assert!(!has_text(&svg, text), "{title}: {text}");
            }
            draw_png(&prepare(&fig).unwrap()).unwrap_or_else(|e| panic!("{title}: {e}"));
        }
        // The smallest panel, with long labels and a big grid.
        let long = |n: usize| (0..n).map(|i| format!("a rather long label {i}"));
        let cramped = Heatmap::new(
            "cramped",
            "a long x description",
            "a long y description",
            long(200),
            long(150),
            (0..30_000).map(|i| i as f64 * 1e-7).collect(),
        )
        .with_log(true);
        let fig = Figure::new("")
            .with_panel(cramped)
            .with_panel_size(MIN_PANEL_SIZE.0, MIN_PANEL_SIZE.1);
        render_svg_string(&fig).unwrap();
        draw_png(&prepare(&fig).unwrap()).unwrap();
        // A constant heatmap is drawn in the middle colour, with its number.
        let fig = Figure::new("").with_panel(map("constant", vec![3.5; 3]));
        let prepared = prepare(&fig).unwrap();
        assert_eq!(heatmap(&prepared, 0).color(3.5), Some(colormap(0.5)));
        assert!(has_text(&render_svg_string(&fig).unwrap(), "3.5"));
        // Missing cells: grey, no number, and the colour bar says what grey is.
        let fig = Figure::new("").with_panel(map("gap", vec![1.0, f64::NAN, 2.0]));
        let svg = render_svg_string(&fig).unwrap();
        assert!(svg.contains("#DDDDDD") && has_text(&svg, "missing"));
        assert!(has_text(&svg, "1") && has_text(&svg, "2") && !svg.contains("NaN"));
    }

    /// Writes sample figures to the temp dir and times a large render:
    /// `cargo test -p oaca-lab --release --lib plot -- --ignored --nocapture`.
    #[test]
    #[ignore = "writes sample figures to the temp dir and prints timings"]
    fn render_samples_and_time() {
        let out = std::env::temp_dir();
        render(&sample_figure(), &out.join("oaca_plot_sample")).unwrap();
        let fig = Figure {
            title: "degenerate".into(),
            panels: degenerate_panels().into_iter().map(Into::into).collect(),
            columns: 4,
            panel_size: (420, 300),
        };
        render(&fig, &out.join("oaca_plot_degenerate")).unwrap();
        render(&two_heatmaps_and_lines(), &out.join("oaca_plot_heatmaps")).unwrap();
        let (cols, rows) = (24, 10);
        let values = (0..rows * cols)
            .map(|i| match i % 37 {
                0 => 0.0,
                5 => f64::NAN,
                _ => 10f64.powf(-6.0 * ((i * 7919) % 101) as f64 / 100.0),
            })
            .collect();
        let log = Heatmap::new(
            "log scale, small cells",
            "column",
            "row",
            (0..cols).map(|c| format!("c{c}")),
            (0..rows).map(|r| format!("r{r}")),
            values,
        )
        .with_log(true);
        let small = Heatmap::new(
            "",
            "",
            "",
            ["a", "b"],
            ["x", "y"],
            vec![1e-5, 0.3, 12.0, -4.0],
        )
        .with_log(true);
        let fig = Figure::new("log heatmaps")
            .with_panel(log)
            .with_panel(small)
            .with_panel_size(640, 400);
        render(&fig, &out.join("oaca_plot_heatmaps_log")).unwrap();

        let mut big = Figure::new("4 panels x 6 series x 10k points");
        for p in 0..4 {
            let mut panel = Panel::new(format!("panel {p}"), "t [s]", "value");
            panel.log_y = p == 3;
            for k in 0..6 {
                let pts = (0..10_000)
                    .map(|i| {
                        let t = i as f64 * 1e-3;
                        let noise = ((i * 7919 + k * 104_729) % 1000) as f64 / 1000.0 - 0.5;
                        (t, 2.0 + (t * (k + 1) as f64).sin() + 0.1 * noise)
                    })
                    .collect();
                let style = [Style::Dashed, Style::Line, Style::LineMarkers][k % 3];
                let name = if k == 0 {
                    "reference".to_string()
                } else {
                    format!("s{k}")
                };
                panel.push(Series::new(name, pts, style));
            }
            big.push(panel);
        }
        let stem = out.join("oaca_plot_large");
        let t0 = std::time::Instant::now();
        let [png, svg] = render(&big, &stem).unwrap();
        let both = t0.elapsed();
        let t1 = std::time::Instant::now();
        let svg_text = render_svg_string(&big).unwrap();
        let svg_only = t1.elapsed();
        println!(
            "large figure: render() {both:?} (png {} B, svg {} B), render_svg_string() {svg_only:?} ({} B)",
            std::fs::metadata(png).unwrap().len(),
            std::fs::metadata(svg).unwrap().len(),
            svg_text.len()
        );
        println!("samples in {}", out.display());
    }
}
