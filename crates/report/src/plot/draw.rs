//! Drawing a prepared figure with plotters, into an SVG string or a PNG image: the title,
//! the grid of panels, each panel's axes, series and legend, and the text sizes that lay
//! them out. Heatmaps are drawn in [`super::heatmap`].

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::OnceLock;

use image::ImageEncoder as _;
use plotters::chart::SeriesAnno;
use plotters::coord::ranged1d::{BoldPoints, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{equal_aspect, tick_labels, Axis, LIGHT_LINES};
use super::figure::{title_height, Panel, Style};
use super::heatmap;
use super::legend::{self, LegendGlyph};
use super::prepare::{PreparedFigure, PreparedPanel, PreparedSeries, PreparedSubplot};
use super::PlotError;

/// Text sizes in pixels.
const TITLE_FONT_SIZE: f64 = 22.0;
const CAPTION_FONT_SIZE: f64 = 17.0;
pub(super) const TICK_FONT_SIZE: f64 = 14.0;
pub(super) const DESC_FONT_SIZE: f64 = 15.0;
/// Line width and marker radius in pixels.
const LINE_WIDTH: u32 = 2;
pub(super) const MARKER_RADIUS: i32 = 3;
/// Target number of markers drawn on a `LineMarkers` series.
const LINE_MARKERS: usize = 40;

const FONT_FAMILY: &str = "sans-serif";

/// Registers the embedded DejaVu Sans with plotters, once: no system font is needed.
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

pub(super) fn draw_err(e: impl std::fmt::Display) -> PlotError {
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

pub(super) fn draw_svg(prepared: &PreparedFigure<'_>) -> Result<String, PlotError> {
    ensure_fonts()?;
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
pub(super) fn draw_png(prepared: &PreparedFigure<'_>) -> Result<Vec<u8>, PlotError> {
    ensure_fonts()?;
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

pub(super) fn font(size: f64) -> FontDesc<'static> {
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
            PreparedSubplot::Heatmap(h) => heatmap::draw(area, h)?,
        }
    }
    Ok(())
}

/// A panel's area inside its grid cell: margins and caption taken off (as plotters'
/// ChartBuilder would lay them), so that the plotting area's size is known before the
/// axes are.
pub(super) fn panel_area<DB: DrawingBackend>(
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
pub(super) fn x_label_area(x_label: &str) -> u32 {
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
pub(super) fn label_area_width(labels: &[String], y_label: &str) -> Result<u32, PlotError> {
    let width = text_width(labels, TICK_FONT_SIZE)?;
    let desc = if y_label.trim().is_empty() { 0 } else { 24 };
    Ok(width.max(10) + 14 + desc)
}

/// Width in pixels of the widest of `texts` at font size `size`.
pub(super) fn text_width(texts: &[String], size: f64) -> Result<u32, PlotError> {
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
        legend::draw(&mut chart, position)?;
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::prepare::prepare;
    use crate::plot::tests::lines;
    use crate::plot::{render_svg_string, Figure, Series};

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
}
