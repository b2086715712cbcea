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
/// 3. **Need.** What the rows have left above and below goes to the joints whose `need`
///    (the acceleration their law asks for) lies beyond the floor, on the side it lies,
///    all scaled by one factor `≤ 1` so that every row fits. A joint may go beyond the floor
///    only to brake, or from rest: it never speeds up with more than it can count on to
///    stop.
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
    /// Per row: the centre's torque, the slack, and what is left above and below after the
    /// floor. Per joint: the floor's half-width, and the need beyond it above and below.
    centre_torque: Vec<f64>,
    slack: Vec<f64>,
    up: Vec<f64>,
    down: Vec<f64>,
    floor: Vec<f64>,
    beyond_up: Vec<f64>,
    beyond_down: Vec<f64>,
}

impl TorqueBox {
    pub fn new(dof: usize, period: f64) -> Self {
        let z = || vec![0.0; dof];
        Self {
            period,
            centre_torque: z(),
            slack: z(),
            up: z(),
            down: z(),
            floor: z(),
            beyond_up: z(),
            beyond_down: z(),
        }
    }

    pub fn compute(
        &mut self,
        arm: &Dynamics,
        need: &[f64],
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
        }
        for j in 0..n {
            self.floor[j] *= FLOOR_SHARE * share;
            let rest = self.floor[j] * self.period;
            let (may_rise, may_fall) = (arm.velocity[j] <= rest, arm.velocity[j] >= -rest);
            let asked = need[j].clamp(-f64::MAX, f64::MAX) - arm.centre[j];
            self.beyond_up[j] = if may_rise {
                (asked - self.floor[j]).clamp(0.0, f64::MAX)
            } else {
                0.0
            };
            self.beyond_down[j] = if may_fall {
                (-asked - self.floor[j]).clamp(0.0, f64::MAX)
            } else {
                0.0
            };
        }
        // Raising joint j loads row i upwards when b_ij > 0, downwards when b_ij < 0.
        let mut scale = 1.0_f64;
        for i in 0..n {
            let used: f64 = entries(i).map(|j| b(i, j).abs() * self.floor[j]).sum();
            let (mut load_up, mut load_down) = (0.0, 0.0);
            for j in entries(i) {
                let bij = b(i, j);
                let (raise, lower) = (self.beyond_up[j], self.beyond_down[j]);
                let (u, d) = if bij > 0.0 {
                    (raise, lower)
                } else {
                    (lower, raise)
                };
                load_up += bij.abs() * u;
                load_down += bij.abs() * d;
            }
            if load_up > 0.0 {
                scale = scale.min((self.up[i] - used).max(0.0) / load_up);
            }
            if load_down > 0.0 {
                scale = scale.min((self.down[i] - used).max(0.0) / load_down);
            }
        }
        for j in 0..n {
            let mid = arm.centre[j];
            // `scale` is 0 where a load overflowed: then nothing beyond the floor is given.
            let (up, down) = if scale > 0.0 {
                (scale * self.beyond_up[j], scale * self.beyond_down[j])
            } else {
                (0.0, 0.0)
            };
            out[j] = AccelRange {
                lower: mid - self.floor[j] - down,
                upper: mid + self.floor[j] + up,
            };
        }
    }
}
