//! Reference trajectories: position, velocity and acceleration at any time.

use oaca_robot::{Elbow, TwoLinkArm};

pub use crate::shaped::{MotionLimits, Shaped};

/// A reference in some space, sampled at any time without allocating.
pub trait Trajectory: Send + Sync {
    fn dim(&self) -> usize;

    /// Writes the position, velocity and acceleration at time `t`.
    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]);

    /// The target at time `t`, for a reference shaped from targets it does not jump to
    /// ([`Shaped`]): writes it into `pos` and returns `true`. Metrics measure the errors
    /// against the target, not the shaped reference. The default (every reference that is
    /// its own target) writes nothing and returns `false`: the target is `sample`'s `pos`.
    /// The answer is the same at every `t`. Must not allocate.
    fn target(&self, _t: f64, _pos: &mut [f64]) -> bool {
        false
    }

    /// Times at which the position or velocity jumps (of the target, where it differs
    /// from the reference), in increasing order. Metrics measure overshoot separately on
    /// each stretch between them.
    fn discontinuities(&self) -> &[f64] {
        &[]
    }
}

/// A boxed trajectory is a trajectory, so experiments can choose one at run time.
impl<T: Trajectory + ?Sized> Trajectory for Box<T> {
    fn dim(&self) -> usize {
        (**self).dim()
    }

    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        (**self).sample(t, pos, vel, acc)
    }

    fn target(&self, t: f64, pos: &mut [f64]) -> bool {
        (**self).target(t, pos)
    }

    fn discontinuities(&self) -> &[f64] {
        (**self).discontinuities()
    }
}

/// An ellipse traced at constant angular rate: `c + u cos(ωt + φ) + v sin(ωt + φ)`.
/// A circle when `u` and `v` are orthogonal and equally long. Smooth (C^∞), with its
/// exact velocity and acceleration as feedforward.
#[derive(Clone, Debug)]
pub struct Ellipse {
    pub center: Vec<f64>,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Time for one lap (s).
    pub period: f64,
    /// Phase at t = 0 (rad).
    pub phase: f64,
}

impl Trajectory for Ellipse {
    fn dim(&self) -> usize {
        self.center.len()
    }

    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        let w = std::f64::consts::TAU / self.period;
        let (s, c) = (w * t + self.phase).sin_cos();
        for i in 0..self.center.len() {
            let (u, v) = (self.u[i], self.v[i]);
            pos[i] = self.center[i] + u * c + v * s;
            vel[i] = w * (-u * s + v * c);
            acc[i] = -w * w * (u * c + v * s);
        }
    }
}

/// A trajectory that cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("a waypoint trajectory needs at least one point")]
    NoPoints,
    #[error("{times} waypoint times but {values} values for dimension {dim}")]
    Values {
        times: usize,
        values: usize,
        dim: usize,
    },
    #[error("waypoint {point} has a non-finite time")]
    NonFiniteTime { point: usize },
    #[error("waypoint {point} has a non-finite value")]
    NonFiniteValue { point: usize },
    #[error("waypoint times must increase strictly: waypoint {point} at {time} follows {before}")]
    NotIncreasing {
        point: usize,
        time: f64,
        before: f64,
    },
    #[error("the two-link tip path must be 2-dimensional, got {0}")]
    TipDimension(usize),
    #[error("the tip path passes near the elbow singularity at t = {t} s")]
    NearSingularity { t: f64 },
    #[error("the tip path leaves the workspace at t = {t} s: ({x}, {y})")]
    OutOfReach { t: f64, x: f64, y: f64 },
    #[error(transparent)]
    Length(#[from] oaca_controller::LengthError),
    #[error("{what}[{axis}] must be finite and positive, got {value}")]
    Limit {
        what: &'static str,
        axis: usize,
        value: f64,
    },
    #[error("Ruckig cannot compute the motion to waypoint {point}: {message}")]
    Ruckig { point: usize, message: String },
}

/// How a waypoint trajectory moves between its points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Deserialize, serde::Serialize),
    serde(rename_all = "kebab-case")
)]
pub enum Interpolation {
    /// Jump to each point at its time and hold it: a step reference.
    Hold,
    /// Straight lines at constant speed: the velocity jumps at each point.
    Linear,
    /// Quintic rest-to-rest segments (zero velocity and acceleration at each point): C².
    Smooth,
}

/// Points reached at given times. Before the first time the first point holds, after the
/// last time the last point holds.
#[derive(Clone, Debug)]
pub struct Waypoints {
    times: Vec<f64>,
    points: Vec<f64>,
    dim: usize,
    interpolation: Interpolation,
    jumps: Vec<f64>,
}

impl Waypoints {
    /// `points` holds one row of `dim` values per time. Times must be finite and
    /// strictly increasing, values finite.
    pub fn new(
        times: Vec<f64>,
        points: Vec<f64>,
        dim: usize,
        interpolation: Interpolation,
    ) -> Result<Self, TrajectoryError> {
        if dim == 0 || times.is_empty() {
            return Err(TrajectoryError::NoPoints);
        }
        if points.len() != times.len() * dim {
            return Err(TrajectoryError::Values {
                times: times.len(),
                values: points.len(),
                dim,
            });
        }
        if let Some(i) = times.iter().position(|t| !t.is_finite()) {
            return Err(TrajectoryError::NonFiniteTime { point: i + 1 });
        }
        if let Some(i) = points.iter().position(|v| !v.is_finite()) {
            return Err(TrajectoryError::NonFiniteValue { point: i / dim + 1 });
        }
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(TrajectoryError::NotIncreasing {
                point: i + 2,
                time: times[i + 1],
                before: times[i],
            });
        }
        let jumps = match interpolation {
            Interpolation::Smooth => Vec::new(),
            Interpolation::Hold => times[1..].to_vec(),
            Interpolation::Linear => times.clone(),
        };
        Ok(Self {
            times,
            points,
            dim,
            interpolation,
            jumps,
        })
    }

    pub(crate) fn point(&self, i: usize) -> &[f64] {
        &self.points[i * self.dim..(i + 1) * self.dim]
    }

    pub(crate) fn times(&self) -> &[f64] {
        &self.times
    }

    /// The point held at `t` as [`Interpolation::Hold`] has it: the last whose time is at
    /// or before `t`, the first before it.
    pub(crate) fn held(&self, t: f64) -> &[f64] {
        self.point(self.times.partition_point(|&ti| ti <= t).max(1) - 1)
    }
}

impl Trajectory for Waypoints {
    fn dim(&self) -> usize {
        self.dim
    }

    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        vel.fill(0.0);
        acc.fill(0.0);
        // The segment [times[k], times[k+1]) that contains t, or a held end point.
        let next = self.times.partition_point(|&ti| ti <= t);
        if next == 0 || next == self.times.len() || self.interpolation == Interpolation::Hold {
            pos.copy_from_slice(self.point(next.max(1) - 1));
            return;
        }
        let (k, t0, t1) = (next - 1, self.times[next - 1], self.times[next]);
        let (a, b) = (self.point(k), self.point(k + 1));
        let span = t1 - t0;
        let s = (t - t0) / span;
        // Progress along the segment and its first two time derivatives.
        let (p, dp, ddp) = match self.interpolation {
            Interpolation::Linear => (s, 1.0 / span, 0.0),
            _ => {
                let (s2, s3) = (s * s, s * s * s);
                (
                    10.0 * s3 - 15.0 * s3 * s + 6.0 * s3 * s2,
                    (30.0 * s2 - 60.0 * s3 + 30.0 * s2 * s2) / span,
                    (60.0 * s - 180.0 * s2 + 120.0 * s3) / (span * span),
                )
            }
        };
        for i in 0..self.dim {
            let d = b[i] - a[i];
            pos[i] = a[i] + p * d;
            vel[i] = dp * d;
            acc[i] = ddp * d;
        }
    }

    fn discontinuities(&self) -> &[f64] {
        &self.jumps
    }
}

/// A tip path of the two-link arm turned into a joint reference by analytic inverse
/// kinematics: `q̇ = J⁻¹ ẋ` and `q̈ = J⁻¹ (ẍ - J̇ q̇)`.
pub struct TwoLinkJointPath<T: Trajectory> {
    pub tip: T,
    pub arm: TwoLinkArm,
    pub elbow: Elbow,
}

impl<T: Trajectory> TwoLinkJointPath<T> {
    /// Checks that the tip path stays reachable and away from the elbow singularity
    /// (|sin θ2| ≥ 0.05), sampling it every `dt` up to `t_end`.
    pub fn new(
        tip: T,
        arm: TwoLinkArm,
        elbow: Elbow,
        t_end: f64,
        dt: f64,
    ) -> Result<Self, TrajectoryError> {
        if tip.dim() != 2 {
            return Err(TrajectoryError::TipDimension(tip.dim()));
        }
        let path = Self { tip, arm, elbow };
        let (mut p, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        let steps = (t_end / dt).ceil() as usize;
        for k in 0..=steps {
            let t = k as f64 * dt;
            path.tip.sample(t, &mut p, &mut v, &mut a);
            match path.arm.inverse_kinematics(p[0], p[1], elbow) {
                Some(q) if q[1].sin().abs() >= 0.05 => {}
                Some(_) => return Err(TrajectoryError::NearSingularity { t }),
                None => {
                    return Err(TrajectoryError::OutOfReach {
                        t,
                        x: p[0],
                        y: p[1],
                    })
                }
            }
        }
        Ok(path)
    }
}

impl<T: Trajectory> Trajectory for TwoLinkJointPath<T> {
    fn dim(&self) -> usize {
        2
    }

    fn sample(&self, t: f64, pos: &mut [f64], vel: &mut [f64], acc: &mut [f64]) {
        let (mut p, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
        self.tip.sample(t, &mut p, &mut v, &mut a);
        let q = self
            .arm
            .inverse_kinematics(p[0], p[1], self.elbow)
            .unwrap_or([f64::NAN; 2]);
        // A NaN here (an unreachable point) stops the simulation with a clear error.
        let j_inv = self
            .arm
            .jacobian(&q)
            .try_inverse()
            .unwrap_or(nalgebra::Matrix2::from_element(f64::NAN));
        let dq = j_inv * nalgebra::Vector2::new(v[0], v[1]);
        let ddq = j_inv
            * (nalgebra::Vector2::new(a[0], a[1]) - self.arm.jacobian_dot_v(&q, dq.as_slice()));
        pos.copy_from_slice(&q);
        vel.copy_from_slice(dq.as_slice());
        acc.copy_from_slice(ddq.as_slice());
    }

    /// The tip's target, where it has one, in joint space by the same inverse kinematics.
    fn target(&self, t: f64, pos: &mut [f64]) -> bool {
        let mut x = [0.0; 2];
        if !self.tip.target(t, &mut x) {
            return false;
        }
        let q = self
            .arm
            .inverse_kinematics(x[0], x[1], self.elbow)
            .unwrap_or([f64::NAN; 2]);
        pos.copy_from_slice(&q);
        true
    }

    fn discontinuities(&self) -> &[f64] {
        self.tip.discontinuities()
    }
}
