//! The figure as a whole: rendering to files and strings, degenerate and invalid figures;
//! and the sample figures the modules' tests share.

use super::heatmap::PreparedHeatmap;
use super::prepare::{PreparedFigure, PreparedPanel, PreparedSubplot};
use super::*;

/// The `i`-th subplot, a panel of lines.
pub(super) fn lines<'b, 'a>(prepared: &'b PreparedFigure<'a>, i: usize) -> &'b PreparedPanel<'a> {
    match &prepared.panels[i] {
        PreparedSubplot::Lines(p) => p,
        PreparedSubplot::Heatmap(_) => panic!("subplot {i} is a heatmap"),
    }
}

/// `n` samples of `amp * sin(t + phase)` over `t` in `[0, 10)`.
pub(super) fn sine(n: usize, amp: f64, phase: f64) -> Vec<(f64, f64)> {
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
                .with_series(Series::new("reference", step.clone(), Style::Dashed))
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
                .with_series(Series::new("tau2", sine(300, 2.0, 1.0), Style::Dashed))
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

/// The i-th subplot, a heatmap.
pub(super) fn heatmap<'b, 'a>(
    prepared: &'b PreparedFigure<'a>,
    i: usize,
) -> &'b PreparedHeatmap<'a> {
    match &prepared.panels[i] {
        PreparedSubplot::Heatmap(h) => h,
        PreparedSubplot::Lines(_) => panic!("subplot {i} is a panel of lines"),
    }
}

/// Whether `text` is the content of a text element of `svg`.
pub(super) fn has_text(svg: &str, text: &str) -> bool {
    svg.contains(&format!("\n{text}\n"))
}

/// Two heatmaps on one colour scale, as a sweep report gives them, beside a panel.
pub(super) fn two_heatmaps_and_lines() -> Figure {
    let gains = ["Kp = 1", "Kp = 10", "Kp = 100"];
    let alphas = ["alpha 1", "alpha 5"];
    let error = Heatmap::new(
        "MAE (m)",
        "gain",
        "alpha",
        gains,
        alphas,
        vec![0.45, 1.2e-3, 0.0, 3.5e-2, f64::NAN, 0.2],
    )
    .with_range(0.0, 0.9);
    let error_2 = Heatmap::new(
        "MAE, second arm (m)",
        "gain",
        "alpha",
        gains,
        alphas,
        vec![0.5, 0.25, 0.125, 0.0625, 0.03125, 0.9],
    )
    .with_range(0.0, 0.9);
    Figure::new("Sweep")
        .with_columns(3)
        .with_panel(error)
        .with_panel(error_2)
        .with_panel(
            Panel::new("a line", "t (s)", "m").with_series(Series::line("q", sine(100, 1.0, 0.0))),
        )
}

/// Writes sample figures to the temp dir and times a large render:
/// `cargo test -p oaca-report --release --lib plot -- --ignored --nocapture`.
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
