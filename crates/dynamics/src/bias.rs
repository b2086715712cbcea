//! The velocity and gravity terms of the equations of motion, by RNEA with some terms
//! switched off: `g(q)`, `C(q, v) v` and their sum (Pinocchio's "non-linear effects").

use crate::rnea::{run, Output};
use crate::{Data, Model};
use nalgebra::DVector;

/// The gravity torque `g(q)`, written to `data.g`.
pub fn gravity_torque<'a>(model: &Model, data: &'a mut Data, q: &[f64]) -> &'a DVector<f64> {
    run::<false, false, true>(model, data, q, &[], &[], Output::G)
}

/// The Coriolis and centrifugal torque `C(q, v) v`, written to `data.cv`.
pub fn coriolis<'a>(model: &Model, data: &'a mut Data, q: &[f64], v: &[f64]) -> &'a DVector<f64> {
    run::<true, false, false>(model, data, q, v, &[], Output::Cv)
}

/// The bias torque `C(q, v) v + g(q)`, written to `data.nle`.
pub fn bias<'a>(model: &Model, data: &'a mut Data, q: &[f64], v: &[f64]) -> &'a DVector<f64> {
    run::<true, false, true>(model, data, q, v, &[], Output::Nle)
}
