//! Data preparation, shared by both backends: the points kept on each axis, the series'
//! colours, the axes' ranges, and min/max decimation of long series.

use plotters::prelude::*;

use super::axis::{usable, Axis, LOG_DECADES};
use super::figure::{Figure, Panel, Series, Subplot};
use super::heatmap::{self, PreparedHeatmap};
use super::legend;
use super::PlotError;

/// Series longer than this are downsampled before drawing.
pub const DOWNSAMPLE_THRESHOLD: usize = 4000;
/// Maximum number of points drawn for a downsampled series.
pub const DOWNSAMPLE_TARGET: usize = 2000;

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

pub(super) struct PreparedFigure<'a> {
    pub(super) fig: &'a Figure,
    pub(super) size: (u32, u32),
    pub(super) grid: (usize, usize),
    pub(super) panels: Vec<PreparedSubplot<'a>>,
}

pub(super) enum PreparedSubplot<'a> {
    Lines(PreparedPanel<'a>),
    Heatmap(PreparedHeatmap<'a>),
}

pub(super) struct PreparedPanel<'a> {
    pub(super) panel: &'a Panel,
    pub(super) x: Axis,
    pub(super) y: Axis,
    pub(super) series: Vec<PreparedSeries<'a>>,
    pub(super) has_data: bool,
    pub(super) legend: Option<SeriesLabelPosition>,
}

pub(super) struct PreparedSeries<'a> {
    pub(super) series: &'a Series,
    /// Drawn black, after the other series.
    pub(super) reference: bool,
    pub(super) label: Option<String>,
    pub(super) color: RGBColor,
    pub(super) points: Vec<(f64, f64)>,
}

/// Checks a figure and readies what both backends draw: axes, colours, legend places and
/// the points kept.
pub(super) fn prepare(fig: &Figure) -> Result<PreparedFigure<'_>, PlotError> {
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
            Subplot::Heatmap(m) => heatmap::prepare(m, n_bar).map(PreparedSubplot::Heatmap),
        })
        .collect::<Result<_, _>>()?;
    Ok(PreparedFigure {
        fig,
        size,
        grid,
        panels,
    })
}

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
    let show_legend = legend::shown(&panel.series);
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
        let label = show_legend.then(|| legend::label(s, i));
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
    let legend = show_legend.then(|| legend::position(&series, &x, &y));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::render_svg_string;
    use crate::plot::tests::lines;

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
}
