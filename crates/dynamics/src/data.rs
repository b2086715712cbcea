//! The workspace of the algorithms, sized once for a model. Nothing allocates after
//! [`Data::new`].
//!
//! Per-body vectors are indexed by body (0 = base, `j + 1` = moved by joint `j`) and are
//! expressed in the internal body frames described in [`crate::model`], unless their name
//! starts with `o` (world frame, at the world origin).

use crate::spatial::{Force, Inertia, Motion, Se3};
use crate::Model;
use nalgebra::{DMatrix, DVector, Matrix6, Vector6};

#[derive(Clone, Debug)]
pub struct Data {
    /// `liMi`: placement of each body in its parent body, at the `q` of the last RNEA-type
    /// call (`rnea`, `bias`, `coriolis`, `gravity_torque`), `crba`, kinematics or Jacobian.
    pub li_m_i: Vec<Se3>,
    /// `oMi`: placement of each body in the world (base) frame, at the `q` of the last
    /// `aba`, kinematics, Jacobian or `potential_energy` call.
    pub o_m_i: Vec<Se3>,
    /// Body velocities (RNEA, kinematics).
    pub v: Vec<Motion>,
    /// Body accelerations; RNEA adds the fictitious base acceleration `-g`.
    pub a: Vec<Motion>,
    /// Body forces (RNEA: force transmitted by each joint to its subtree).
    pub f: Vec<Force>,
    /// Output of [`rnea`](crate::rnea).
    pub tau: DVector<f64>,
    /// Output of [`gravity_torque`](crate::gravity_torque).
    pub g: DVector<f64>,
    /// Output of [`coriolis`](crate::coriolis): `C(q, v) v`.
    pub cv: DVector<f64>,
    /// Output of [`bias`](crate::bias): `C(q, v) v + g(q)`.
    pub nle: DVector<f64>,
    /// Output of [`crba`](crate::crba): the full symmetric joint-space inertia matrix.
    pub m: DMatrix<f64>,
    /// Output of [`aba`](crate::aba).
    pub qdd: DVector<f64>,
    /// Output of [`frame_jacobian`](crate::frame_jacobian): 6 × nv, rows `[v; w]`.
    pub jacobian: DMatrix<f64>,

    // CRBA: composite inertias (body frames).
    pub(crate) ycrb: Vec<Inertia>,
    // CRBA: F_c = I^c_c S_c of each body, carried up towards the root.
    pub(crate) fcrb: Vec<Force>,
    // ABA (world frame, [angular; linear] 6-vectors).
    pub(crate) o_s: Vec<Motion>,
    pub(crate) o_yaba: Vec<Matrix6<f64>>,
    pub(crate) o_pa: Vec<Vector6<f64>>,
    pub(crate) o_u: Vec<Vector6<f64>>,
    pub(crate) o_c: Vec<Vector6<f64>>,
    pub(crate) o_v: Vec<Vector6<f64>>,
    pub(crate) o_a: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    /// `[sin q_j, cos q_j]` per body.
    pub(crate) sincos: Vec<[f64; 2]>,
    pub(crate) u: Vec<f64>,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let nb = model.nv + 1;
        let nv = model.nv;
        Self {
            li_m_i: vec![Se3::identity(); nb],
            o_m_i: vec![Se3::identity(); nb],
            v: vec![Motion::zero(); nb],
            a: vec![Motion::zero(); nb],
            f: vec![Force::zero(); nb],
            tau: DVector::zeros(nv),
            g: DVector::zeros(nv),
            cv: DVector::zeros(nv),
            nle: DVector::zeros(nv),
            m: DMatrix::zeros(nv, nv),
            qdd: DVector::zeros(nv),
            jacobian: DMatrix::zeros(6, nv),
            ycrb: vec![Inertia::zero(); nb],
            fcrb: vec![Force::zero(); nb],
            o_s: vec![Motion::zero(); nb],
            o_yaba: vec![Matrix6::zeros(); nb],
            o_pa: vec![Vector6::zeros(); nb],
            o_u: vec![Vector6::zeros(); nb],
            o_c: vec![Vector6::zeros(); nb],
            o_v: vec![Vector6::zeros(); nb],
            o_a: vec![Vector6::zeros(); nb],
            d_inv: vec![0.0; nb],
            sincos: vec![[0.0, 1.0]; nb],
            u: vec![0.0; nb],
        }
    }

    /// Number of velocity coordinates this workspace was made for.
    pub fn nv(&self) -> usize {
        self.tau.len()
    }
}
