//! Composite rigid-body algorithm for the joint-space inertia matrix (Featherstone, RBDA
//! §6.2, Table 6.2), in body coordinates: the composite inertia of each subtree is carried
//! to its parent, and `M_ji = S_jᵀ X*_{j←i} I^c_i S_i` is read off while `F_i = I^c_i S_i`
//! is carried up to the root, a whole subtree of columns per step as in Pinocchio. With every joint about or along `z`, `F_i` is a column of
//! `I^c_i` and `S_jᵀ F` is one component.

use crate::joint;
use crate::model::Kind;
use crate::spatial::Force;
use crate::{Data, Model};
use nalgebra::{DMatrix, Vector3};

/// The full symmetric joint-space inertia matrix `M(q)` (Siciliano's `B(q)`), including
/// armature and rotor coupling, written to `data.m`.
pub fn crba<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DMatrix<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let nb = model.nv + 1;
    joint::sin_cos_all(q, &mut data.sincos);
    for i in 1..nb {
        let sc = data.sincos[i];
        data.li_m_i[i] = joint::placement(&model.placements[i], model.kinds[i], q[i - 1], sc);
        data.ycrb[i] = model.inertias[i];
    }
    let nv = model.nv;
    let m = data.m.as_mut_slice(); // column-major, nv × nv
    for i in (1..nb).rev() {
        let k = i - 1;
        let kind = model.kinds[i];
        // F = I^c_i S_i: the third (or sixth) column of the 6×6 composite inertia.
        let ic = &data.ycrb[i];
        let mut f = match kind {
            Kind::Revolute => Force {
                n: ic.i_o.column(2).into(),
                f: Vector3::new(-ic.h.y, ic.h.x, 0.0),
            },
            Kind::Prismatic => Force {
                n: Vector3::new(ic.h.y, -ic.h.x, 0.0),
                f: Vector3::new(0.0, 0.0, ic.mass),
            },
        };
        m[k * nv + k] = s_dot(kind, &f) + model.armature[i];
        // A rotor on the parent turning at k_r q̇_i about z adds the momentum k_r I_m z to
        // what every ancestor sees.
        f.n.z += model.rotor_coupling[i];
        data.fcrb[i] = f;
        // Row and column i: M_ic = S_iᵀ F_c for the descendants c, whose F are already in
        // this body's frame; zero for the bodies after the subtree (neither descendants
        // nor ancestors; the ancestors fill their own rows).
        let end = model.subtree_end[i];
        for c in i + 1..end {
            let x = s_dot(kind, &data.fcrb[c]);
            m[(c - 1) * nv + k] = x;
            m[k * nv + c - 1] = x;
        }
        for c in end..nb {
            m[(c - 1) * nv + k] = 0.0;
            m[k * nv + c - 1] = 0.0;
        }
        // Carry the subtree's F and the composite inertia to the parent. The columns are
        // independent, so this loop pipelines (a walk up the ancestors of one column would
        // be one long dependency chain).
        let p = model.parents[i];
        if p > 0 {
            let li = data.li_m_i[i];
            for c in i..end {
                data.fcrb[c] = li.act_force(&data.fcrb[c]);
            }
            let y = data.ycrb[i].transformed(&li);
            data.ycrb[p] += y;
        }
    }
    &data.m
}

/// `Sᵀ f` for a joint about or along `z`.
#[inline(always)]
fn s_dot(kind: Kind, f: &Force) -> f64 {
    match kind {
        Kind::Revolute => f.n.z,
        Kind::Prismatic => f.f.z,
    }
}
