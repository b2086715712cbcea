//! Articulated-body algorithm for forward dynamics (Featherstone, RBDA §7.3, Table 7.1),
//! in the world frame: articulated inertias are summed without transforms. Armature is
//! added to `D_i`, as in Pinocchio; a rotor coupling adds `k_r I_m z_i` to `U_i` and its
//! gyroscopic moment to the bias force (see docs/dynamics.md).

use crate::joint;
use crate::model::Kind;
use crate::spatial::{Force, Motion};
use crate::{Data, Model};
use nalgebra::{DVector, Vector3, Vector6};

/// `q̈ = M(q)⁻¹ (τ − C(q, v) v − g(q))`, written to `data.qdd`.
pub fn aba<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> &'a DVector<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    debug_assert_eq!(tau.len(), model.nv, "tau has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let nb = model.nv + 1;
    data.o_v[0] = Vector6::zeros();
    joint::sin_cos_all(q, &mut data.sincos);
    // Pass 1: velocities, bias accelerations c_i = v_i × S_i q̇_i, rigid inertias and
    // bias forces p_i = v_i ×* I_i v_i.
    for i in 1..nb {
        let p = model.parents[i];
        let k = i - 1;
        let kind = model.kinds[i];
        let li = joint::placement(&model.placements[i], kind, q[k], data.sincos[i]);
        let o = if p == 0 { li } else { data.o_m_i[p].mul(&li) };
        data.o_m_i[i] = o;
        let z: Vector3<f64> = o.rot.column(2).into();
        let s = match kind {
            Kind::Revolute => Motion {
                w: z,
                v: o.trans.cross(&z),
            },
            Kind::Prismatic => Motion {
                w: Vector3::zeros(),
                v: z,
            },
        };
        let qd = v[k];
        let sqd = s * qd;
        let vi = Motion::from_vector6(&data.o_v[p]) + sqd;
        let ci = vi.cross(&sqd);
        let inertia = model.inertias[i].transformed(&o);
        let mut pa: Force = vi.cross_force(&inertia.apply(&vi));
        let c = model.rotor_coupling[i];
        if c != 0.0 {
            // Gyroscopic moment of the rotor, k_r I_m q̇ (ω_i × z); orthogonal to S_i.
            pa.n += vi.w.cross(&z) * (c * qd);
        }
        data.o_s[i] = s;
        data.o_v[i] = vi.to_vector6();
        data.o_c[i] = ci.to_vector6();
        data.o_yaba[i] = inertia.to_matrix6();
        data.o_pa[i] = pa.to_vector6();
    }
    // Pass 2: U_i = I^A_i S_i, D_i = S_iᵀ U_i + armature, u_i = τ_i − S_iᵀ p^A_i;
    // I^A_λ += I^A_i − U D⁻¹ Uᵀ, p^A_λ += p^A_i + I^a_i c_i + U D⁻¹ u_i.
    for i in (1..nb).rev() {
        let k = i - 1;
        let s6 = data.o_s[i].to_vector6();
        let mut u6 = data.o_yaba[i] * s6;
        let d = s6.dot(&u6) + model.armature[i];
        let c = model.rotor_coupling[i];
        if c != 0.0 {
            let z = data.o_m_i[i].rot.column(2) * c;
            u6[0] += z.x;
            u6[1] += z.y;
            u6[2] += z.z;
        }
        let d_inv = 1.0 / d;
        let ui = tau[k] - s6.dot(&data.o_pa[i]);
        data.o_u[i] = u6;
        data.d_inv[i] = d_inv;
        data.u[i] = ui;
        let p = model.parents[i];
        if p > 0 {
            let ia = data.o_yaba[i] - u6 * (u6.transpose() * d_inv);
            let pa = data.o_pa[i] + ia * data.o_c[i] + u6 * (ui * d_inv);
            data.o_yaba[p] += ia;
            data.o_pa[p] += pa;
        }
    }
    // Pass 3: a_i = a_λ + c_i + S_i q̈_i, q̈_i = D⁻¹ (u_i − U_iᵀ (a_λ + c_i)).
    let g = model.gravity;
    data.o_a[0] = Vector6::new(0.0, 0.0, 0.0, -g.x, -g.y, -g.z);
    for i in 1..nb {
        let p = model.parents[i];
        let ai = data.o_a[p] + data.o_c[i];
        let qdd = (data.u[i] - data.o_u[i].dot(&ai)) * data.d_inv[i];
        data.o_a[i] = ai + data.o_s[i].to_vector6() * qdd;
        data.qdd[i - 1] = qdd;
    }
    &data.qdd
}
