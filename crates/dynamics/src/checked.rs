//! The algorithms with their argument lengths checked, returning [`SizeError`] instead of
//! panicking. The unchecked functions only check in debug builds.

use crate::{Data, Model, SizeError};
use nalgebra::{DMatrix, DVector};

fn len(what: &'static str, x: &[f64], expected: usize) -> Result<(), SizeError> {
    if x.len() == expected {
        Ok(())
    } else {
        Err(SizeError {
            what,
            expected,
            got: x.len(),
        })
    }
}

fn data(model: &Model, data: &Data) -> Result<(), SizeError> {
    if data.nv() == model.nv() {
        Ok(())
    } else {
        Err(SizeError {
            what: "data (nv)",
            expected: model.nv(),
            got: data.nv(),
        })
    }
}

pub fn rnea<'a>(
    model: &Model,
    d: &'a mut Data,
    q: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'a DVector<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    len("v", v, model.nv())?;
    len("a", a, model.nv())?;
    Ok(crate::rnea(model, d, q, v, a))
}

pub fn crba<'a>(model: &Model, d: &'a mut Data, q: &[f64]) -> Result<&'a DMatrix<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    Ok(crate::crba(model, d, q))
}

pub fn aba<'a>(
    model: &Model,
    d: &'a mut Data,
    q: &[f64],
    v: &[f64],
    tau: &[f64],
) -> Result<&'a DVector<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    len("v", v, model.nv())?;
    len("tau", tau, model.nv())?;
    Ok(crate::aba(model, d, q, v, tau))
}

pub fn gravity_torque<'a>(
    model: &Model,
    d: &'a mut Data,
    q: &[f64],
) -> Result<&'a DVector<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    Ok(crate::gravity_torque(model, d, q))
}

pub fn coriolis<'a>(
    model: &Model,
    d: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'a DVector<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    len("v", v, model.nv())?;
    Ok(crate::coriolis(model, d, q, v))
}

pub fn bias<'a>(
    model: &Model,
    d: &'a mut Data,
    q: &[f64],
    v: &[f64],
) -> Result<&'a DVector<f64>, SizeError> {
    data(model, d)?;
    len("q", q, model.nv())?;
    len("v", v, model.nv())?;
    Ok(crate::bias(model, d, q, v))
}
