//! Limits in discrete time: what one period may command (`AccelRange`), and the joint
//! accelerations that keep a joint able to stop before its position limits within its
//! velocity limit (`JointRange`, `docs/guarantee.md` §11).
//!
//! A joint's position limit is the same kind of constraint as OACA's target: a one-sided
//! bound that a held-acceleration stop must not cross, at the samples or inside the
//! periods. The grid limit `D` of module `grid` answers both.

use crate::grid::{Grid, GridStop};
use crate::oaca::{check_disturbance, check_margin, check_period, Param, ParamError};

/// The accelerations one period may command, `lower ≤ a ≤ upper`: from torque limits at
/// the current state, say. Not necessarily around zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AccelRange {
    pub lower: f64,
    pub upper: f64,
}

impl AccelRange {
    pub const UNBOUNDED: AccelRange = AccelRange {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
    };

    /// `a` moved into the reach (to `upper` if the reach is empty).
    pub fn clamp(&self, a: f64) -> f64 {
        a.max(self.lower).min(self.upper)
    }

    /// The reach of `−a`: an error acceleration `ë = ẍ_d − ẍ` when `self` bounds `ẍ`,
    /// offset by the reference's `ẍ_d`.
    pub fn mirrored(&self, offset: f64) -> AccelRange {
        AccelRange {
            lower: offset - self.upper,
            upper: offset - self.lower,
        }
    }
}

/// A joint's position range `[lower, upper]` and speed limit, for period `h`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointRange {
    lower: f64,
    upper: f64,
    velocity: f64,
    period: f64,
    margin: f64,
    disturbance: f64,
}

impl JointRange {
    /// Infinite values mean no limit. `margin` is the share of the braking reach held back
    /// as in [`Oaca::with_margin`](crate::Oaca::with_margin).
    pub fn new(
        lower: f64,
        upper: f64,
        velocity: f64,
        period: f64,
        margin: f64,
    ) -> Result<Self, ParamError> {
        if lower.is_nan() || upper.is_nan() || lower >= upper {
            return Err(ParamError {
                param: Param::Position,
                reason: "needs lower < upper",
            });
        }
        if velocity.is_nan() || velocity <= 0.0 {
            return Err(ParamError {
                param: Param::Velocity,
                reason: "must be positive (or infinite)",
            });
        }
        check_period(period)?;
        check_margin(margin)?;
        Ok(Self {
            lower,
            upper,
            velocity,
            period,
            margin,
            disturbance: 0.0,
        })
    }

    /// Keeps the range and the speed limit for a joint whose acceleration is the command
    /// plus any `w` with `|w(t)| ≤ δ`, inside periods too, as
    /// [`Oaca::with_disturbance`](crate::Oaca::with_disturbance) does for the target. A limit
    /// needs no band: a joint may be pushed back from it. The worst `w` pushes towards the
    /// limit the whole period (it gives the farthest position at every instant at once), so
    /// a stop is planned with the braking a full command is sure of, `(1 − m) brake − δ`, and
    /// asks `δ` more; the speed limit is kept `δ h` inside.
    pub fn with_disturbance(mut self, disturbance: f64) -> Result<Self, ParamError> {
        check_disturbance(disturbance)?;
        self.disturbance = disturbance;
        Ok(self)
    }

    pub fn lower(&self) -> f64 {
        self.lower
    }

    pub fn upper(&self) -> f64 {
        self.upper
    }

    pub fn velocity(&self) -> f64 {
        self.velocity
    }

    /// Whether the joint at `(q, q̇)` can still stop within its position limits and its
    /// speed limit, braking with at most what `reach` allows (rounding forgiven).
    pub fn is_viable(&self, q: f64, dq: f64, reach: AccelRange) -> bool {
        let v = self.velocity * (1.0 + 4.0 * f64::EPSILON);
        dq.abs() <= v
            && self.toward_upper(q, dq, reach, 0.0).is_some()
            && self.toward_lower(q, dq, reach, 0.0).is_some()
    }

    /// The accelerations to hold over the coming period, within `reach`, that keep the
    /// joint viable: at the next sample, and inside the period (the grid limit covers the
    /// parabola), it can still stop before either position limit, and its speed is within
    /// the limit. Where no acceleration in `reach` does, the hardest braking in `reach`
    /// toward the limit at risk, which crosses it by the least amount.
    pub fn viable(&self, q: f64, dq: f64, reach: AccelRange) -> AccelRange {
        let h = self.period;
        // The speed limit at the next sample (the speed is linear inside the period).
        let (slowest, fastest) = if self.disturbance > 0.0 {
            let d = self.disturbance;
            ((-self.velocity - dq) / h + d, (self.velocity - dq) / h - d)
        } else {
            ((-self.velocity - dq) / h, (self.velocity - dq) / h)
        };
        let upper = self.margin_first(|held| self.toward_upper(q, dq, reach, held));
        let lower = self.margin_first(|held| self.toward_lower(q, dq, reach, held));
        // Past the point of no return on a side: brake as hard as the reach allows
        // without turning back, which crosses by the least amount.
        // (Against the worst push, which rounding along a long stop can leave no room for.)
        let stop = -dq / h;
        let d = self.disturbance;
        let (stop_up, stop_down) = if d > 0.0 {
            (stop - d, stop + d)
        } else {
            (stop, stop)
        };
        let hi = upper.unwrap_or(reach.lower.max(stop_up)).min(fastest);
        let lo = lower.unwrap_or(reach.upper.min(stop_down)).max(slowest);
        // Both sides at risk at once (a state no viable past leads to): the upper's.
        let lo = lo.min(hi);
        if hi < reach.lower {
            AccelRange {
                lower: reach.lower,
                upper: reach.lower,
            }
        } else if lo > reach.upper {
            AccelRange {
                lower: reach.upper,
                upper: reach.upper,
            }
        } else {
            AccelRange {
                lower: lo.max(reach.lower),
                upper: hi.min(reach.upper),
            }
        }
    }

    /// The bound planned with the margin, or without it where the margin leaves no room.
    fn margin_first(&self, side: impl Fn(f64) -> Option<f64>) -> Option<f64> {
        side(self.margin).or_else(|| (self.margin > 0.0).then(|| side(0.0))?)
    }

    /// The largest acceleration that leaves room to stop before `upper`, braking with
    /// `−reach.lower` less the share `held`; `None` if that needs more than the reach.
    fn toward_upper(&self, q: f64, dq: f64, reach: AccelRange, held: f64) -> Option<f64> {
        if self.upper == f64::INFINITY {
            return Some(f64::INFINITY);
        }
        // Seen as an error `d = upper − q ≥ 0` that an approach brings to zero.
        self.least_braking(self.upper - q, -dq, -reach.lower, held)
            .map(|a| -a)
    }

    /// The smallest acceleration that leaves room to stop before `lower`.
    fn toward_lower(&self, q: f64, dq: f64, reach: AccelRange, held: f64) -> Option<f64> {
        if self.lower == f64::NEG_INFINITY {
            return Some(f64::NEG_INFINITY);
        }
        self.least_braking(q - self.lower, dq, reach.upper, held)
    }

    /// For a limit at distance `d` approached at the rate `−ḋ`: the least braking that
    /// keeps room, planned with `1 − held` of `brake`, if `brake` allows it.
    fn least_braking(&self, d: f64, dd: f64, brake: f64, held: f64) -> Option<f64> {
        let planned = (1.0 - held) * brake.max(0.0);
        if self.disturbance > 0.0 {
            // Planned with what a full command is sure of against the worst push.
            let (w, sure) = (self.disturbance, planned - self.disturbance);
            if sure <= 0.0 {
                return None;
            }
            let least = Grid::Exact(GridStop::new(self.period, sure)).least_braking(d, dd)?;
            return (least.tolerant + w <= brake).then_some(least.strict + w);
        }
        let least = Grid::Exact(GridStop::new(self.period, planned)).least_braking(d, dd)?;
        (least.tolerant <= brake).then_some(least.strict)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_joint_at_rest_inside_its_range_may_move_either_way() {
        let range = JointRange::new(-1.0, 1.0, 2.0, 1e-3, 0.0).unwrap();
        let reach = AccelRange {
            lower: -50.0,
            upper: 30.0,
        };
        assert_eq!(range.viable(0.0, 0.0, reach), reach);
        assert!(range.is_viable(0.0, 0.0, reach));
    }

    #[test]
    fn the_speed_limit_bounds_the_next_sample() {
        let range = JointRange::new(-10.0, 10.0, 2.0, 1e-3, 0.0).unwrap();
        let r = range.viable(0.0, 1.99, AccelRange::UNBOUNDED);
        assert!((r.upper - 10.0).abs() < 1e-9, "{r:?}");
        assert!((r.lower + 3990.0).abs() < 1e-9, "{r:?}");
    }

    #[test]
    fn near_the_upper_limit_the_joint_must_brake() {
        let (h, a) = (1e-3, 10.0);
        let range = JointRange::new(-1.0, 1.0, f64::INFINITY, h, 0.0).unwrap();
        let reach = AccelRange {
            lower: -a,
            upper: a,
        };
        // 1 rad/s toward the limit with exactly the room of a stop at the bound: braking
        // at the bound (to rounding).
        let dq = 1.0;
        let room = GridStop::new(h, a).distance(dq);
        let r = range.viable(1.0 - room, dq, reach);
        assert!((r.upper + a).abs() < 1e-6, "{r:?}");
        // Closer still: no acceleration in reach avoids the crossing; brake at the bound.
        let r = range.viable(1.0 - 0.5 * room, dq, reach);
        assert_eq!((r.lower, r.upper), (-a, -a));
        assert!(!range.is_viable(1.0 - 0.5 * room, dq, reach));
    }
}
