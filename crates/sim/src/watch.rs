//! The plant's watch on the limits: every stretch of time a joint spends beyond a position
//! or velocity limit, as seen at every integration step.

use oaca_controller::Limits;

/// One stretch of time a joint spent beyond a limit, as the plant saw it at every
/// integration step.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    pub joint: usize,
    pub kind: ViolationKind,
    /// First and last integration step beyond the limit (s).
    pub start: f64,
    pub end: f64,
    /// Largest distance beyond it (rad or m, rad/s or m/s).
    pub amount: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViolationKind {
    Position,
    Velocity,
}

impl ViolationKind {
    pub fn name(self) -> &'static str {
        match self {
            ViolationKind::Position => "position",
            ViolationKind::Velocity => "velocity",
        }
    }
}

/// Tracks the stretches beyond each limit. Allocates only when a violation begins.
#[derive(Clone, Debug, Default)]
pub(crate) struct Watch {
    /// Per joint and kind, the index in `done` of the stretch still open.
    open: Vec<[Option<usize>; 2]>,
    pub(crate) done: Vec<Violation>,
}

impl Watch {
    pub(crate) fn new(dof: usize) -> Self {
        Self {
            open: vec![[None; 2]; dof],
            done: Vec::new(),
        }
    }

    pub(crate) fn observe(&mut self, t: f64, q: &[f64], dq: &[f64], limits: &Limits) {
        for i in 0..q.len() {
            let position = (limits.lower[i] - q[i]).max(q[i] - limits.upper[i]);
            let velocity = dq[i].abs() - limits.velocity[i];
            for (k, (kind, beyond)) in [
                (ViolationKind::Position, position),
                (ViolationKind::Velocity, velocity),
            ]
            .into_iter()
            .enumerate()
            {
                match (self.open[i][k], beyond > 0.0) {
                    (Some(v), true) => {
                        let v = &mut self.done[v];
                        v.end = t;
                        v.amount = v.amount.max(beyond);
                    }
                    (Some(_), false) => self.open[i][k] = None,
                    (None, true) => {
                        self.open[i][k] = Some(self.done.len());
                        self.done.push(Violation {
                            joint: i,
                            kind,
                            start: t,
                            end: t,
                            amount: beyond,
                        });
                    }
                    (None, false) => {}
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_watch_keeps_one_stretch_per_excursion() {
        let limits = Limits {
            torque: vec![1.0],
            lower: vec![-1.0],
            upper: vec![1.0],
            velocity: vec![2.0],
        };
        let mut w = Watch::new(1);
        for (k, q) in [0.0, 1.1, 1.3, 0.9, 1.05, 0.0].iter().enumerate() {
            w.observe(k as f64, &[*q], &[0.0], &limits);
        }
        assert_eq!(w.done.len(), 2);
        assert_eq!((w.done[0].start, w.done[0].end), (1.0, 2.0));
        assert!((w.done[0].amount - 0.3).abs() < 1e-12);
        assert!((w.done[1].amount - 0.05).abs() < 1e-12);
    }
}
