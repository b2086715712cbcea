//! The world-aligned Jacobian of a point fixed to a link, and its velocity product
//! `J̇ q̇` (the point's classical acceleration at `q̈ = 0`, without gravity).
//!
//! Rows are `[v; w]`, linear velocity of the point then angular velocity, both in world
//! axes (Pinocchio's `LOCAL_WORLD_ALIGNED` frame at the point).

use crate::joint;
use crate::kinematics::forward_kinematics;
use crate::model::Kind;
use crate::spatial::Motion;
use crate::{Data, Model};
use nalgebra::{DMatrix, Vector3, Vector6};

/// `J(q)` (6 × nv, rows `[v; w]`) of `point` (link frame) of `link`, written to
/// `data.jacobian`. The first three rows are the point's translational Jacobian.
pub fn frame_jacobian<'a>(
    model: &Model,
    data: &'a mut Data,
    q: &[f64],
    link: usize,
    point: &Vector3<f64>,
) -> &'a DMatrix<f64> {
    forward_kinematics(model, data, q);
    let l = &model.links[link];
    let p = data.o_m_i[l.body].act_point(&l.placement.act_point(point));
    let jac = &mut data.jacobian;
    jac.fill(0.0);
    let mut b = l.body;
    while b > 0 {
        let o = &data.o_m_i[b];
        let z: Vector3<f64> = o.rot.column(2).into();
        let (lin, ang) = match model.kinds[b] {
            Kind::Revolute => (z.cross(&(p - o.trans)), z),
            Kind::Prismatic => (z, Vector3::zeros()),
        };
        let k = b - 1;
        for r in 0..3 {
            jac[(r, k)] = lin[r];
            jac[(r + 3, k)] = ang[r];
        }
        b = model.parents[b];
    }
    &data.jacobian
}

/// `J̇(q, v) v` (rows `[v; w]`) of `point` (link frame) of `link`: the classical
/// acceleration of the point, and the angular acceleration, when `q̈ = 0` and there is no
/// gravity, so that `ẍ = J q̈ + J̇ v`.
pub fn frame_jacobian_dot_v(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    link: usize,
    point: &Vector3<f64>,
) -> Vector6<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    data.v[0] = Motion::zero();
    data.a[0] = Motion::zero();
    joint::sin_cos_all(q, &mut data.sincos);
    for i in 1..=model.nv {
        let p = model.parents[i];
        let kind = model.kinds[i];
        let li = joint::placement(&model.placements[i], kind, q[i - 1], data.sincos[i]);
        data.o_m_i[i] = if p == 0 { li } else { data.o_m_i[p].mul(&li) };
        data.li_m_i[i] = li;
        let qd = v[i - 1];
        let mut vi = li.act_inv_motion(&data.v[p]);
        let mut ai = li.act_inv_motion(&data.a[p]);
        match kind {
            Kind::Revolute => {
                vi.w.z += qd;
                ai.w += Vector3::new(vi.w.y * qd, -vi.w.x * qd, 0.0);
                ai.v += Vector3::new(vi.v.y * qd, -vi.v.x * qd, 0.0);
            }
            Kind::Prismatic => {
                vi.v.z += qd;
                ai.v += Vector3::new(vi.w.y * qd, -vi.w.x * qd, 0.0);
            }
        }
        data.v[i] = vi;
        data.a[i] = ai;
    }
    let l = &model.links[link];
    let b = l.body;
    let r = l.placement.act_point(point);
    let (vb, ab) = (data.v[b], data.a[b]);
    // Classical acceleration of a body point: a + ω̇ × r + ω × (v + ω × r).
    let v_p = vb.v + vb.w.cross(&r);
    let a_p = ab.v + ab.w.cross(&r) + vb.w.cross(&v_p);
    let rot = &data.o_m_i[b].rot;
    let lin = rot * a_p;
    let ang = rot * ab.w;
    Vector6::new(lin.x, lin.y, lin.z, ang.x, ang.y, ang.z)
}
