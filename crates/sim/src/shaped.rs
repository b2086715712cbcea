//! A step reference shaped by Ruckig: time-optimal, jerk-limited motions towards held
//! targets, computed once when the trajectory is built.

use crate::trajectory::{Interpolation, Trajectory, TrajectoryError, Waypoints};
use oaca_controller::LengthError;
use rsruckig::error::ThrowErrorHandler;
use rsruckig::input_parameter::InputParameter;
use rsruckig::result::RuckigResult;
use rsruckig::ruckig::Ruckig;
use rsruckig::util::integrate;

/// Per-axis kinematic limits of a shaped reference: `|v| ≤ velocity`, `|a| ≤
/// acceleration`, `|j| ≤ jerk`, each finite and positive.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionLimits {
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    pub jerk: Vec<f64>,
}

impl MotionLimits {
    /// The limits by the names of the config's keys, for errors.
    fn named(&self) -> [(&'static str, &[f64]); 3] {
        [
            ("max_velocity", &self.velocity),
            ("max_acceleration", &self.acceleration),
            ("max_jerk", &self.jerk),
        ]
    }

    fn check(&self, dim: usize) -> Result<(), TrajectoryError> {
        for (what, values) in self.named() {
            LengthError::check(what, values.len(), dim)?;
            if let Some(axis) = values.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(TrajectoryError::Limit {
                    what,
                    axis,
                    value: values[axis],
                });
            }
        }
        Ok(())
    }
}

/// One Ruckig motion: from the shaped reference's state at its start to its point at rest.
#[derive(Clone, Debug)]
struct Motion {
    trajectory: rsruckig::trajectory::Trajectory<0>,
    duration: f64,
}

/// A step reference shaped by Ruckig ([`rsruckig`], a Rust port of Ruckig).
///
/// The targets are points held from their times, as [`Interpolation::Hold`] has them.
/// Before the first time, and up to the second, the first point holds at rest. At each
/// later point's time `t_k` the target jumps to point `k`, and the reference follows
/// Ruckig's time-optimal, jerk-limited motion from its own state at `t_k` (position,
/// velocity and acceleration, so it stays continuous in all three even when the motion
/// before has not arrived) to point `k` at rest, every axis time-synchronised (Ruckig's
/// default) and within the [`MotionLimits`]. Once a motion has arrived, the point holds
/// exactly, at rest (Ruckig's own final state is within 1e-8 of it, so this moves the
/// reference by at most that).
///
/// Every motion is computed by [`Shaped::new`]; [`Trajectory::sample`] only evaluates
/// them and does not allocate. [`Trajectory::target`] is the held point (the raw target)
/// and [`Trajectory::discontinuities`] are the times it jumps, so metrics measure against
/// what was asked for rather than against the shaped reference.
#[derive(Clone, Debug)]
pub struct Shaped {
    targets: Waypoints,
    limits: MotionLimits,
    /// `motions[k - 1]` runs from `times[k]` towards point `k`.
    motions: Vec<Motion>,
}

impl Shaped {
    /// `points` holds one row of `dim` values per time, as [`Waypoints::new`] takes them
    /// (and checks them); `limits` holds `dim` values each. A motion Ruckig cannot
    /// compute is an error ([`TrajectoryError::Ruckig`]), never a panic.
    pub fn new(
        times: Vec<f64>,
        points: Vec<f64>,
        dim: usize,
        limits: MotionLimits,
    ) -> Result<Self, TrajectoryError> {
        let targets = Waypoints::new(times, points, dim, Interpolation::Hold)?;
        limits.check(dim)?;
        let mut shaped = Self {
            targets,
            limits,
            motions: Vec::new(),
        };
        let mut ruckig = Ruckig::<0, ThrowErrorHandler>::new(Some(dim), 1e-3);
        let mut input = InputParameter::<0>::new(Some(dim));
        for i in 0..dim {
            input.max_velocity[i] = shaped.limits.velocity[i];
            input.max_acceleration[i] = shaped.limits.acceleration[i];
            input.max_jerk[i] = shaped.limits.jerk[i];
        }
        let (mut p, mut v, mut a) = (vec![0.0; dim], vec![0.0; dim], vec![0.0; dim]);
        for k in 1..shaped.targets.times().len() {
            // The motion towards point k - 1 (or the first point held) gives the state
            // at t_k.
            let t = shaped.targets.times()[k];
            shaped.segment(k - 1, t, &mut p, &mut v, &mut a);
            for i in 0..dim {
                input.current_position[i] = p[i];
                input.current_velocity[i] = v[i];
                input.current_acceleration[i] = a[i];
                input.target_position[i] = shaped.targets.point(k)[i];
            }
            let motion =
                calculate(&mut ruckig, &input).map_err(|message| TrajectoryError::Ruckig {
                    point: k + 1,
                    message,
                })?;
            shaped.motions.push(motion);
        }
        Ok(shaped)
    }

    /// The limits the reference keeps.
    pub fn limits(&self) -> &MotionLimits {
        &self.limits
    }

    /// How long the motion towards point `k` (0-based, from its time on) takes to arrive:
    /// `None` for the first point, which holds from the start, or past the last.
    pub fn duration(&self, k: usize) -> Option<f64> {
        Some(self.motions.get(k.checked_sub(1)?)?.duration)
    }

    /// The reference at `t` on the stretch that starts at point `k`'s time: the first
    /// point held for `k = 0`, else the motion towards point `k`, and that point held
    /// exactly once it has arrived.
    fn segment(&self, k: usize, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        let since = t - self.targets.times()[k];
        let motion = match k.checked_sub(1).and_then(|m| self.motions.get(m)) {
            Some(m) if since < m.duration => m,
            _ => {
                pos.copy_from_slice(self.targets.point(k));
                vel.fill(0.0);
                acc.fill(0.0);
                return;
            }
        };
        let mut section = 0;
        motion
            .trajectory
            .state_to_integrate_from(since, &mut section, |i, dt, p, v, a, j| {
                (pos[i], vel[i], acc[i]) = integrate(dt, p, v, a, j);
            });
    }
}

/// One Ruckig calculation, its failure as a message. rsruckig's root finder sorts with
/// `partial_cmp().unwrap()`: a NaN from extreme (finite) values would panic there, so a
/// panic is caught and reported as well.
fn calculate(
    ruckig: &mut Ruckig<0, ThrowErrorHandler>,
    input: &InputParameter<0>,
) -> Result<Motion, String> {
    let dim = input.degrees_of_freedom;
    let mut trajectory = rsruckig::trajectory::Trajectory::<0>::new(Some(dim));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        ruckig.calculate(input, &mut trajectory)
    }));
    match result {
        Ok(Ok(RuckigResult::Working)) => {}
        Ok(Ok(other)) => return Err(format!("{other:?}")),
        // The message's first line: the rest lists every input, in full.
        Ok(Err(e)) => {
            let message = e.to_string();
            let first = message.lines().next().unwrap_or_default();
            return Err(first
                .trim_end()
                .trim_end_matches("input:")
                .trim_end()
                .to_string());
        }
        Err(_) => return Err("the calculation failed (a panic in rsruckig)".to_string()),
    }
    let duration = trajectory.get_duration();
    if !duration.is_finite() {
        return Err(format!("the motion's duration is {duration}"));
    }
    Ok(Motion {
        trajectory,
        duration,
    })
}

impl Trajectory for Shaped {
    fn dim(&self) -> usize {
        self.targets.dim()
    }

    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        // The point whose time is the last at or before t (the first before it).
        let k = self.targets.times().partition_point(|&ti| ti <= t).max(1) - 1;
        self.segment(k, t, pos, vel, acc);
    }

    fn target(&self, t: f64, pos: &mut [f64]) -> bool {
        pos.copy_from_slice(self.targets.held(t));
        true
    }

    fn discontinuities(&self) -> &[f64] {
        self.targets.discontinuities()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits(v: &[f64], a: &[f64], j: &[f64]) -> MotionLimits {
        MotionLimits {
            velocity: v.to_vec(),
            acceleration: a.to_vec(),
            jerk: j.to_vec(),
        }
    }

    #[test]
    fn a_long_rest_to_rest_move_takes_the_closed_form_time_and_arrives_at_rest() {
        // Reaches a_max (v ≥ a²/j = 0.8) and v_max (d ≥ v (v/a + a/j) = 1.4): the
        // duration is d/v + v/a + a/j.
        let (d, v, a, j) = (10.0, 2.0, 4.0, 20.0);
        let s = Shaped::new(
            vec![0.0, 1.0],
            vec![0.5, 0.5 + d],
            1,
            limits(&[v], &[a], &[j]),
        )
        .unwrap();
        let duration = d / v + v / a + a / j;
        assert!(
            (s.duration(1).unwrap() - duration).abs() < 1e-9,
            "{:?} against {duration}",
            s.duration(1)
        );
        assert_eq!(s.duration(0), None);
        assert_eq!(s.duration(2), None);
        let (mut p, mut dp, mut ddp) = ([0.0], [0.0], [0.0]);
        // Cruising at v_max half-way.
        s.sample(1.0 + duration / 2.0, &mut p, &mut dp, &mut ddp);
        assert!(
            (dp[0] - v).abs() < 1e-9 && ddp[0].abs() < 1e-9,
            "{dp:?} {ddp:?}"
        );
        assert!((p[0] - (0.5 + d / 2.0)).abs() < 1e-9, "{p:?}");
        // Just before the end: nearly there, nearly at rest.
        s.sample(1.0 + duration - 1e-6, &mut p, &mut dp, &mut ddp);
        assert!((p[0] - (0.5 + d)).abs() < 1e-9 && dp[0].abs() < 1e-9 && ddp[0].abs() < 1e-4);
        for t in [1.0 + duration, 1.0 + duration + 0.3, 1e3] {
            s.sample(t, &mut p, &mut dp, &mut ddp);
            assert_eq!((p, dp, ddp), ([0.5 + d], [0.0], [0.0]), "t = {t}");
        }
    }

    #[test]
    fn bad_limits_and_points_are_errors() {
        let ok = limits(&[1.0, 1.0], &[1.0, 1.0], &[1.0, 1.0]);
        let new = |l: MotionLimits| Shaped::new(vec![0.0, 1.0], vec![0.0; 4], 2, l);
        assert!(new(ok.clone()).is_ok());
        let mut bad = ok.clone();
        bad.jerk[1] = -2.0;
        assert_eq!(
            new(bad).unwrap_err(),
            TrajectoryError::Limit {
                what: "max_jerk",
                axis: 1,
                value: -2.0
            }
        );
        let mut bad = ok.clone();
        bad.velocity[0] = f64::INFINITY;
        assert!(matches!(
            new(bad),
            Err(TrajectoryError::Limit {
                what: "max_velocity",
                axis: 0,
                ..
            })
        ));
        let mut bad = ok.clone();
        bad.acceleration.push(1.0);
        assert_eq!(
            new(bad).unwrap_err(),
            TrajectoryError::Length(LengthError {
                what: "max_acceleration",
                expected: 2,
                got: 3
            })
        );
        assert_eq!(
            Shaped::new(vec![1.0, 0.5], vec![0.0; 4], 2, ok.clone()).unwrap_err(),
            TrajectoryError::NotIncreasing {
                point: 2,
                time: 0.5,
                before: 1.0
            }
        );
        assert_eq!(
            Shaped::new(vec![], vec![], 2, ok).unwrap_err(),
            TrajectoryError::NoPoints
        );
    }

    #[test]
    fn a_move_ruckig_cannot_compute_is_an_error_not_a_panic() {
        // Positive limits, but too small for Ruckig's first step.
        let l = limits(&[1.0, 1e-300], &[1.0, 1.0], &[1.0, 1.0]);
        let e = Shaped::new(
            vec![0.0, 1.0, 2.0],
            vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0],
            2,
            l,
        )
        .unwrap_err();
        assert_eq!(
            e,
            TrajectoryError::Ruckig {
                point: 3,
                message: "Calculator error: error in step 1, dof: 1".to_string()
            }
        );
    }
}
