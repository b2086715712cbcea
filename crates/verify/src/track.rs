//! One error's record along a trajectory: the scale before the approach starts, then the
//! crossing and the growth after it, from pieces on which the error is monotone.

use crate::spec::{step, CONVERGED};

/// The run's record: `s`, the largest `|e|` before the approach starts at `t_a`; then the
/// deepest crossing against the side the approach started on, and the largest growth of
/// `|e|` after `t_a`. Each period is cut at its turning point into pieces on which `e` is
/// monotone; `|e|` changes direction only at those cuts and at zero.
pub(crate) struct Track {
    /// The approach's side once it has started, else 0.
    side: f64,
    before: f64,
    lowest_since: f64,
    pub(crate) crossing: f64,
    pub(crate) growth: f64,
}

impl Track {
    pub(crate) fn new(e: f64) -> Self {
        Self {
            side: 0.0,
            before: e.abs(),
            lowest_since: f64::INFINITY,
            crossing: 0.0,
            growth: 0.0,
        }
    }

    pub(crate) fn scale(&self) -> f64 {
        self.before.max(f64::MIN_POSITIVE)
    }

    pub(crate) fn converged(&self, e: f64, de: f64, h: f64) -> bool {
        let s = self.scale();
        e.abs() <= CONVERGED * s && de.abs() * h <= CONVERGED * s
    }

    /// Records the period from `(e, de)` under `a`.
    pub(crate) fn period(&mut self, e: f64, de: f64, a: f64, h: f64) {
        let (e1, _) = step(e, de, a, h);
        let t = -de / a;
        if a != 0.0 && t > 0.0 && t < h {
            let turn = e + de * t + 0.5 * a * t * t;
            self.piece(e, turn);
            self.piece(turn, e1);
        } else {
            self.piece(e, e1);
        }
    }

    /// A piece of the period on which `e` moves monotonically from `from` to `to`.
    pub(crate) fn piece(&mut self, from: f64, to: f64) {
        if self.side == 0.0 {
            if from != 0.0 && from * (to - from) < 0.0 {
                // Heading for zero: the approach starts here.
                self.side = from.signum();
                self.before = self.before.max(from.abs());
                self.lowest_since = from.abs();
            } else {
                self.before = self.before.max(to.abs());
                return;
            }
        }
        if from * to < 0.0 {
            self.visit(0.0);
        }
        self.visit(to);
    }

    fn visit(&mut self, x: f64) {
        self.crossing = self.crossing.max(-self.side * x);
        self.growth = self.growth.max(x.abs() - self.lowest_since);
        self.lowest_since = self.lowest_since.min(x.abs());
    }
}
