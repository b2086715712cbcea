//! Static figures (PNG + SVG) for experiment reports.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each with its own axes, title, axis
//! labels and legend, holding any number of [`Series`]. [`render`] writes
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
//!   so peaks survive and SVGs stay small.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use image::ImageEncoder as _;
use oaca_lab::output::write_atomic;
use plotters::chart::SeriesAnno;
use plotters::coord::combinators::{BindKeyPoints, IntoLogRange, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{BoldPoints, LightPoints, Ranged, ValueFormatter};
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

/// A grid of panels with an overall title.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (may be empty: no title band).
    pub title: String,
    /// Panels in row-major order.
    pub panels: Vec<Panel>,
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

    /// Adds a panel (builder style).
    pub fn with_panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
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

    /// Adds a panel.
    pub fn push(&mut self, panel: Panel) {
        self.panels.push(panel);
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
    panels: Vec<PreparedPanel<'a>>,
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
    let panels = fig
        .panels
        .iter()
        .map(|p| prepare_panel(p, n_x, n_y))
        .collect();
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
        draw_panel(area, panel, bitmap)?;
    }
    Ok(())
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    bitmap: bool,
) -> Result<(), PlotError> {
    let panel = p.panel;
    // Margins and caption before the chart (as plotters' ChartBuilder would lay them), so
    // that the plotting area's size is known before the axes are: an equal aspect needs it.
    let area = area.margin(10, 10, 10, 18);
    let area = if panel.title.trim().is_empty() {
        area
    } else {
        area.titled(panel.title.trim(), font(CAPTION_FONT_SIZE))
            .map_err(draw_err)?
    };
    let (mut x, mut y) = (p.x, p.y);
    if panel.equal_aspect && !x.log && !y.log {
        let (w, h) = area.dim_in_pixel();
        let x_area = x_label_area(panel);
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

/// Height of the x label area: tick labels and the axis description.
fn x_label_area(panel: &Panel) -> u32 {
    24 + if panel.x_label.trim().is_empty() {
        0
    } else {
        22
    }
}

/// Width of the y label area: the widest tick label and the axis description.
fn y_label_area<R: Ranged<ValueType = f64>>(
    panel: &Panel,
    coord: &R,
    axis: &Axis,
) -> Result<u32, PlotError> {
    let ticks = coord.key_points(BoldPoints(axis.n));
    let label = tick_labels(&ticks, axis.log);
    let mut width = 0;
    for t in &ticks {
        width = width.max(
            font(TICK_FONT_SIZE)
                .box_size(&label(t))
                .map_err(draw_err)?
                .0,
        );
    }
    let desc = if panel.y_label.trim().is_empty() {
        0
    } else {
        24
    };
    Ok(width.max(10) + 14 + desc)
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
        .x_label_area_size(x_label_area(panel))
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

#[cfg(test)]
mod tests {
    use super::*;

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
            panels: vec![Panel::default(); 5],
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
            panels: vec![Panel::default(); 100],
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
        let drawn = &prepared.panels[0].series[0].points;
        assert!(drawn.len() <= DOWNSAMPLE_TARGET);
        assert!(drawn.contains(&(1234.0, 50.0)));
        assert!(prepared.panels[0].y.hi > 50.0 && prepared.panels[0].y.lo < -40.0);
        let svg = render_svg_string(&fig).unwrap();
        assert!(svg.len() < 400_000, "{}", svg.len());
    }

    fn labels(axis: &Axis) -> Vec<String> {
        let ticks = if axis.log {
            axis.log_coord().key_points(BoldPoints(axis.n))
        } else {
            axis.linear().key_points(BoldPoints(axis.n))
        };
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
        let refs: Vec<bool> = prepared.panels[0]
            .series
            .iter()
            .map(|s| s.reference)
            .collect();
        assert_eq!(refs, [true, false, false]);
        assert_eq!(prepared.panels[0].series[0].color, BLACK);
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

    /// Writes sample figures to the temp dir and times a large render:
    /// `cargo test -p oaca-lab --release --lib plot -- --ignored --nocapture`.
    #[test]
    #[ignore = "writes sample figures to the temp dir and prints timings"]
    fn render_samples_and_time() {
        let out = std::env::temp_dir();
        render(&sample_figure(), &out.join("oaca_plot_sample")).unwrap();
        let fig = Figure {
            title: "degenerate".into(),
            panels: degenerate_panels(),
            columns: 4,
            panel_size: (420, 300),
        };
        render(&fig, &out.join("oaca_plot_degenerate")).unwrap();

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
