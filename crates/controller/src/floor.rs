//! The arm's floor, planned for (`docs/guarantee.md` §10.1): the torque held over a period
//! gives each joint an acceleration that drifts from `q̈*` within the period, as `B`, `C`
//! and `g` change along the motion. Held at the mid-period model, the drift is about odd
//! about mid-period and largest at the period's ends. Not quite odd: the bias is quadratic
//! in the rates, and a hard stop changes them by a good share within one period (from 2 to
//! 1 rad/s at 1000 rad/s² makes the start's drift 1.4 times the end's). Each joint's stop
//! is planned with the larger end as `δ` ([`Oaca::with_disturbance`]), on top of the
//! axis's own.
//!
//! The drift is measured with two forward dynamics, at the period's start and at the state
//! it is planned to end in, and used for the next period's plan: one period late, since
//! the drift depends on the command it is planned for.
//!
//! [`Oaca::with_disturbance`]: oaca_control::Oaca::with_disturbance

use oaca_control::StatefulOaca;
use oaca_robot::Robot;

/// Each joint's disturbance bound, and the drift of the last period.
#[derive(Clone, Debug)]
pub(crate) struct Floor {
    /// The disturbance each axis was built for.
    own: Vec<f64>,
    /// The drift at the end of the last period, per joint.
    drift: Vec<f64>,
    /// Where the period is planned to end, and the accelerations the held torque gives at
    /// its two ends.
    q_end: Vec<f64>,
    dq_end: Vec<f64>,
    qdd_start: Vec<f64>,
    qdd_end: Vec<f64>,
}

impl Floor {
    /// For joint-space `axes`, one per joint.
    pub(crate) fn new(axes: &[StatefulOaca]) -> Self {
        let dof = axes.len();
        Self {
            own: axes.iter().map(|a| a.law().disturbance()).collect(),
            drift: vec![0.0; dof],
            q_end: vec![0.0; dof],
            dq_end: vec![0.0; dof],
            qdd_start: vec![0.0; dof],
            qdd_end: vec![0.0; dof],
        }
    }

    /// Plans each axis for its own disturbance plus the last drift. The sum is kept below
    /// half the braking a stop is planned with, `(1 − m) A / 2`, where C_δ is still wide
    /// (`docs/guarantee.md` §12.7); a sum whose band f64 cannot hold keeps the axis's own.
    pub(crate) fn plan(&self, axes: &mut [StatefulOaca]) {
        for ((axis, &own), &drift) in axes.iter_mut().zip(&self.own).zip(&self.drift) {
            let law = axis.law();
            let ceiling = own.max(0.5 * (1.0 - law.margin()) * law.accel_bound());
            if axis.set_disturbance((own + drift).min(ceiling)).is_err() {
                axis.set_disturbance(own)
                    .expect("the axis was built with its own disturbance");
            }
        }
    }

    /// The drift of the period that holds `tau` from `(q, dq)`, planned to accelerate at `qdd`:
    /// the larger of `|q̈(0) − q̈*|` and `|q̈(h) − q̈*|` at the planned end, per joint.
    pub(crate) fn measure(
        &mut self,
        model: &mut impl Robot,
        period: f64,
        (q, dq): (&[f64], &[f64]),
        qdd: &[f64],
        tau: &[f64],
    ) {
        let h = period;
        for k in 0..q.len() {
            self.q_end[k] = q[k] + h * dq[k] + 0.5 * h * h * qdd[k];
            self.dq_end[k] = dq[k] + h * qdd[k];
        }
        model.forward_dynamics(q, dq, tau, &mut self.qdd_start);
        model.forward_dynamics(&self.q_end, &self.dq_end, tau, &mut self.qdd_end);
        for k in 0..q.len() {
            let drift = (self.qdd_start[k] - qdd[k])
                .abs()
                .max((self.qdd_end[k] - qdd[k]).abs());
            // A model that gives no finite acceleration there plans nothing more.
            self.drift[k] = if drift.is_finite() { drift } else { 0.0 };
        }
    }

    pub(crate) fn drift(&self) -> &[f64] {
        &self.drift
    }

    /// Forgets the last drift.
    pub(crate) fn reset(&mut self) {
        self.drift.iter_mut().for_each(|d| *d = 0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oaca_control::Oaca;
    use oaca_dynamics::UrdfRobot;

    fn ur5() -> UrdfRobot {
        let urdf = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../dynamics/tests/urdf/ur5_robot.urdf"
        );
        UrdfRobot::from_urdf_file(urdf).unwrap()
    }

    /// The largest `|q̈(t) − q̈*|` over the period that holds `tau`, from a fine RK4 of the
    /// model itself: an independent measure of the drift.
    fn drift_over_period(
        model: &mut UrdfRobot,
        h: f64,
        (q, dq): (&[f64], &[f64]),
        qdd: &[f64],
        tau: &[f64],
    ) -> Vec<f64> {
        let n = q.len();
        let steps = 512;
        let dt = h / steps as f64;
        let (mut x, mut v) = (q.to_vec(), dq.to_vec());
        let mut worst = vec![0.0_f64; n];
        let mut acc = |x: &[f64], v: &[f64]| {
            let mut a = vec![0.0; n];
            model.forward_dynamics(x, v, tau, &mut a);
            a
        };
        for step in 0..=steps {
            let a = acc(&x, &v);
            for k in 0..n {
                worst[k] = worst[k].max((a[k] - qdd[k]).abs());
            }
            if step == steps {
                break;
            }
            let shift = |x: &[f64], d: &[f64], s: f64| -> Vec<f64> {
                x.iter().zip(d).map(|(x, d)| x + s * d).collect()
            };
            let k1v = a;
            let k1x = v.clone();
            let k2v = acc(&shift(&x, &k1x, 0.5 * dt), &shift(&v, &k1v, 0.5 * dt));
            let k2x = shift(&v, &k1v, 0.5 * dt);
            let k3v = acc(&shift(&x, &k2x, 0.5 * dt), &shift(&v, &k2v, 0.5 * dt));
            let k3x = shift(&v, &k2v, 0.5 * dt);
            let k4v = acc(&shift(&x, &k3x, dt), &shift(&v, &k3v, dt));
            let k4x = shift(&v, &k3v, dt);
            for k in 0..n {
                x[k] += dt / 6.0 * (k1x[k] + 2.0 * k2x[k] + 2.0 * k3x[k] + k4x[k]);
                v[k] += dt / 6.0 * (k1v[k] + 2.0 * k2v[k] + 2.0 * k3v[k] + k4v[k]);
            }
        }
        worst
    }

    #[test]
    fn the_drift_measured_at_the_end_is_the_drift_within_the_period() {
        // Every joint moving at 2 rad/s and braking or pushing hard at once, held at the
        // mid-period model as `ComputedTorque` holds it.
        let h = 1e-3;
        let mut model = ur5();
        let axes = vec![StatefulOaca::new(Oaca::new(100.0, h).unwrap()); 6];
        let mut floor = Floor::new(&axes);
        let q = [0.3, -1.2, 1.4, -1.6, -1.5, 0.2];
        for (dq, qdd) in [
            (
                [2.0, -2.0, 2.0, -2.0, 2.0, -2.0],
                [-800.0, 600.0, -900.0, 700.0, -500.0, 400.0],
            ),
            ([2.0; 6], [-1000.0; 6]),
            (
                [0.5, 0.0, -0.5, 1.0, 0.0, 0.3],
                [5.0, -3.0, 2.0, 0.0, 1.0, -4.0],
            ),
        ] {
            let half = 0.5 * h;
            let q_mid: Vec<f64> = (0..6)
                .map(|k| q[k] + half * dq[k] + 0.5 * half * half * qdd[k])
                .collect();
            let dq_mid: Vec<f64> = (0..6).map(|k| dq[k] + half * qdd[k]).collect();
            let mut tau = [0.0; 6];
            model.inverse_dynamics(&q_mid, &dq_mid, &qdd, &mut tau);
            floor.measure(&mut model, h, (&q, &dq), &qdd, &tau);
            let truth = drift_over_period(&mut model, h, (&q, &dq), &qdd, &tau);
            let largest = truth.iter().cloned().fold(0.0, f64::max);
            for k in 0..6 {
                // Joints whose drift is above a thousandth of the largest: at most 1% under
                // the largest drift over the period and 1% over it (the ends are where it
                // is largest; the rest is the plan's end state against the true one).
                if truth[k] > 1e-3 * largest {
                    let ratio = floor.drift[k] / truth[k];
                    assert!(
                        (0.99..=1.01).contains(&ratio),
                        "joint {k}: {ratio} ({:?} vs {truth:?})",
                        floor.drift
                    );
                }
            }
        }
    }

    #[test]
    fn each_axis_is_planned_for_its_own_disturbance_plus_the_drift_below_a_ceiling() {
        let h = 1e-3;
        let law = Oaca::new(50.0, h).unwrap().with_accel_bound(100.0).unwrap();
        let own = law.with_disturbance(2.0).unwrap();
        let mut axes = vec![
            StatefulOaca::new(law),
            StatefulOaca::new(own),
            StatefulOaca::new(law),
        ];
        let mut floor = Floor::new(&axes);
        // A drift within the ceiling, one past it, and one whose band f64 cannot hold.
        floor.drift = vec![3.0, 80.0, 1e-310];
        floor.plan(&mut axes);
        let planned: Vec<f64> = axes.iter().map(|a| a.law().disturbance()).collect();
        assert_eq!(planned, vec![3.0, 50.0, 0.0]);
        floor.reset();
        floor.plan(&mut axes);
        let planned: Vec<f64> = axes.iter().map(|a| a.law().disturbance()).collect();
        assert_eq!(planned, vec![0.0, 2.0, 0.0]);
    }
}
