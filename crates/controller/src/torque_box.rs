//! The torque box: a box of joint accelerations whose torques `B q̈ + n` stay within the
//! torque limits, shaped each period by what every joint's law asks for
//! (`docs/guarantee.md` §11).

use nalgebra::DMatrix;
use oaca_control::AccelRange;

/// The share of each torque limit the box's centre may use; the rest is the box's.
pub const CENTRE_SHARE: f64 = 0.75;

/// The box's centre: holding still, `m = 0`, whose torque is the bias `n`; where some bias
/// exceeds [`CENTRE_SHARE`] of its limit, `m = (1 − s) c` towards the free acceleration
/// `c = −B⁻¹ n` (zero torque), with the one `s < 1` that brings the largest back to that
/// share. One factor for every joint: clamping only the rows beyond it left the others
/// without room to brake and measured far worse (`docs/guarantee.md` §11).
pub fn box_centre(bias: &[f64], free: &[f64], torque: &[f64], out: &mut [f64]) {
    let shrink = centre_shrink(bias, torque);
    for (m, c) in out.iter_mut().zip(free) {
        *m = (1.0 - shrink) * c;
    }
}

/// The factor `s` of [`box_centre`]: 1 where every bias is within [`CENTRE_SHARE`] of its
/// limit, and then the centre is `m = 0` whatever the free acceleration.
pub fn centre_shrink(bias: &[f64], torque: &[f64]) -> f64 {
    (0..bias.len())
        .map(|i| CENTRE_SHARE * torque[i] / bias[i].abs())
        .fold(1.0_f64, f64::min)
}

/// The share of the symmetric box every joint keeps whatever the others need.
pub const FLOOR_SHARE: f64 = 0.5;

/// The arm's dynamics at the state the torque box is for: `τ = B q̈ + n`.
#[derive(Clone, Copy, Debug)]
pub struct Dynamics<'a> {
    /// `B`, symmetric positive definite.
    pub mass: &'a DMatrix<f64>,
    /// `n`, the bias torque (Coriolis, centrifugal and gravity).
    pub bias: &'a [f64],
    /// The box's centre `m` ([`box_centre`]).
    pub centre: &'a [f64],
    /// The joint velocities.
    pub velocity: &'a [f64],
}

/// What a joint's law asks of the box this period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Need {
    /// The joint acceleration asked for.
    pub acceleration: f64,
    /// Whether it is a stop's (the law avoids a crossing with it), not a tracking wish's:
    /// a stop short of it crosses, a wish short of it is only slower.
    pub stop: bool,
}

/// A box of joint accelerations whose torque `τ = B q̈ + n` stays within `±τ_max`, shaped
/// by what each joint needs this period, with its scratch space:
///
/// 1. **Centre.** Holding still, `m = 0`, whose torque is the bias `n`, or towards the free
///    acceleration where the limits cannot hold the arm there ([`box_centre`]). Its torque
///    `τ_m = B m + n` is computed here from `B` and `n`, not taken from the solve that gave
///    `m`, so a near-singular `B` cannot hide torque.
/// 2. **Floor.** A symmetric box: with the row slack `σ_i = τ_i − |τ_m,i|`, joint `j` alone
///    could move by `w_j = min_i σ_i / |b_ij|`, and every joint keeps [`FLOOR_SHARE`] of
///    the largest common share of it that fits every row. A joint's stop can always count
///    on this much.
/// 3. **Need.** What the rows have left above and below goes, joint by joint, to the joints
///    whose need (the acceleration their law asks for) lies beyond the floor, on the side
///    it lies: first the stops ([`Need::stop`]), then the other joints that brake, then
///    those at rest; in each class the smallest share of its own torque limit first, so
///    that a small need is not starved by a large one. Each gets all it asks for that fits
///    the rows it loads after those before it. A joint may go beyond the floor only to
///    brake, or from rest: it never speeds up with more than it can count on to stop. (One
///    factor for every joint let one row's overflow throttle every joint: in run 122 of
///    `studies/ruckig.toml` the UR5's last wrist got 0.55 of its stop and crossed by 6e-4
///    rad, `docs/guarantee.md` §11.)
///
/// For any `q̈` in it, each row's torque is `τ_m,i` plus its worst corner, and steps 2-3
/// keep that within `±τ_i`. The box depends on the state and on the need, and is not
/// symmetric. A box that shares every joint's whole authority evenly is about a third of
/// it on a six-joint arm, too little to fight an unknown payload (`docs/guarantee.md`
/// §11). The torque limits must be finite and positive; every output is finite (a joint
/// whose inertia is below `1/f64::MAX` of its slack counts as having that much).
#[derive(Clone, Debug)]
pub struct TorqueBox {
    /// The control period: a joint slower than one period of its floor is at rest.
    period: f64,
    /// Per row: the centre's torque, the slack, the load of the unscaled floors, and the
    /// room left above and below.
    /// Per joint: the floor's half-width, what it asks beyond the floor (signed: raising
    /// is positive), the order it is served in, and its key in that order.
    centre_torque: Vec<f64>,
    slack: Vec<f64>,
    load: Vec<f64>,
    up: Vec<f64>,
    down: Vec<f64>,
    floor: Vec<f64>,
    ask: Vec<f64>,
    order: Vec<usize>,
    key: Vec<(Class, f64)>,
}

/// The order joints are served in beyond the floor.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Stop,
    Brake,
    Rest,
}

impl TorqueBox {
    pub fn new(dof: usize, period: f64) -> Self {
        let z = || vec![0.0; dof];
        Self {
            period,
            centre_torque: z(),
            slack: z(),
            load: z(),
            up: z(),
            down: z(),
            floor: z(),
            ask: z(),
            order: (0..dof).collect(),
            key: vec![(Class::Rest, 0.0); dof],
        }
    }

    pub fn compute(
        &mut self,
        arm: &Dynamics,
        need: &[Need],
        torque: &[f64],
        out: &mut [AccelRange],
    ) {
        let n = arm.bias.len();
        assert_eq!(arm.mass.shape(), (n, n), "the mass matrix is n × n");
        // B's entries by (row, column), from its column-major storage: one bounds check.
        let storage = arm.mass.as_slice();
        let b = |i: usize, j: usize| storage[j * n + i];
        for i in 0..n {
            let t = (0..n).map(|j| b(i, j) * arm.centre[j]).sum::<f64>() + arm.bias[i];
            self.centre_torque[i] = t;
            self.slack[i] = (torque[i] - t.abs()).max(0.0);
            (self.up[i], self.down[i]) = ((torque[i] - t).max(0.0), (torque[i] + t).max(0.0));
        }
        // Zero entries of B are skipped: a joint that loads no row is free. Shares are kept
        // finite so that no product below is ∞ · 0.
        let entries = |i: usize| (0..n).filter(move |&j| b(i, j) != 0.0);
        for j in 0..n {
            self.floor[j] = (0..n)
                .filter(|&i| b(i, j) != 0.0)
                .map(|i| self.slack[i] / b(i, j).abs())
                .fold(f64::MAX, f64::min);
        }
        let mut share = 1.0_f64;
        for i in 0..n {
            let load: f64 = entries(i).map(|j| b(i, j).abs() * self.floor[j]).sum();
            if load > 0.0 {
                share = share.min(self.slack[i] / load);
            }
            self.load[i] = load;
        }
        for j in 0..n {
            self.floor[j] *= FLOOR_SHARE * share;
            let rest = self.floor[j] * self.period;
            let v = arm.velocity[j];
            let asked = need[j].acceleration.clamp(-f64::MAX, f64::MAX) - arm.centre[j];
            let beyond = asked.abs() - self.floor[j];
            // Beyond the floor only to brake (against the velocity) or from rest.
            let at_rest = v.abs() <= rest;
            let brakes = asked * v < 0.0;
            self.ask[j] = if beyond > 0.0 && (at_rest || brakes) {
                beyond.min(f64::MAX).copysign(asked)
            } else {
                0.0
            };
            let class = match (need[j].stop, at_rest) {
                (true, _) => Class::Stop,
                (false, false) => Class::Brake,
                (false, true) => Class::Rest,
            };
            let order = beyond.max(0.0) * b(j, j).abs() / torque[j];
            self.key[j] = (class, order);
        }
        for i in 0..n {
            // The floor's load on the row, as the floors were scaled.
            let used = self.load[i] * (FLOOR_SHARE * share);
            self.up[i] = (self.up[i] - used).max(0.0);
            self.down[i] = (self.down[i] - used).max(0.0);
        }
        self.serve(&b, out, arm.centre);
    }

    /// Step 3: each joint in turn gets what it asks beyond the floor, up to what the rows
    /// it loads have left (`up`, `down`), which it then takes from them.
    fn serve(&mut self, b: &impl Fn(usize, usize) -> f64, out: &mut [AccelRange], centre: &[f64]) {
        let n = self.ask.len();
        // By class, then the smallest share first: an insertion sort, for n is a handful
        // and it allocates nothing.
        let later =
            |a: (Class, f64), c: (Class, f64)| a.0.cmp(&c.0).then(a.1.total_cmp(&c.1)).is_gt();
        for k in 1..n {
            let mut m = k;
            while m > 0 && later(self.key[self.order[m - 1]], self.key[self.order[m]]) {
                self.order.swap(m - 1, m);
                m -= 1;
            }
        }
        for k in 0..n {
            let j = self.order[k];
            let ask = self.ask[j];
            let mut given = ask.abs();
            // Raising joint j loads row i upwards when b_ij > 0, downwards when b_ij < 0. A
            // joint that asks nothing loads nothing: most, most periods.
            let asks = given > 0.0;
            let rows = (0..n).filter(|&i| asks && b(i, j) != 0.0);
            for i in rows.clone() {
                let room = if (b(i, j) > 0.0) == (ask > 0.0) {
                    self.up[i]
                } else {
                    self.down[i]
                };
                if b(i, j).abs() * given > room {
                    given = room / b(i, j).abs();
                }
            }
            for i in rows {
                let room = if (b(i, j) > 0.0) == (ask > 0.0) {
                    &mut self.up[i]
                } else {
                    &mut self.down[i]
                };
                *room = (*room - b(i, j).abs() * given).max(0.0);
            }
            let (up, down) = if ask > 0.0 {
                (given, 0.0)
            } else {
                (0.0, given)
            };
            out[j] = AccelRange {
                lower: centre[j] - self.floor[j] - down,
                upper: centre[j] + self.floor[j] + up,
            };
        }
    }
}
