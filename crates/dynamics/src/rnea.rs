//! Recursive Newton-Euler inverse dynamics (Featherstone, RBDA §5.3, Table 5.1), in body
//! coordinates, with gravity as a fictitious base acceleration `a_0 = -g`.

use crate::joint;
use crate::model::Kind;
use crate::spatial::{Force, Motion, Se3};
use crate::{Data, Model};
use nalgebra::{DVector, Vector3};

/// `τ = M(q) a + C(q, v) v + g(q)`, written to `data.tau`, including armature and rotor
/// coupling (damping and friction are not part of it).
pub fn rnea<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> &'a DVector<f64> {
    run::<true, true, true>(model, data, q, v, a, Output::Tau)
}

/// The output of [`Data`] an RNEA-type pass writes.
#[derive(Clone, Copy)]
pub(crate) enum Output {
    /// `data.tau`, by [`rnea`].
    Tau,
    /// `data.g`, by [`gravity_torque`](crate::gravity_torque).
    G,
    /// `data.cv`, by [`coriolis`](crate::coriolis).
    Cv,
    /// `data.nle`, by [`bias`](crate::bias).
    Nle,
}

/// [`pass`] over `data`'s workspace, into `out`; checks (in debug builds) the lengths of
/// `q`, of `v` and `a` where `VEL` and `ACC` use them, and of `data`.
#[inline(always)]
pub(crate) fn run<'a, const VEL: bool, const ACC: bool, const GRAV: bool>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
    out: Output,
) -> &'a DVector<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    if VEL {
        debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    }
    if ACC {
        debug_assert_eq!(a.len(), model.nv, "a has the wrong length");
    }
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let Data {
        li_m_i,
        v: vs,
        a: acc,
        f,
        sincos,
        tau,
        g,
        cv,
        nle,
        ..
    } = data;
    let out = match out {
        Output::Tau => tau,
        Output::G => g,
        Output::Cv => cv,
        Output::Nle => nle,
    };
    pass::<VEL, ACC, GRAV>(
        model,
        li_m_i,
        vs,
        acc,
        f,
        sincos,
        q,
        v,
        a,
        out.as_mut_slice(),
    );
    out
}

/// The two RNEA passes. `VEL`, `ACC`, `GRAV` switch the velocity, acceleration and gravity
/// terms off at compile time (for `g(q)`, `C(q, v) v` and the bias).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn pass<const VEL: bool, const ACC: bool, const GRAV: bool>(
    model: &Model,
    li_m_i: &mut [Se3],
    vs: &mut [Motion],
    acc: &mut [Motion],
    fs: &mut [Force],
    sincos: &mut [[f64; 2]],
    q: &[f64],
    v: &[f64],
    a: &[f64],
    tau: &mut [f64],
) {
    let nb = model.nv + 1;
    joint::sin_cos_all(q, sincos);
    vs[0] = Motion::zero();
    acc[0] = Motion {
        w: Vector3::zeros(),
        v: if GRAV {
            -model.gravity
        } else {
            Vector3::zeros()
        },
    };
    // Forward pass: v_i = X_i v_λ + S q̇, a_i = X_i a_λ + S q̈ + v_i × S q̇,
    // f_i = I_i a_i + v_i ×* I_i v_i.
    for i in 1..nb {
        let p = model.parents[i];
        let k = i - 1;
        let kind = model.kinds[i];
        let li = joint::placement(&model.placements[i], kind, q[k], sincos[i]);
        let qd = if VEL { v[k] } else { 0.0 };
        let qdd = if ACC { a[k] } else { 0.0 };
        let inertia = &model.inertias[i];
        let mut ai = li.act_inv_motion(&acc[p]);
        let fi = if VEL {
            let mut vi = li.act_inv_motion(&vs[p]);
            match kind {
                Kind::Revolute => {
                    vi.w.z += qd;
                    ai.w += Vector3::new(vi.w.y * qd, -vi.w.x * qd, qdd);
                    ai.v += Vector3::new(vi.v.y * qd, -vi.v.x * qd, 0.0);
                }
                Kind::Prismatic => {
                    vi.v.z += qd;
                    ai.v += Vector3::new(vi.w.y * qd, -vi.w.x * qd, qdd);
                }
            }
            let h = inertia.apply(&vi);
            vs[i] = vi;
            inertia.apply(&ai) + vi.cross_force(&h)
        } else {
            match kind {
                Kind::Revolute => ai.w.z += qdd,
                Kind::Prismatic => ai.v.z += qdd,
            }
            inertia.apply(&ai)
        };
        acc[i] = ai;
        fs[i] = fi;
        li_m_i[i] = li;
    }
    // Backward pass: τ_i = Sᵀ f_i, f_λ += X_iᵀ f_i.
    for i in (1..nb).rev() {
        let k = i - 1;
        let kind = model.kinds[i];
        let mut fi = fs[i];
        let qdd = if ACC { a[k] } else { 0.0 };
        let mut t = match kind {
            Kind::Revolute => fi.n.z,
            Kind::Prismatic => fi.f.z,
        };
        if ACC {
            t += model.armature[i] * qdd;
        }
        let c = model.rotor_coupling[i];
        if c != 0.0 {
            // Rotor on the parent: τ_i += k_r I_m (z · α_λ); the parent takes the moment
            // k_r I_m (q̈ z + q̇ ω_i × z) (see docs/dynamics.md).
            let alpha_parent_z = match kind {
                Kind::Revolute => acc[i].w.z - qdd,
                Kind::Prismatic => acc[i].w.z,
            };
            t += c * alpha_parent_z;
            let qd = if VEL { v[k] } else { 0.0 };
            let w = &vs[i].w;
            fi.n += Vector3::new(w.y * qd, -w.x * qd, qdd) * c;
        }
        tau[k] = t;
        let p = model.parents[i];
        if p > 0 {
            let fp = li_m_i[i].act_force(&fi);
            fs[p] += fp;
        }
    }
}
