//! The limits OACA keeps itself (`docs/guarantee.md` §11): each period, the joint
//! accelerations whose torques stay within the torque limits (the [`TorqueBox`]), and
//! within them those that keep each joint able to stop before its position limits within
//! its velocity limit ([`JointRange::viable`]).

use crate::cholesky::Cholesky;
use crate::limits::Limits;
use crate::params::{Field, ParamsError, Problem};
use crate::torque_box::{box_centre, centre_shrink, Dynamics, Need, TorqueBox};
use nalgebra::DMatrix;
use oaca_control::{AccelRange, JointRange};
use oaca_robot::Robot;

/// How far inside its position limits (rad or m) and what share inside its velocity limit
/// OACA aims a joint: the held torque does not give exactly the planned acceleration while
/// the dynamics change within the period (the arm's floor, `docs/guarantee.md` §10).
pub const POSITION_RESERVE: f64 = 1e-5;
pub const VELOCITY_RESERVE: f64 = 1e-4;

/// The limits a controller keeps: fixed once built.
#[derive(Clone, Debug)]
pub(crate) struct KeptLimits {
    /// Finite torque limits, or `None`.
    torque: Option<Vec<f64>>,
    ranges: Vec<JointRange>,
}

/// The scratch space of [`KeptLimits::reach`], sized once for the robot.
#[derive(Clone, Debug)]
pub(crate) struct LimitsWork {
    b: DMatrix<f64>,
    bias: Vec<f64>,
    factor: Cholesky,
    free: Vec<f64>,
    centre: Vec<f64>,
    q_ahead: Vec<f64>,
    /// What each joint's law asks for this period (the box's shape).
    pub(crate) need: Vec<Need>,
    torque_box: TorqueBox,
    /// Per joint, the accelerations the torque box allows this period (what OACA plans
    /// its stops with), and those of them that keep the joint viable (what is commanded).
    pub(crate) reach: Vec<AccelRange>,
    pub(crate) viable: Vec<AccelRange>,
}

impl KeptLimits {
    /// The limits of `dof` joints for control period `period`, with `margin` of the
    /// braking held back as OACA's, and each joint's range kept against its `disturbance`
    /// bound. Torque limits must be all finite or all infinite.
    pub(crate) fn new(
        limits: &Limits,
        dof: usize,
        period: f64,
        (margin, disturbance): (f64, &[f64]),
    ) -> Result<(Self, LimitsWork), ParamsError> {
        limits.check(dof)?;
        let torque = match limits.torque.iter().filter(|t| t.is_finite()).count() {
            0 => None,
            n if n == dof => Some(limits.torque.clone()),
            _ => {
                return Err(ParamsError::new(
                    Field::TorqueLimit,
                    Problem::PartialTorqueLimits,
                ))
            }
        };
        let reserve = 2.0 * POSITION_RESERVE;
        if let Some(joint) = (0..dof).find(|&i| limits.upper[i] - limits.lower[i] <= reserve) {
            let narrow = Problem::NarrowRange {
                lower: limits.lower[joint],
                upper: limits.upper[joint],
                reserve,
            };
            return Err(ParamsError::at(Field::PositionLimit, joint, narrow));
        }
        let ranges = (0..dof)
            .map(|i| {
                JointRange::new(
                    limits.lower[i] + POSITION_RESERVE,
                    limits.upper[i] - POSITION_RESERVE,
                    limits.velocity[i] * (1.0 - VELOCITY_RESERVE),
                    period,
                    margin,
                )
                .and_then(|range| range.with_disturbance(disturbance[i]))
                .map_err(|e| ParamsError {
                    index: Some(i),
                    ..ParamsError::law(e)
                })
            })
            .collect::<Result<_, _>>()?;
        let work = LimitsWork {
            b: DMatrix::zeros(dof, dof),
            bias: vec![0.0; dof],
            factor: Cholesky::new(dof),
            free: vec![0.0; dof],
            centre: vec![0.0; dof],
            q_ahead: vec![0.0; dof],
            need: vec![Need::default(); dof],
            torque_box: TorqueBox::new(dof, period),
            reach: vec![AccelRange::UNBOUNDED; dof],
            viable: vec![AccelRange::UNBOUNDED; dof],
        };
        Ok((Self { torque, ranges }, work))
    }

    /// The torque limits, if any.
    pub(crate) fn torque(&self) -> Option<&[f64]> {
        self.torque.as_deref()
    }

    /// The joint accelerations this period may command at `(q, dq)`, into `work.reach`
    /// and `work.viable`, for the needs in `work.need`. The box uses the model at
    /// `q + h q̇ / 2`, near where the torque will be computed, at mid-period. (With the
    /// rates the law asks for, predicted from a need the box then cuts, the prediction was
    /// worse where the limits bind hardest.)
    pub(crate) fn reach(
        &self,
        model: &mut impl Robot,
        period: f64,
        q: &[f64],
        dq: &[f64],
        work: &mut LimitsWork,
    ) {
        let k = work;
        match &self.torque {
            Some(torque) => {
                for i in 0..q.len() {
                    k.q_ahead[i] = q[i] + 0.5 * period * dq[i];
                }
                model.mass_matrix(&k.q_ahead, &mut k.b);
                model.bias(&k.q_ahead, dq, &mut k.bias);
                // The free acceleration B c = −n from B's factor, needed only where some bias
                // passes CENTRE_SHARE of its limit (else m = 0). A B that is not numerically
                // positive definite (no physical model's) holds still, m = 0, as well.
                if centre_shrink(&k.bias, torque) < 1.0 && k.factor.factor(&k.b) {
                    k.factor.solve_negated(&k.bias, &mut k.free);
                    box_centre(&k.bias, &k.free, torque, &mut k.centre);
                } else {
                    k.centre.fill(0.0);
                }
                let arm = Dynamics {
                    mass: &k.b,
                    bias: &k.bias,
                    centre: &k.centre,
                    velocity: dq,
                };
                k.torque_box.compute(&arm, &k.need, torque, &mut k.reach);
            }
            None => k.reach.fill(AccelRange::UNBOUNDED),
        }
        for i in 0..q.len() {
            k.viable[i] = self.ranges[i].viable(q[i], dq[i], k.reach[i]);
        }
    }
}
