//! The two-link planar arm of Sciavicco & Siciliano, in closed form (`docs/paper.md` §7).
//!
//! The arm moves in a vertical plane with gravity along -y. θ2 is relative to link 1.
//! Names follow the textbook: link `l` and motor (rotor) `m` masses and inertias, the
//! centre-of-mass distances `l1, l2`, the link lengths `a1, a2` and gear ratios `k_r`.

use crate::{Robot, GRAVITY};
use nalgebra::{DMatrix, Matrix2, Vector2};

/// Table I of the paper, with the textbook's names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwoLinkParams {
    pub a1: f64,
    pub a2: f64,
    pub l1: f64,
    pub l2: f64,
    pub m_l1: f64,
    pub m_l2: f64,
    pub i_l1: f64,
    pub i_l2: f64,
    pub k_r1: f64,
    pub k_r2: f64,
    pub m_m1: f64,
    pub m_m2: f64,
    pub i_m1: f64,
    pub i_m2: f64,
    /// Gravitational acceleration along -y (m/s²).
    pub g: f64,
}

impl Default for TwoLinkParams {
    /// The paper's Table I with g = [`GRAVITY`] = 9.81.
    fn default() -> Self {
        Self {
            a1: 1.0,
            a2: 1.0,
            l1: 0.5,
            l2: 0.5,
            m_l1: 50.0,
            m_l2: 50.0,
            i_l1: 10.0,
            i_l2: 10.0,
            k_r1: 100.0,
            k_r2: 100.0,
            m_m1: 5.0,
            m_m2: 5.0,
            i_m1: 0.01,
            i_m2: 0.01,
            g: GRAVITY,
        }
    }
}

impl TwoLinkParams {
    /// Adds a point mass `mass` at the tip of link 2, folded into link 2's mass, centre of
    /// mass and inertia (parallel-axis theorem).
    pub fn with_tip_payload(mut self, mass: f64) -> Self {
        let total = self.m_l2 + mass;
        let l2 = (self.m_l2 * self.l2 + mass * self.a2) / total;
        self.i_l2 += self.m_l2 * (self.l2 - l2).powi(2) + mass * (self.a2 - l2).powi(2);
        self.m_l2 = total;
        self.l2 = l2;
        self
    }

    /// Names the first parameter that is not finite or is out of its physical range.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("a1", self.a1),
            ("a2", self.a2),
            ("k_r1", self.k_r1),
            ("k_r2", self.k_r2),
        ];
        let non_negative = [
            ("l1", self.l1),
            ("l2", self.l2),
            ("m_l1", self.m_l1),
            ("m_l2", self.m_l2),
            ("i_l1", self.i_l1),
            ("i_l2", self.i_l2),
            ("m_m1", self.m_m1),
            ("m_m2", self.m_m2),
            ("i_m1", self.i_m1),
            ("i_m2", self.i_m2),
            ("g", self.g),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} must be finite and positive, got {v}"));
            }
        }
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} must be finite and non-negative, got {v}"));
            }
        }
        Ok(())
    }
}

/// Which of the two inverse-kinematics solutions: the sign of θ2.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Elbow {
    /// θ2 ≥ 0: link 2 turns counter-clockwise from link 1, the elbow lies below the line
    /// from the base to the tip (for a tip to the right of the base).
    Down,
    /// θ2 ≤ 0: the mirror solution, elbow above that line.
    Up,
}

/// The arm, with its parameters. Stateless apart from them.
#[derive(Clone, Debug)]
pub struct TwoLinkArm {
    p: TwoLinkParams,
    names: [String; 2],
}

impl Default for TwoLinkArm {
    fn default() -> Self {
        Self::new(TwoLinkParams::default())
    }
}

impl TwoLinkArm {
    pub fn new(params: TwoLinkParams) -> Self {
        Self {
            p: params,
            names: ["theta1".into(), "theta2".into()],
        }
    }

    pub fn params(&self) -> &TwoLinkParams {
        &self.p
    }

    /// `B(q)`, Siciliano's eq. 7.82 (k_r2 not squared in b12).
    pub fn b(&self, q: &[f64]) -> Matrix2<f64> {
        let p = &self.p;
        let c2 = q[1].cos();
        let b11 = p.i_l1
            + p.m_l1 * p.l1 * p.l1
            + p.k_r1 * p.k_r1 * p.i_m1
            + p.i_l2
            + p.m_l2 * (p.a1 * p.a1 + p.l2 * p.l2 + 2.0 * p.a1 * p.l2 * c2)
            + p.i_m2
            + p.m_m2 * p.a1 * p.a1;
        let b12 = p.i_l2 + p.m_l2 * (p.l2 * p.l2 + p.a1 * p.l2 * c2) + p.k_r2 * p.i_m2;
        let b22 = p.i_l2 + p.m_l2 * p.l2 * p.l2 + p.k_r2 * p.k_r2 * p.i_m2;
        Matrix2::new(b11, b12, b12, b22)
    }

    /// `C(q, q̇) q̇` with `h = -m_l2 a1 l2 s2`.
    pub fn coriolis(&self, q: &[f64], v: &[f64]) -> Vector2<f64> {
        let h = -self.p.m_l2 * self.p.a1 * self.p.l2 * q[1].sin();
        Vector2::new(2.0 * h * v[0] * v[1] + h * v[1] * v[1], -h * v[0] * v[0])
    }

    /// `g(q)`.
    pub fn g(&self, q: &[f64]) -> Vector2<f64> {
        let p = &self.p;
        let c1 = q[0].cos();
        let c12 = (q[0] + q[1]).cos();
        let g2 = p.m_l2 * p.l2 * p.g * c12;
        Vector2::new(
            (p.m_l1 * p.l1 + p.m_m2 * p.a1 + p.m_l2 * p.a1) * p.g * c1 + g2,
            g2,
        )
    }

    /// Kinetic plus potential energy (potential zero at y = 0 for every body).
    pub fn energy(&self, q: &[f64], v: &[f64]) -> f64 {
        let p = &self.p;
        let qd = Vector2::new(v[0], v[1]);
        let kinetic = 0.5 * qd.dot(&(self.b(q) * qd));
        let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
        let potential =
            p.g * (p.m_l1 * p.l1 * s1 + p.m_m2 * p.a1 * s1 + p.m_l2 * (p.a1 * s1 + p.l2 * s12));
        kinetic + potential
    }

    /// Analytic inverse kinematics of the tip, or `None` when the point is out of reach.
    pub fn inverse_kinematics(&self, x: f64, y: f64, elbow: Elbow) -> Option<[f64; 2]> {
        let (a1, a2) = (self.p.a1, self.p.a2);
        let c2 = (x * x + y * y - a1 * a1 - a2 * a2) / (2.0 * a1 * a2);
        if !(-1.0..=1.0).contains(&c2) {
            return None;
        }
        let s2 = match elbow {
            Elbow::Down => (1.0 - c2 * c2).sqrt(),
            Elbow::Up => -(1.0 - c2 * c2).sqrt(),
        };
        let theta2 = s2.atan2(c2);
        let theta1 = y.atan2(x) - (a2 * s2).atan2(a1 + a2 * c2);
        Some([theta1, theta2])
    }

    /// Tip position `(x, y)`.
    pub fn tip(&self, q: &[f64]) -> Vector2<f64> {
        let (a1, a2) = (self.p.a1, self.p.a2);
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        Vector2::new(a1 * c1 + a2 * c12, a1 * s1 + a2 * s12)
    }

    /// `J̇(q, q̇) q̇` of the tip.
    pub fn jacobian_dot_v(&self, q: &[f64], v: &[f64]) -> Vector2<f64> {
        let (a1, a2) = (self.p.a1, self.p.a2);
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        let (w1, w12) = (v[0] * v[0], (v[0] + v[1]) * (v[0] + v[1]));
        Vector2::new(
            -a1 * c1 * w1 - a2 * c12 * w12,
            -a1 * s1 * w1 - a2 * s12 * w12,
        )
    }

    /// The tip Jacobian; singular where `sin θ2 = 0` (det J = a1 a2 s2).
    pub fn jacobian(&self, q: &[f64]) -> Matrix2<f64> {
        let (a1, a2) = (self.p.a1, self.p.a2);
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        Matrix2::new(-a1 * s1 - a2 * s12, -a2 * s12, a1 * c1 + a2 * c12, a2 * c12)
    }
}

impl Robot for TwoLinkArm {
    fn dof(&self) -> usize {
        2
    }

    fn joint_names(&self) -> &[String] {
        &self.names
    }

    fn task_dim(&self) -> usize {
        2
    }

    fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64]) {
        let t = self.b(q) * Vector2::new(a[0], a[1]) + self.coriolis(q, v) + self.g(q);
        tau.copy_from_slice(t.as_slice());
    }

    fn mass_matrix(&mut self, q: &[f64], b: &mut DMatrix<f64>) {
        b.copy_from(&self.b(q));
    }

    fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice((self.coriolis(q, v) + self.g(q)).as_slice());
    }

    fn gravity(&mut self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(self.g(q).as_slice());
    }

    fn forward_dynamics(&mut self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64]) {
        let rhs = Vector2::new(tau[0], tau[1]) - self.coriolis(q, v) - self.g(q);
        // B is symmetric positive definite for physical parameters: Cramer's rule.
        let b = self.b(q);
        let det = b.m11 * b.m22 - b.m12 * b.m21;
        qdd[0] = (b.m22 * rhs.x - b.m12 * rhs.y) / det;
        qdd[1] = (b.m11 * rhs.y - b.m21 * rhs.x) / det;
    }

    fn tool_position(&mut self, q: &[f64], x: &mut [f64]) {
        x.copy_from_slice(self.tip(q).as_slice());
    }

    fn tool_jacobian(&mut self, q: &[f64], j: &mut DMatrix<f64>) {
        j.copy_from(&self.jacobian(q));
    }

    fn tool_jacobian_dot_v(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(self.jacobian_dot_v(q, v).as_slice());
    }
}
