//! Stopping on the sample grid (docs/guarantee.md, "The grid limit").
//!
//! The acceleration is held for whole periods `h` and bounded by `A`. A stop that neither
//! crosses zero nor turns back must bring the speed to exactly zero *at a sample*, so it
//! needs more room than the continuous `v²/2A`. The least room is that of the greedy stop
//! (full braking `A` until the last period, which removes what is left):
//!
//! `D(v) = v²/2A + (A h²/2) f (1 − f)`, with `f = frac(v / A h)`,
//!
//! and `D(v) = v h / 2` when `v ≤ A h` (in particular with no bound). `D` is the
//! piecewise-linear interpolant of `v²/2A` through the speeds `n A h`.
//!
//! Under a bounded disturbance the stop ends in the terminal set instead ([`RobustGrid`]).

use crate::terminal::Terminal;

/// The grid limit for one axis: period `h` and braking bound `A` (possibly infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct GridStop {
    period: f64,
    /// `A h`: the speed one period at the bound removes (infinite without a bound).
    quantum: f64,
}

impl GridStop {
    pub(crate) fn new(period: f64, bound: f64) -> Self {
        Self {
            period,
            quantum: bound * period,
        }
    }

    /// `D(v)`: the least distance a stop from speed `v ≥ 0` covers on the grid.
    pub(crate) fn distance(&self, speed: f64) -> f64 {
        let (h, q) = (self.period, self.quantum);
        if speed <= q {
            return 0.5 * speed * h;
        }
        // v = q (n + f): D = (h/2) (v · v/q + q f (1 − f)). No cancellation, and an
        // overflowing `v · v/q` gives +∞ (no finite room suffices), never NaN.
        let periods = speed / q;
        if periods.is_infinite() {
            return f64::INFINITY; // `A h` underflowed: no braking at all.
        }
        let f = periods - periods.floor();
        0.5 * h * (speed * periods + q * f * (1.0 - f))
    }

    /// The fastest approach speed `w ≥ 0` the axis may have at the next sample such that
    /// the stop from there still fits: the largest `w` with `w h/2 + D(w) ≤ room`, where
    /// `room = e + ė h/2` (the next error is `room − w h/2` for a held acceleration).
    /// `None` when even arriving at rest (`w = 0`) would cross: `room < 0`.
    pub(crate) fn fastest_arrival(&self, room: f64) -> Option<f64> {
        if room.is_nan() || room < 0.0 {
            return None;
        }
        let (h, q) = (self.period, self.quantum);
        if q.is_infinite() {
            // G(w) = w h/2 + D(w) = w h.
            return Some(room / h);
        }
        // G(w) = h (n + 1) (w − q n / 2) with n = floor(w / q), which is linear between the
        // grid speeds w = q m, where it equals h q m (m + 1) / 2. Find the last grid
        // speed below `room`, then solve its segment.
        if q == 0.0 {
            return Some(0.0); // `A h` underflowed: only arriving at rest fits.
        }
        let r = room / h / q;
        if r.is_infinite() {
            // Beyond f64 in grid units: the grid's correction is far below rounding, and the
            // continuous stop `w h/2 + w²/2A = room` holds, solved without overflow.
            let a = q / h;
            return Some(((2.0 * a).sqrt() * room.sqrt() - 0.5 * q).max(0.0));
        }
        let mut m = ((2.0 * r + 0.25).sqrt() - 0.5).floor().max(0.0);
        // The square root may land one off near a grid speed.
        if m * (m + 1.0) > 2.0 * r {
            m -= 1.0;
        } else if (m + 1.0) * (m + 2.0) <= 2.0 * r {
            m += 1.0;
        }
        // w = q (r / (m + 1) + m / 2), written so that a tiny room does not underflow.
        Some(room / h / (m + 1.0) + 0.5 * q * m)
    }
}

/// The grid limit under a bounded disturbance `|w| ≤ δ` (`docs/guarantee.md` §12): the
/// least room `F(w) = w h + f(w)` from which a period may end at approach speed `w` and still
/// be covered, for a plan with authority `a` ending in the terminal set `T`. The worst `w`
/// pushes on, so a full command is sure of `A' = a − δ` of braking; each period of it costs
/// `h w′` of room, down to the base, where `T` is entered:
///
/// - `f(w) = −ρ_T` for `w ≤ (A_p − δ) h` (`T` reached slowly);
/// - `f(w) = (w − A_p h) h/(1 − λ)` up to `(A_p + δ) h` (`T`'s corner `u_T = A_p`);
/// - `f(w) = ρ_T` up to `(a + δ) h` (when the margin leaves `a > A_p`);
/// - beyond, `f(w) = h w′ + f(w′)` with `w′ = w − A'h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RobustGrid {
    period: f64,
    disturbance: f64,
    terminal: Terminal,
    /// `A' h`: the speed a full command surely removes.
    quantum: f64,
    /// `(a + δ) h`: the top of the base (infinite without a bound).
    top: f64,
}

impl RobustGrid {
    /// Authority `a ≥ A_p` (the terminal's) and `δ < A_p`.
    pub(crate) fn new(period: f64, authority: f64, disturbance: f64, terminal: Terminal) -> Self {
        Self {
            period,
            disturbance,
            terminal,
            quantum: (authority - disturbance) * period,
            top: (authority + disturbance) * period,
        }
    }

    /// `w₀` with `f(w₀) + (n + 1) h w₀ = room` on the base, where `f` is piecewise linear.
    fn base_inverse(&self, room: f64, n: f64) -> f64 {
        let (h, d, t) = (self.period, self.disturbance, &self.terminal);
        let band = t.band();
        let a_t = t.authority();
        if a_t.is_infinite() {
            return (room + band) / (h * (n + 1.0));
        }
        let f = |w: f64| self.base(w) + w * h + n * h * w;
        if room <= f((a_t - d) * h) {
            return (room + band) / (h * (n + 1.0));
        }
        if room <= f((a_t + d) * h) {
            let corner = a_t * h * h / (1.0 - t.keep());
            return (room + corner) / (h * (1.0 + n + 1.0 / (1.0 - t.keep())));
        }
        (room - band) / (h * (n + 1.0))
    }

    /// `f` on the base, `w ≤ (a + δ) h`.
    fn base(&self, w: f64) -> f64 {
        let (h, d, t) = (self.period, self.disturbance, &self.terminal);
        let a_t = t.authority();
        if a_t.is_infinite() || w <= (a_t - d) * h {
            -t.band()
        } else if w <= (a_t + d) * h {
            (w - a_t * h) * h / (1.0 - t.keep())
        } else {
            t.band()
        }
    }

    /// The fastest approach speed `w ≥ 0` at the next sample from which the stop is still
    /// covered: the largest `w` with `F(w) ≤ room`. `None` below `T`: `room < −ρ_T`.
    pub(crate) fn fastest_arrival(&self, room: f64) -> Option<f64> {
        let band = self.terminal.band();
        if room.is_nan() || room < -band {
            return None;
        }
        let (h, q) = (self.period, self.quantum);
        if self.top.is_infinite() {
            return Some((room + band) / h);
        }
        let base_top = self.top * h + band;
        if room <= base_top {
            return Some(self.base_inverse(room, 0.0));
        }
        // `F` after n full periods from the top of the base:
        // `F_n = F(top) + n top h + q h n (n + 1)/2`; the smallest n ≥ 1 with `F_n ≥ room`.
        let full = |n: f64| base_top + n * self.top * h + q * h * n * (n + 1.0) / 2.0;
        let (a2, b1) = (0.5 * q * h, self.top * h + 0.5 * q * h);
        let c0 = base_top - room;
        let mut n = ((-b1 + (b1 * b1 - 4.0 * a2 * c0).sqrt()) / (2.0 * a2))
            .ceil()
            .max(1.0);
        if !n.is_finite() || n > 1.0 / f64::EPSILON {
            // Beyond counting periods: the continuous stop `w²/2A' = room`, whose grid
            // correction is far below rounding.
            return Some((2.0 * (q / h)).sqrt() * room.sqrt());
        }
        // The square root may land one off.
        if n > 1.0 && full(n - 1.0) >= room {
            n -= 1.0;
        } else if full(n) < room {
            n += 1.0;
        }
        let w0 = self.base_inverse(room - q * h * n * (n + 1.0) / 2.0, n);
        Some(w0 + n * q)
    }
}

/// The grid limit a stop is planned with: exact, or under a bounded disturbance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Grid {
    Exact(GridStop),
    Robust(RobustGrid),
}

impl Grid {
    /// The least held acceleration (positive brakes) that leaves the state `(e ≥ 0, ė)`
    /// room for a stop at the next sample: `−(w + ė)/h` with `w` the fastest arrival, plus
    /// `δ` (the worst push) under a disturbance, or `None` outside the covered set.
    ///
    /// Rounding (see [`rounding`]) is kept out of both answers:
    /// - the state counts as covered within that much of the set (`tolerant`);
    /// - the value aims that much inside the set per period of stop still ahead, so that
    ///   the plant's rounding along a long stop at the bound never drifts the axis out
    ///   (`strict`). Where there is no room for it, it is arriving at rest, `−ė/h`.
    pub(crate) fn least_braking(&self, e: f64, de: f64) -> Option<LeastBraking> {
        let (h, quantum) = match self {
            Grid::Exact(g) => (g.period, g.quantum),
            Grid::Robust(g) => (g.period, g.quantum),
        };
        let fastest_arrival = |room: f64| match self {
            Grid::Exact(g) => g.fastest_arrival(room),
            Grid::Robust(g) => g.fastest_arrival(room),
        };
        // The next error is `room − w h/2` when the next rate is `−w`.
        let room = e + 0.5 * de * h;
        let slack = rounding(e, de, h);
        let tolerant = fastest_arrival(room + slack)?;
        let periods_left = 1.0 + de.abs() / quantum;
        let strict = fastest_arrival(room - slack * periods_left);
        let at = |w: f64| match self {
            Grid::Exact(_) => -(w + de) / h,
            Grid::Robust(g) => g.disturbance - (w + de) / h,
        };
        Some(LeastBraking {
            tolerant: at(tolerant),
            strict: at(strict.unwrap_or(0.0)),
        })
    }
}

/// What [`Grid::least_braking`] returns: the least braking with rounding forgiven and
/// with rounding kept in reserve (`tolerant ≤ strict`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LeastBraking {
    pub(crate) tolerant: f64,
    pub(crate) strict: f64,
}

/// How many times the rounding of one period the grid limit keeps out of its decisions.
pub const ROUNDING_MARGIN: f64 = 4.0;

/// [`ROUNDING_MARGIN`] times the rounding of one period from `(e, ė)`, as a length:
/// `ε (|e| + |ė| h)` plus the smallest subnormal.
pub(crate) fn rounding(e: f64, de: f64, h: f64) -> f64 {
    ROUNDING_MARGIN * (f64::EPSILON * (e.abs() + de.abs() * h) + f64::from_bits(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_is_the_interpolant_of_the_continuous_stop_on_the_grid() {
        // At the grid speeds n A h, D = v²/2A; half-way between, it exceeds it by A h²/8.
        // (crates/verify checks D against the greedy stop, period by period.)
        let (h, a) = (1e-3, 40.0);
        let grid = GridStop::new(h, a);
        for n in 1..200 {
            let v = n as f64 * a * h;
            let continuous = v * v / (2.0 * a);
            assert!(
                (grid.distance(v) - continuous).abs() <= 1e-12 * continuous,
                "n={n}"
            );
            let mid = v + 0.5 * a * h;
            let gap = grid.distance(mid) - mid * mid / (2.0 * a);
            assert!((gap - a * h * h / 8.0).abs() <= 1e-9 * continuous, "n={n}");
        }
        assert_eq!(GridStop::new(h, f64::INFINITY).distance(3.0), 1.5e-3);
        assert_eq!(grid.distance(0.5 * a * h), 0.25 * a * h * h);
    }

    #[test]
    fn fastest_arrival_inverts_the_room_needed() {
        for &(h, a) in &[(1e-3, 40.0), (1e-2, 3.0), (1e-3, f64::INFINITY)] {
            let grid = GridStop::new(h, a);
            for k in 0..500 {
                let w = 0.0371 * k as f64;
                let room = 0.5 * w * h + grid.distance(w);
                let back = grid.fastest_arrival(room).unwrap();
                assert!(
                    (back - w).abs() <= 1e-12 * w.max(1e-12),
                    "w={w} back={back}"
                );
            }
            assert_eq!(grid.fastest_arrival(-1e-300), None);
            assert_eq!(grid.fastest_arrival(0.0), Some(0.0));
        }
    }

    #[test]
    fn extreme_magnitudes_stay_finite_or_infinite_never_nan() {
        let grid = GridStop::new(1e-30, 1e-100);
        assert_eq!(grid.distance(1e200), f64::INFINITY);
        assert!(grid.fastest_arrival(1e300).unwrap().is_finite());
        // Beyond f64 in grid units the continuous stop is exact to rounding, not f64::MAX.
        let grid = GridStop::new(1.0, 1e-300);
        let w = grid.fastest_arrival(1e10).unwrap();
        assert!((w - (2e-290f64).sqrt()).abs() <= 1e-15 * w, "{w}");
        assert!(GridStop::new(1e10, 1e300)
            .fastest_arrival(f64::MAX)
            .unwrap()
            .is_finite());
    }
}
