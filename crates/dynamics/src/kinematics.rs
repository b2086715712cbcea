//! Forward kinematics: the world placement of every body and of any link.

use crate::joint;
use crate::spatial::Se3;
use crate::{Data, Model};
use nalgebra::Vector3;

/// Computes `data.li_m_i` and `data.o_m_i` (world placement of every body) at `q`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    joint::sin_cos_all(q, &mut data.sincos);
    for i in 1..=model.nv {
        let p = model.parents[i];
        let li = joint::placement(
            &model.placements[i],
            model.kinds[i],
            q[i - 1],
            data.sincos[i],
        );
        data.o_m_i[i] = if p == 0 { li } else { data.o_m_i[p].mul(&li) };
        data.li_m_i[i] = li;
    }
}

/// The world placement of link `link` (an index into [`Model::links`]) from the body
/// placements of the last [`forward_kinematics`] (or [`crate::aba`],
/// [`crate::frame_jacobian`], which compute them too).
pub fn link_placement(model: &Model, data: &Data, link: usize) -> Se3 {
    let l = &model.links[link];
    data.o_m_i[l.body].mul(&l.placement)
}

/// Forward kinematics, then the world placement of `link`.
pub fn link_pose(model: &Model, data: &mut Data, q: &[f64], link: usize) -> Se3 {
    forward_kinematics(model, data, q);
    link_placement(model, data, link)
}

/// Forward kinematics, then the world position of `point` (in the link frame) of `link`.
pub fn point_position(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    link: usize,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    link_pose(model, data, q, link).act_point(point)
}
