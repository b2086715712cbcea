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
//!
//! The modules: `figure` (the model), `prepare` (the data kept, the colours, the ranges),
//! `axis` (ranges, ticks and their labels), `legend`, `heatmap` and `draw` (plotters).

mod axis;
mod draw;
mod figure;
mod heatmap;
mod legend;
mod prepare;
#[cfg(test)]
mod tests;

use std::path::{Path, PathBuf};

use oaca_store::write_atomic;

use draw::{draw_png, draw_svg};
pub use figure::{
    Figure, Heatmap, Panel, Series, Style, Subplot, MAX_FIGURE_PIXELS, MAX_FIGURE_SIDE,
    MIN_PANEL_SIZE,
};
use prepare::prepare;
pub use prepare::{downsample, DOWNSAMPLE_TARGET, DOWNSAMPLE_THRESHOLD};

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
