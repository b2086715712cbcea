//! Where the guarantee is hardest, sampled on purpose.
//!
//! A case is the law's parameters and one state. Every stratum builds its states from
//! uniform numbers in `[0, 1)`, so the same construction serves the campaign (a fast
//! generator) and the property tests (proptest's shrinking inputs).
//!
//! The law is invariant under scaling of length and time, so the strata are described by
//! the dimensionless `α h`, `|ė| h / |e|` and `A h² / |e|`. Approaching states are built on
//! the grid: the speed is `N` periods of full braking (`v = N A h`), and the error is the
//! grid limit times a factor `μ`, `|e| = μ D(v)`, so that `μ = 1` is the boundary of `S`.

use crate::spec::grid_limit;

/// A source of uniform numbers in `[0, 1)`.
pub trait Unit {
    fn unit(&mut self) -> f64;
}

impl Unit for rand_xoshiro::Xoshiro256PlusPlus {
    fn unit(&mut self) -> f64 {
        use rand_core::RngCore;
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Uniform numbers from a slice, cycled (for proptest).
pub struct Units<'a> {
    values: &'a [f64],
    next: usize,
}

impl<'a> Units<'a> {
    pub fn new(values: &'a [f64]) -> Self {
        assert!(!values.is_empty());
        Self { values, next: 0 }
    }
}

impl Unit for Units<'_> {
    fn unit(&mut self) -> f64 {
        let u = self.values[self.next % self.values.len()];
        self.next += 1;
        u
    }
}

/// The strata, each named in the campaign's output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stratum {
    /// Approaching inside the overshoot region, in `S`: CEA's ground.
    Region,
    /// Within a relative 1e-14 to 1e-3 of the region's boundary `ė = −α e / 2`.
    RegionBoundary,
    /// Approaching outside the region, in `S`: PD's ground.
    OutsideRegion,
    /// CEA stop times `−2e/ė` within a relative 1e-14 to 1e-6 of a whole number of periods.
    KnifeEdge,
    /// `|e|` within a relative 1e-12 to 1e-3 of the grid limit `D`, on both sides.
    GridLimit,
    /// Moving away from zero, at rest, or at zero with a rate.
    MovingAway,
    /// `α h` at 1, the largest accepted, and within 1e-12 to 0.1 below it.
    AlphaHEdge,
    /// Lengths from 1e-150 to 1e150 and periods from 1e-9 to 1e3 s.
    ExtremeMagnitudes,
    /// Outside `S` (`|e| < D`): no stop avoids the crossing.
    Uncovered,
    /// Within a relative 1e-16 to 1e-12 of the grid limit, both sides, with a stop of 10⁴
    /// periods or more at the bound, where the plant's rounding adds up.
    LongStop,
}

impl Stratum {
    pub const ALL: [Stratum; 10] = [
        Stratum::Region,
        Stratum::RegionBoundary,
        Stratum::OutsideRegion,
        Stratum::KnifeEdge,
        Stratum::GridLimit,
        Stratum::MovingAway,
        Stratum::AlphaHEdge,
        Stratum::ExtremeMagnitudes,
        Stratum::Uncovered,
        Stratum::LongStop,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stratum::Region => "region",
            Stratum::RegionBoundary => "region-boundary",
            Stratum::OutsideRegion => "outside-region",
            Stratum::KnifeEdge => "knife-edge",
            Stratum::GridLimit => "grid-limit",
            Stratum::MovingAway => "moving-away",
            Stratum::AlphaHEdge => "alpha-h-edge",
            Stratum::ExtremeMagnitudes => "extreme-magnitudes",
            Stratum::Uncovered => "uncovered",
            Stratum::LongStop => "long-stop",
        }
    }
}

/// The law's parameters and one state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    pub stratum: Stratum,
    pub alpha: f64,
    pub period: f64,
    /// `f64::INFINITY` for no bound.
    pub bound: f64,
    pub e: f64,
    pub de: f64,
    /// The arrival box, `position_tolerance` (absolute); 0 for none.
    pub tolerance: f64,
}

/// How wide the sampled ranges are. Full runs need short runs: `α h ≥ 1e-2` and stops of
/// at most 1e3 periods keep each below about 10⁴ periods.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ranges {
    pub alpha_period: (f64, f64),
    pub max_braking_periods: f64,
    pub min_bound_ratio: f64,
    /// The braking periods of the long-stop stratum.
    pub long_stop: (f64, f64),
}

impl Ranges {
    /// One-period cases: the whole range.
    pub const CASES: Ranges = Ranges {
        alpha_period: (1e-4, 1.0),
        max_braking_periods: 1e4,
        min_bound_ratio: 1e-6,
        long_stop: (1e4, 1e6),
    };
    /// Full runs.
    pub const RUNS: Ranges = Ranges {
        alpha_period: (1e-2, 1.0),
        max_braking_periods: 1e3,
        min_bound_ratio: 1e-4,
        long_stop: (1e4, 1e5),
    };
}

/// Log-uniform in `[lo, hi]`.
fn log_uniform(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    (lo.ln() + u.unit() * (hi.ln() - lo.ln())).exp()
}

/// `1 ± δ` with `δ` log-uniform in `[lo, hi]`, either side.
fn near_one(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    let d = log_uniform(u, lo, hi);
    if u.unit() < 0.5 {
        1.0 + d
    } else {
        1.0 - d
    }
}

fn sign(u: &mut impl Unit) -> f64 {
    if u.unit() < 0.5 {
        -1.0
    } else {
        1.0
    }
}

/// The common draws: `α h`, the period, a length scale and whether there is a bound.
struct Scales {
    alpha_period: f64,
    period: f64,
    length: f64,
    bounded: bool,
}

impl Scales {
    fn draw(u: &mut impl Unit, ranges: &Ranges, stratum: Stratum) -> Self {
        let alpha_period = if stratum == Stratum::AlphaHEdge {
            if u.unit() < 0.5 {
                1.0
            } else {
                1.0 - log_uniform(u, 1e-12, 0.1)
            }
        } else {
            log_uniform(u, ranges.alpha_period.0, ranges.alpha_period.1)
        };
        let (period, length) = if stratum == Stratum::ExtremeMagnitudes {
            (log_uniform(u, 1e-9, 1e3), log_uniform(u, 1e-150, 1e150))
        } else {
            (log_uniform(u, 1e-5, 1e-1), log_uniform(u, 1e-6, 1e6))
        };
        Self {
            alpha_period,
            period,
            length,
            bounded: u.unit() < 0.75,
        }
    }

    /// An approaching state: the speed in periods of full braking (ignored without a
    /// bound) and `μ = |e| / D`.
    fn approach(&self, stratum: Stratum, u: &mut impl Unit, n: f64, mu: f64) -> Case {
        let (h, len) = (self.period, self.length);
        let (bound, speed) = if self.bounded {
            // |e| = μ D(N A h) = μ A h² d(N), with d(N) = N²/2 + f(1 − f)/2.
            let bound = len / (h * h * mu * unit_grid_limit(n));
            (bound, n * bound * h)
        } else {
            (f64::INFINITY, 2.0 * len / (mu * h))
        };
        let side = sign(u);
        self.case(stratum, bound, side * len, -side * speed)
    }

    /// A case with these scales' gain and period.
    fn case(&self, stratum: Stratum, bound: f64, e: f64, de: f64) -> Case {
        Case {
            stratum,
            alpha: self.alpha_period / self.period,
            period: self.period,
            bound,
            e,
            de,
            tolerance: 0.0,
        }
    }

    /// `μ` at the region's boundary: the region is `|ė| h / |e| > α h / 2`.
    fn region_mu(&self, n: f64) -> f64 {
        if self.bounded {
            2.0 * n / (self.alpha_period * unit_grid_limit(n))
        } else {
            4.0 / self.alpha_period
        }
    }

    /// A braking speed, in periods at the bound, below `max`.
    fn braking_periods(u: &mut impl Unit, max: f64) -> f64 {
        log_uniform(u, 1e-6, max)
    }
}

/// `D / (A h²)` at the speed `N A h`.
fn unit_grid_limit(n: f64) -> f64 {
    grid_limit(n, 1.0, 1.0)
}

/// Draws one case of `stratum`.
pub fn draw(stratum: Stratum, u: &mut impl Unit, ranges: &Ranges) -> Case {
    let scales = Scales::draw(u, ranges, stratum);
    let nmax = ranges.max_braking_periods;
    match stratum {
        Stratum::Region => {
            // The region and S overlap for speeds below about 4 / (α h) periods.
            let n = Scales::braking_periods(u, (4.0 / scales.alpha_period).min(nmax));
            let mu = log_uniform(u, 1.0, scales.region_mu(n).max(1.0));
            scales.approach(stratum, u, n, mu)
        }
        Stratum::RegionBoundary => {
            let n = Scales::braking_periods(u, (4.0 / scales.alpha_period).min(nmax));
            let edge = if u.unit() < 0.1 {
                1.0
            } else {
                near_one(u, 1e-14, 1e-3)
            };
            let mu = (scales.region_mu(n) * edge).max(1.0);
            scales.approach(stratum, u, n, mu)
        }
        Stratum::OutsideRegion => {
            // Speeds that leave room above the boundary of S for A h² / |e| ≥ its least.
            let n =
                Scales::braking_periods(u, nmax.min(0.5 * (2.0 / ranges.min_bound_ratio).sqrt()));
            let lo = scales.region_mu(n).max(1.0);
            // Up to 1e6 times the room of the region's boundary, and A h² / |e| ≥ its least.
            let loosest = 1.0 / (unit_grid_limit(n) * ranges.min_bound_ratio);
            let hi = if scales.bounded {
                (1e6 * lo).min(loosest)
            } else {
                1e6 * lo
            };
            let mu = log_uniform(u, lo, hi.max(lo));
            scales.approach(stratum, u, n, mu)
        }
        Stratum::KnifeEdge => knife_edge(&scales, u, ranges),
        Stratum::GridLimit | Stratum::Uncovered => {
            let n = if u.unit() < 0.5 {
                // At a kink of D: a whole number of periods of full braking.
                let whole = log_uniform(u, 1.0, nmax).round();
                whole * near_one(u, 1e-14, 1e-6)
            } else {
                Scales::braking_periods(u, nmax)
            };
            let mu = if stratum == Stratum::GridLimit {
                near_one(u, 1e-12, 1e-3)
            } else {
                1.0 - log_uniform(u, 1e-12, 1.0 - 1e-6)
            };
            scales.approach(stratum, u, n, mu)
        }
        Stratum::MovingAway => moving_away(&scales, u, ranges),
        Stratum::LongStop => {
            let bounded = Scales {
                bounded: true,
                ..scales
            };
            let n = log_uniform(u, ranges.long_stop.0, ranges.long_stop.1);
            let mu = near_one(u, 1e-16, 1e-12);
            bounded.approach(stratum, u, n, mu)
        }
        Stratum::AlphaHEdge | Stratum::ExtremeMagnitudes => {
            // The hard states again, at the edge of α h or of the number range.
            let inner = [
                Stratum::Region,
                Stratum::RegionBoundary,
                Stratum::KnifeEdge,
                Stratum::GridLimit,
                Stratum::MovingAway,
            ];
            let pick = inner[((u.unit() * inner.len() as f64) as usize).min(inner.len() - 1)];
            let case = draw_with(pick, scales, u, ranges);
            Case { stratum, ..case }
        }
    }
}

/// `draw` with the scales already drawn (for the edge strata).
fn draw_with(stratum: Stratum, scales: Scales, u: &mut impl Unit, ranges: &Ranges) -> Case {
    let nmax = ranges.max_braking_periods;
    match stratum {
        Stratum::KnifeEdge => knife_edge(&scales, u, ranges),
        Stratum::MovingAway => moving_away(&scales, u, ranges),
        Stratum::GridLimit => {
            let n = Scales::braking_periods(u, nmax);
            let mu = near_one(u, 1e-12, 1e-3);
            scales.approach(stratum, u, n, mu)
        }
        _ => {
            let n = Scales::braking_periods(u, (4.0 / scales.alpha_period).min(nmax));
            let top = scales.region_mu(n).max(1.0);
            let mu = if stratum == Stratum::RegionBoundary {
                (top * near_one(u, 1e-14, 1e-3)).max(1.0)
            } else {
                log_uniform(u, 1.0, top)
            };
            scales.approach(stratum, u, n, mu)
        }
    }
}

/// CEA's stop time `T = −2e/ė = k (1 ± δ) h` for a whole `k` inside the region
/// (`k < 4 / α h`), with a bound loose enough to keep the state in `S`.
fn knife_edge(scales: &Scales, u: &mut impl Unit, ranges: &Ranges) -> Case {
    let h = scales.period;
    let kmax = (4.0 / scales.alpha_period).min(ranges.max_braking_periods);
    let k = log_uniform(u, 1.0, kmax.max(1.0)).floor().max(1.0);
    let d = log_uniform(u, 1e-14, 1e-6);
    let stop_periods = if k == 1.0 || u.unit() < 0.5 {
        k * (1.0 + d)
    } else {
        k * (1.0 - d)
    };
    let len = scales.length;
    let speed = 2.0 * len / (stop_periods * h);
    // In S when A ≥ about v²/2|e| (plus the grid's correction): try a few bounds above
    // that, else none.
    let mut bound = f64::INFINITY;
    if scales.bounded {
        let least = speed * speed / (2.0 * len);
        for _ in 0..4 {
            let b = least * log_uniform(u, 1.0, 1e6);
            if len >= grid_limit(speed, b, h) {
                bound = b;
                break;
            }
        }
    }
    let side = sign(u);
    scales.case(Stratum::KnifeEdge, bound, side * len, -side * speed)
}

/// Moving away (`e ė > 0`), at rest, or at zero with a rate.
fn moving_away(scales: &Scales, u: &mut impl Unit, ranges: &Ranges) -> Case {
    let (h, len) = (scales.period, scales.length);
    let bound = if scales.bounded {
        len * log_uniform(u, ranges.min_bound_ratio, 1e3) / (h * h)
    } else {
        f64::INFINITY
    };
    // At most as fast as the longest braking the ranges allow.
    let speed = (len * log_uniform(u, 1e-6, 1e3) / h).min(ranges.max_braking_periods * bound * h);
    let (e, de) = match (u.unit() * 8.0) as u32 {
        0 => (0.0, speed),
        1 => (len, 0.0),
        _ => (len, speed),
    };
    let side = sign(u);
    scales.case(Stratum::MovingAway, bound, side * e, side * de)
}
