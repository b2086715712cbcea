//! Kinetic and potential energy, for checks of the dynamics (energy balance).

use crate::joint;
use crate::kinematics::forward_kinematics;
use crate::model::Kind;
use crate::spatial::Motion;
use crate::{Data, Model};

/// `½ vᵀ M(q) v`, from body velocities plus armature and rotor coupling terms.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> f64 {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    data.v[0] = Motion::zero();
    joint::sin_cos_all(q, &mut data.sincos);
    let mut e = 0.0;
    for i in 1..=model.nv {
        let p = model.parents[i];
        let kind = model.kinds[i];
        let li = joint::placement(&model.placements[i], kind, q[i - 1], data.sincos[i]);
        let qd = v[i - 1];
        let mut vi = li.act_inv_motion(&data.v[p]);
        // z-component of the parent's angular velocity, in this body's frame.
        let w_parent_z = vi.w.z;
        match kind {
            Kind::Revolute => vi.w.z += qd,
            Kind::Prismatic => vi.v.z += qd,
        }
        data.v[i] = vi;
        data.li_m_i[i] = li;
        e += 0.5 * vi.dot(&model.inertias[i].apply(&vi))
            + 0.5 * model.armature[i] * qd * qd
            + model.rotor_coupling[i] * qd * w_parent_z;
    }
    e
}

/// `−Σ m_i g · c_i`: zero with every centre of mass at the base origin.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    forward_kinematics(model, data, q);
    let mut first_moment = nalgebra::Vector3::zeros();
    for i in 1..=model.nv {
        let o = &data.o_m_i[i];
        let inertia = &model.inertias[i];
        first_moment += o.rot * inertia.h + o.trans * inertia.mass;
    }
    -model.gravity.dot(&first_moment)
}
