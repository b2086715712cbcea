//! Every sample of a run, stored flat (row-major) for cache-friendly metrics and CSV.

use crate::plant::State;
use crate::watch::Violation;
use oaca_control::Law;
use oaca_controller::{Limits, Space};
use oaca_robot::Robot;

/// The samples of one run. Row `k` is the state at `t[k]`, the reference there, and the
/// torque held over the period that starts at `t[k]` (with the law chosen per axis).
#[derive(Clone, Debug)]
pub struct Record {
    pub joint_names: Vec<String>,
    pub dof: usize,
    pub task_dim: usize,
    pub space: Space,
    pub period: f64,
    pub t: Vec<f64>,
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    /// Joint reference; NaN where the run's reference is in task space and no inverse
    /// kinematics was given.
    pub q_ref: Vec<f64>,
    pub x: Vec<f64>,
    pub x_ref: Vec<f64>,
    /// The target the reference was shaped from ([`Trajectory::target`]), kept only where
    /// it differs from the reference; `None` where the reference is its own target.
    ///
    /// [`Trajectory::target`]: crate::Trajectory::target
    pub target: Option<Target>,
    /// The torque applied: the command clipped to the torque limits.
    pub tau: Vec<f64>,
    /// The controller's command, before the plant clips it.
    pub tau_cmd: Vec<f64>,
    /// One law per axis of the controller's space.
    pub laws: Vec<Law>,
    /// Times at which the reference jumps.
    pub discontinuities: Vec<f64>,
    /// The limits the run had.
    pub limits: Limits,
    /// Every stretch a joint spent beyond a position or velocity limit.
    pub violations: Vec<Violation>,
    /// Per joint, how far a joint-space reference went beyond the position limits before
    /// it was clamped to them (0: never).
    pub reference_beyond: Vec<f64>,
}

/// The target of a shaped reference at every sample, as `q_ref` and `x_ref` hold the
/// reference: in joint space (NaN where the run is in task space and no inverse kinematics
/// was given) and the tool point. A joint-space target is clamped to the position limits
/// like the reference.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub q: Vec<f64>,
    pub x: Vec<f64>,
}

impl Record {
    pub(crate) fn with_capacity(
        joint_names: Vec<String>,
        task_dim: usize,
        space: Space,
        period: f64,
        samples: usize,
        shaped: bool,
        limits: Limits,
    ) -> Self {
        let dof = joint_names.len();
        let axes = match space {
            Space::Joint => dof,
            Space::Task => task_dim,
        };
        Self {
            joint_names,
            dof,
            task_dim,
            space,
            period,
            t: Vec::with_capacity(samples),
            q: Vec::with_capacity(samples * dof),
            dq: Vec::with_capacity(samples * dof),
            q_ref: Vec::with_capacity(samples * dof),
            x: Vec::with_capacity(samples * task_dim),
            x_ref: Vec::with_capacity(samples * task_dim),
            target: shaped.then(|| Target {
                q: Vec::with_capacity(samples * dof),
                x: Vec::with_capacity(samples * task_dim),
            }),
            tau: Vec::with_capacity(samples * dof),
            tau_cmd: Vec::with_capacity(samples * dof),
            laws: Vec::with_capacity(samples * axes),
            discontinuities: Vec::new(),
            limits,
            violations: Vec::new(),
            reference_beyond: vec![0.0; dof],
        }
    }

    /// The values one sample holds: `t`, `q`, `q̇`, `q_ref`, `τ`, `τ_cmd`, `x`, `x_ref`
    /// and one law per axis.
    pub fn width(dof: usize, task_dim: usize, axes: usize) -> usize {
        1 + 5 * dof + 2 * task_dim + axes
    }

    /// The values a sample holds besides those of [`width`](Self::width) for a shaped
    /// reference: its target, `q_target` and `x_target`.
    pub fn target_width(dof: usize, task_dim: usize) -> usize {
        dof + task_dim
    }

    /// The joint target the metrics measure against: the target where the reference was
    /// shaped, else the reference itself.
    pub fn q_target(&self) -> &[f64] {
        self.target.as_ref().map_or(&self.q_ref, |t| &t.q)
    }

    /// The tool point's target, likewise.
    pub fn x_target(&self) -> &[f64] {
        self.target.as_ref().map_or(&self.x_ref, |t| &t.x)
    }

    /// Records the sample at `t`: the state, the tool point, and the reference `pos` in the
    /// run's space. `x` is scratch space of the tool's dimension; `x_ref` is the tool point
    /// of a joint-space `pos` ([`ToolOf`]).
    pub(crate) fn sample<R: Robot + ?Sized>(
        &mut self,
        robot: &mut R,
        t: f64,
        state: &State,
        pos: &[f64],
        x: &mut [f64],
        x_ref: &mut ToolOf,
    ) {
        robot.tool_position(&state.q, x);
        self.t.push(t);
        self.q.extend_from_slice(&state.q);
        self.dq.extend_from_slice(&state.dq);
        self.x.extend_from_slice(x);
        match self.space {
            Space::Joint => {
                let x_ref = x_ref.get(robot, pos);
                self.q_ref.extend_from_slice(pos);
                self.x_ref.extend_from_slice(x_ref);
            }
            Space::Task => {
                self.q_ref.extend(std::iter::repeat_n(f64::NAN, self.dof));
                self.x_ref.extend_from_slice(pos);
            }
        }
    }

    /// Records the target of a shaped reference at the sample just recorded, `target` in
    /// the run's space; `x_target` as `x_ref` for [`sample`](Self::sample).
    pub(crate) fn sample_target<R: Robot + ?Sized>(
        &mut self,
        robot: &mut R,
        target: &[f64],
        x_target: &mut ToolOf,
    ) {
        let (space, dof) = (self.space, self.dof);
        let Some(t) = &mut self.target else {
            return;
        };
        match space {
            Space::Joint => {
                t.q.extend_from_slice(target);
                t.x.extend_from_slice(x_target.get(robot, target));
            }
            Space::Task => {
                t.q.extend(std::iter::repeat_n(f64::NAN, dof));
                t.x.extend_from_slice(target);
            }
        }
    }

    pub fn len(&self) -> usize {
        self.t.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Number of controller axes (the width of `laws`).
    pub fn axes(&self) -> usize {
        match self.space {
            Space::Joint => self.dof,
            Space::Task => self.task_dim,
        }
    }

    /// Column `i` of a flat per-sample array of width `width`.
    pub fn column(values: &[f64], width: usize, i: usize) -> impl Iterator<Item = f64> + '_ {
        values.iter().skip(i).step_by(width).copied()
    }

    /// Drops the last sample (a row whose torque could not be computed).
    pub(crate) fn truncate_to(&mut self, samples: usize) {
        let axes = self.axes();
        self.t.truncate(samples);
        for (v, w) in [
            (&mut self.q, self.dof),
            (&mut self.dq, self.dof),
            (&mut self.q_ref, self.dof),
            (&mut self.x, self.task_dim),
            (&mut self.x_ref, self.task_dim),
            (&mut self.tau, self.dof),
            (&mut self.tau_cmd, self.dof),
        ] {
            v.truncate(samples * w);
        }
        self.laws.truncate(samples * axes);
        if let Some(t) = &mut self.target {
            t.q.truncate(samples * self.dof);
            t.x.truncate(samples * self.task_dim);
        }
    }
}

/// The tool point of the last joint posture asked for, computed again only when the
/// posture changes (a held reference asks for the same one for many periods).
#[derive(Clone, Debug)]
pub(crate) struct ToolOf {
    q: Vec<f64>,
    x: Vec<f64>,
}

impl ToolOf {
    pub(crate) fn new(dof: usize, task_dim: usize) -> Self {
        Self {
            q: vec![f64::NAN; dof],
            x: vec![0.0; task_dim],
        }
    }

    pub(crate) fn get<R: Robot + ?Sized>(&mut self, robot: &mut R, q: &[f64]) -> &[f64] {
        // Bit for bit: the same posture, the same tool point (NaN never matches).
        if !self
            .q
            .iter()
            .zip(q)
            .all(|(a, b)| a.to_bits() == b.to_bits())
        {
            robot.tool_position(q, &mut self.x);
            self.q.copy_from_slice(q);
        }
        &self.x
    }
}
