//! Axes: plotters' linear and log coordinates (`RangedCoordf64`, `LogCoord`), its tick
//! positions and its label formatter hooks; the ranges and label texts are ours.

use plotters::coord::combinators::{BindKeyPoints, IntoLogRange, LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{BoldPoints, LightPoints, Ranged};
use plotters::coord::types::RangedCoordf64;

/// Whether `v` can be shown on an axis whose values start at `floor`: linear axes stop at
/// ±f64::MAX / 2 (plotters' tick search never ends on an infinite span), log axes at
/// `floor` (plotters' log coordinate needs a finite ratio of its ends).
pub(super) fn usable(v: f64, log: bool, floor: f64) -> bool {
    if log {
        v > 0.0 && v >= floor && v.is_finite()
    } else {
        v.abs() <= f64::MAX / 2.0
    }
}

/// Log axes show at most this many decades, the top ones: with the margins, the ratio of
/// the axis's ends stays a finite f64.
pub(super) const LOG_DECADES: i32 = 250;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Axis {
    /// Range ends, in data values (both positive on log axes).
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) log: bool,
    /// Number of labelled ticks asked of plotters.
    pub(super) n: usize,
}

impl Axis {
    /// The range of `data`, widened by `margin` of its span (of its decades on log axes).
    /// plotters takes a range as given (and maps a zero-width one to a single pixel), so
    /// a degenerate range is widened here: by half a decade on log axes, by 10 % of the
    /// value (±1 around zero) on linear ones. Linear ranges stay within ±f64::MAX / 2
    /// (see [`usable`]).
    pub(super) fn from_data(data: Option<(f64, f64)>, log: bool, margin: f64, n: usize) -> Self {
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
    pub(super) fn unit(&self, v: f64) -> f64 {
        let f = |v: f64| if self.log { v.log10() } else { v };
        let (t, lo, hi) = (f(v), f(self.lo), f(self.hi));
        (t / 2.0 - lo / 2.0) / (hi / 2.0 - lo / 2.0)
    }

    /// The labelled ticks: plotters' positions (see [`Self::log_coord`]).
    pub(super) fn ticks(&self) -> Vec<f64> {
        if self.log {
            self.log_coord().key_points(BoldPoints(self.n))
        } else {
            self.linear().key_points(BoldPoints(self.n))
        }
    }

    pub(super) fn linear(&self) -> RangedCoordf64 {
        (self.lo..self.hi).into()
    }

    /// plotters' log coordinate with its own ticks, except on less than about a decade,
    /// where it finds at most one (a power of ten) and an axis would have no scale: there
    /// the labelled ticks are plotters' linear ones over the same values.
    pub(super) fn log_coord(&self) -> WithKeyPoints<LogCoord<f64>> {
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
pub(super) const LIGHT_LINES: usize = 10;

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
pub(super) fn tick_labels(ticks: &[f64], log: bool) -> impl Fn(&f64) -> String {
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
pub(super) fn equal_aspect(
    x: (f64, f64),
    y: (f64, f64),
    plot: (u32, u32),
) -> ((f64, f64), (f64, f64)) {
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

#[cfg(test)]
mod tests {
    use super::*;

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
}
