//! Legends: whether a panel has one, its entries' labels, the corner it takes, and the
//! sample drawn beside each entry.

use plotters::element::{Drawable, PointCollection};
use plotters::prelude::*;
use plotters_backend::{BackendCoord, DrawingErrorKind};

use super::axis::Axis;
use super::draw::{draw_err, font, MARKER_RADIUS};
use super::figure::{Series, Style};
use super::prepare::PreparedSeries;
use super::PlotError;

const LEGEND_FONT_SIZE: f64 = 14.0;

/// A panel has a legend when it has several series, or one with a name.
pub(super) fn shown(series: &[Series]) -> bool {
    series.len() > 1 || series.first().is_some_and(|s| !s.name.trim().is_empty())
}

/// The legend entry of the `i`-th series: its name, or its place for an unnamed one.
pub(super) fn label(s: &Series, i: usize) -> String {
    let name = s.name.trim();
    if name.is_empty() {
        format!("series {}", i + 1)
    } else {
        name.to_string()
    }
}

/// Picks the corner whose neighbourhood holds the fewest drawn points.
pub(super) fn position(series: &[PreparedSeries<'_>], x: &Axis, y: &Axis) -> SeriesLabelPosition {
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

/// Draws the legend of the series labelled so far in the corner `position`.
pub(super) fn draw<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: &SeriesLabelPosition,
) -> Result<(), PlotError>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position.clone())
        .margin(8)
        .legend_area_size(28)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .label_font(font(LEGEND_FONT_SIZE))
        .draw()
        .map_err(draw_err)
}

/// The legend sample of a series. Not generic over the backend, unlike
/// plotters' composed elements, so it works with non-`'static` backends.
#[derive(Debug, Clone, Copy)]
pub(super) struct LegendGlyph {
    pub(super) at: BackendCoord,
    pub(super) style: Style,
    pub(super) line: ShapeStyle,
    pub(super) fill: ShapeStyle,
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
