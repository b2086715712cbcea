//! Heatmaps: the colour scale and its colours (viridis), the cells' categorical axes, the
//! numbers in the cells and the colour bar.

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{tick_labels, Axis, LOG_DECADES};
use super::draw::{
    draw_err, font, label_area_width, panel_area, text_width, x_label_area, DESC_FONT_SIZE,
    TICK_FONT_SIZE,
};
use super::figure::Heatmap;
use super::PlotError;

/// A heatmap ready to draw.
pub(super) struct PreparedHeatmap<'a> {
    pub(super) map: &'a Heatmap,
    /// The colour scale: its ends, its ticks on the colour bar.
    pub(super) scale: Axis,
    /// A log scale with values at or below zero, drawn in the lowest colour.
    pub(super) floor: bool,
    /// Some cells have no (finite) value.
    pub(super) missing: bool,
}

/// Checks a heatmap and sets its colour scale, with about `n` ticks on the colour bar.
pub(super) fn prepare(map: &Heatmap, n: usize) -> Result<PreparedHeatmap<'_>, PlotError> {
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
    pub(super) fn color(&self, v: f64) -> Option<RGBColor> {
        if !v.is_finite() {
            None
        } else if self.scale.log && v <= 0.0 {
            Some(colormap(0.0))
        } else {
            Some(colormap(self.scale.unit(v)))
        }
    }

    /// The samples below the colour bar: the colour of values at or below zero on a log
    /// scale, and that of missing cells, when there are such cells.
    fn swatches(&self) -> Vec<(RGBColor, &'static str)> {
        let mut swatches = Vec::new();
        if self.floor {
            swatches.push((colormap(0.0), "≤ 0"));
        }
        if self.missing {
            swatches.push((MISSING, "missing"));
        }
        swatches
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
///
/// Not plotters' `ViridisRGB` (feature `colormaps`): its 8 stops are coarser and end at
/// (254, 232, 37), not matplotlib's #FDE725; its colours differ from these by up to 8 per
/// channel, which would change every heatmap of the sweep reports. It also panics on NaN.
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
pub(super) fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedHeatmap<'_>,
) -> Result<(), PlotError> {
    let map = p.map;
    let (rows, cols) = map.shape();
    let area = panel_area(area, &map.title)?;

    // The colour bar's labels set its width.
    let colour_bar = ColourBar::of(p);
    let bar_width = (COLOUR_BAR_GAP + COLOUR_BAR_WIDTH + 7) as u32 + colour_bar.text_width()?;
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

    chart
        .draw_series(cells(rows, cols).map(|(r, c)| {
            let color = p.color(map.values[r * cols + c]).unwrap_or(MISSING);
            let (x, y) = (c as f64, r as f64);
            Rectangle::new([(x, y), (x + 1.0, y + 1.0)], color.filled())
        }))
        .map_err(draw_err)?;
    draw_values(&chart, p)?;

    let (_, cells_y) = chart.plotting_area().get_pixel_range();
    colour_bar.draw(&bar, &p.scale, cells_y)
}

/// The (row, column) of every cell, row by row.
fn cells(rows: usize, cols: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..rows).flat_map(move |r| (0..cols).map(move |c| (r, c)))
}

/// The values in the cells, if the cells are large enough for all of them.
fn draw_values<DB: DrawingBackend>(
    chart: &ChartContext<'_, DB, Cartesian2d<Cells, Cells>>,
    p: &PreparedHeatmap<'_>,
) -> Result<(), PlotError> {
    let map = p.map;
    let (rows, cols) = map.shape();
    let (pw, ph) = chart.plotting_area().dim_in_pixel();
    let cell = (f64::from(pw) / cols as f64, f64::from(ph) / rows as f64);
    if cell.0 < MIN_ANNOTATED_CELL {
        return Ok(());
    }
    let numbers: Vec<String> = map.values.iter().map(|v| short_number(*v)).collect();
    let mut size = None;
    for s in CELL_FONT_SIZES {
        if s + 4.0 <= cell.1 && f64::from(text_width(&numbers, s)?) + 4.0 <= cell.0 {
            size = Some(s);
            break;
        }
    }
    let Some(size) = size else {
        return Ok(());
    };
    for (r, c) in cells(rows, cols) {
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
    Ok(())
}

/// A heatmap's colour bar: the scale's ticks with their labels, and the samples at its foot.
struct ColourBar {
    ticks: Vec<f64>,
    labels: Vec<String>,
    swatches: Vec<(RGBColor, &'static str)>,
}

impl ColourBar {
    fn of(p: &PreparedHeatmap<'_>) -> Self {
        let ticks = p.scale.ticks();
        let label = tick_labels(&ticks, p.scale.log);
        let labels = ticks.iter().map(label).collect();
        Self {
            ticks,
            labels,
            swatches: p.swatches(),
        }
    }

    /// Width of its widest text: a tick label or a sample's name.
    fn text_width(&self) -> Result<u32, PlotError> {
        let mut texts = self.labels.clone();
        texts.extend(self.swatches.iter().map(|s| s.1.to_string()));
        text_width(&texts, TICK_FONT_SIZE)
    }

    /// Draws it in `bar` for the colour scale `scale`, level with the cells (`cells_y`:
    /// their rows of pixels), the samples at its foot.
    fn draw<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
        scale: &Axis,
        cells_y: std::ops::Range<i32>,
    ) -> Result<(), PlotError> {
        let base_y = bar.get_base_pixel().1;
        let (x0, x1) = (COLOUR_BAR_GAP, COLOUR_BAR_GAP + COLOUR_BAR_WIDTH);
        let foot = cells_y.end - base_y;
        let top = cells_y.start - base_y;
        let bottom = foot - self.swatches.len() as i32 * SWATCH_HEIGHT;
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
            for (t, label) in self.ticks.iter().zip(&self.labels) {
                let u = scale.unit(*t);
                if !(-1e-6..=1.0 + 1e-6).contains(&u) {
                    continue;
                }
                let y = bottom - (u * f64::from(height)).round() as i32;
                bar.draw(&PathElement::new(vec![(x1, y), (x1 + 4, y)], frame))
                    .map_err(draw_err)?;
                text(label, (x1 + 7, y))?;
            }
        }
        for (i, (color, name)) in self.swatches.iter().enumerate() {
            let y = bottom + i as i32 * SWATCH_HEIGHT + 6;
            bar.draw(&Rectangle::new([(x0, y), (x1, y + 12)], color.filled()))
                .map_err(draw_err)?;
            bar.draw(&Rectangle::new([(x0, y), (x1, y + 12)], frame))
                .map_err(draw_err)?;
            text(name, (x1 + 7, y + 6))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::draw::draw_png;
    use crate::plot::prepare::prepare;
    use crate::plot::tests::{has_text, heatmap, two_heatmaps_and_lines};
    use crate::plot::{render, render_svg_string, Figure, MIN_PANEL_SIZE};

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

    #[test]
    fn heatmaps_and_lines_share_a_figure() {
        let fig = two_heatmaps_and_lines();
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
}
