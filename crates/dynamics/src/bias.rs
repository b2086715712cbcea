//! The velocity and gravity terms of the equations of motion, by RNEA with some terms
//! switched off: `g(q)`, `C(q, v) v` and their sum (Pinocchio's "non-linear effects").

use crate::rnea::pass;
use crate::{Data, Model};
use nalgebra::DVector;

/// The gravity torque `g(q)`, written to `data.g`.
pub fn gravity_torque<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVector<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let Data {
        li_m_i,
        v,
        a,
        f,
        g,
        sincos,
        ..
    } = data;
    pass::<false, false, true>(
        model,
        li_m_i,
        v,
        a,
        f,
        sincos,
        q,
        &[],
        &[],
        g.as_mut_slice(),
    );
    &data.g
}

/// The Coriolis and centrifugal torque `C(q, v) v`, written to `data.cv`.
pub fn coriolis<'a>(model: &Model, data: &'a mut Data, q: &[f64], v: &[f64]) -> &'a DVector<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let Data {
        li_m_i,
        v: vs,
        a,
        f,
        cv,
        sincos,
        ..
    } = data;
    pass::<true, false, false>(
        model,
        li_m_i,
        vs,
        a,
        f,
        sincos,
        q,
        v,
        &[],
        cv.as_mut_slice(),
    );
    &data.cv
}

/// The bias torque `C(q, v) v + g(q)`, written to `data.nle`.
pub fn bias<'a>(model: &Model, data: &'a mut Data, q: &[f64], v: &[f64]) -> &'a DVector<f64> {
    debug_assert_eq!(q.len(), model.nv, "q has the wrong length");
    debug_assert_eq!(v.len(), model.nv, "v has the wrong length");
    debug_assert_eq!(data.nv(), model.nv, "data was made for another model");
    let Data {
        li_m_i,
        v: vs,
        a,
        f,
        nle,
        sincos,
        ..
    } = data;
    pass::<true, false, true>(
        model,
        li_m_i,
        vs,
        a,
        f,
        sincos,
        q,
        v,
        &[],
        nle.as_mut_slice(),
    );
    &data.nle
}
