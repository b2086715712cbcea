//! `oaca.Oaca` and `oaca.StatefulOaca`: the per-axis law in error space.

use crate::arrays::{array, check_finite, filled, shape_text, value_error, Floats};
use numpy::{PyArray1, PyArrayMethods};
use oaca_control::{Law, Oaca, OacaCommand, OacaParams, StatefulOaca};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

/// Arrays of at least this many states are computed with the GIL released.
const DETACH_AT: usize = 1024;

/// `oaca.LAWS`: the law names, indexed by the codes `update_many` returns.
pub fn law_names(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    PyTuple::new(py, Law::ALL.iter().map(|l| l.name()))
}

/// The law's name as an interned Python string.
pub fn law_name(py: Python<'_>, law: Law) -> &Bound<'_, PyString> {
    match law {
        Law::Pd => pyo3::intern!(py, "pd"),
        Law::Cea => pyo3::intern!(py, "cea"),
        Law::Stop => pyo3::intern!(py, "stop"),
        Law::Saturated => pyo3::intern!(py, "saturated"),
        Law::Pid => pyo3::intern!(py, "pid"),
        Law::Band => pyo3::intern!(py, "band"),
    }
}

fn build(
    alpha: f64,
    period: f64,
    accel_bound: Option<f64>,
    position_tolerance: f64,
    margin: f64,
    disturbance: f64,
) -> PyResult<Oaca> {
    OacaParams {
        accel_bound: accel_bound.unwrap_or(f64::INFINITY),
        position_tolerance,
        margin,
        disturbance,
        ..OacaParams::new(alpha, period)
    }
    .build()
    .map_err(value_error)
}

fn check_state(e: f64, de: f64) -> PyResult<()> {
    check_finite("e", &[e], &[])?;
    check_finite("de", &[de], &[])
}

/// `update`'s command for the finite state `(e, de)`, as `(dde, law name)`.
fn command<'py>(
    py: Python<'py>,
    e: f64,
    de: f64,
    update: impl FnOnce(f64, f64) -> OacaCommand,
) -> PyResult<(f64, Bound<'py, PyString>)> {
    check_state(e, de)?;
    let c = update(e, de);
    Ok((c.error_acceleration, law_name(py, c.law).clone()))
}

/// The commands for the states `(e, de)`, one per element, computed by `update`.
fn update_many<'py>(
    py: Python<'py>,
    e: Floats,
    de: Floats,
    mut update: impl FnMut(f64, f64) -> OacaCommand + Send,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let shape = e.shape;
    if de.shape != shape {
        return Err(value_error(format!(
            "e and de must have the same shape, got {} and {}",
            shape_text(&shape),
            shape_text(&de.shape)
        )));
    }
    let (e, de) = (e.values, de.values);
    check_finite("e", &e, &shape)?;
    check_finite("de", &de, &shape)?;
    let (mut dde, mut laws) = (filled(e.len(), 0.0)?, filled(e.len(), 0u8)?);
    let mut compute = || {
        for (k, (&e, &de)) in e.iter().zip(de.iter()).enumerate() {
            let c = update(e, de);
            dde[k] = c.error_acceleration;
            laws[k] = c.law as u8;
        }
    };
    if e.len() >= DETACH_AT {
        py.detach(compute)
    } else {
        compute()
    }
    let laws = PyArray1::from_vec(py, laws)
        .reshape(shape.clone())?
        .into_any();
    Ok((array(py, dde, &shape)?, laws))
}

/// OACA on one axis, stateless: `update(e, de)` gives the error acceleration `dde` to hold
/// over the coming period and the law that chose it.
///
/// `alpha` is the critically damped gain (1/s), `period` the control period (s), with
/// `alpha * period <= 1`. `accel_bound` bounds `|dde|` (None: no bound); within
/// `position_tolerance` of zero, with `|de| <= alpha` times it, the axis counts as arrived
/// and PD applies; `margin` (0 to 0.5) holds back a share of the braking bound for model
/// error; `disturbance` bounds an acceleration error the stops are planned for (below
/// `(1 - margin) * accel_bound`): they end in a band of `Oaca.band` around zero.
#[pyclass(frozen, name = "Oaca", module = "oaca")]
pub struct PyOaca {
    law: Oaca,
    // The law's parameters, copied out for Python's attributes.
    #[pyo3(get)]
    alpha: f64,
    #[pyo3(get)]
    period: f64,
    /// `inf` when there is no bound.
    #[pyo3(get)]
    accel_bound: f64,
    #[pyo3(get)]
    position_tolerance: f64,
    #[pyo3(get)]
    margin: f64,
    #[pyo3(get)]
    disturbance: f64,
    /// The band a stop ends in under the disturbance, and the most it crosses zero by.
    #[pyo3(get)]
    band: f64,
}

impl From<Oaca> for PyOaca {
    fn from(law: Oaca) -> Self {
        Self {
            alpha: law.alpha(),
            period: law.period(),
            accel_bound: law.accel_bound(),
            position_tolerance: law.position_tolerance(),
            margin: law.margin(),
            disturbance: law.disturbance(),
            band: law.band(),
            law,
        }
    }
}

#[pymethods]
impl PyOaca {
    #[new]
    #[pyo3(signature = (
        alpha, period, accel_bound=None, position_tolerance=0.0, margin=0.0, disturbance=0.0
    ))]
    fn new(
        alpha: f64,
        period: f64,
        accel_bound: Option<f64>,
        position_tolerance: f64,
        margin: f64,
        disturbance: f64,
    ) -> PyResult<Self> {
        build(
            alpha,
            period,
            accel_bound,
            position_tolerance,
            margin,
            disturbance,
        )
        .map(Self::from)
    }

    /// `(dde, law)` for the error `e` and its rate `de`; `law` is one of `oaca.LAWS`.
    fn update<'py>(
        &self,
        py: Python<'py>,
        e: f64,
        de: f64,
    ) -> PyResult<(f64, Bound<'py, PyString>)> {
        command(py, e, de, |e, de| self.law.update(e, de))
    }

    /// `update` on every element of the arrays `e` and `de` (same shape): `(dde, laws)`,
    /// `laws` as uint8 codes into `oaca.LAWS`.
    fn update_many<'py>(
        &self,
        py: Python<'py>,
        e: Floats,
        de: Floats,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let law = self.law;
        update_many(py, e, de, move |e, de| law.update(e, de))
    }

    /// Whether the state `(e, de)` is in the region where the law avoids a crossing.
    fn covers(&self, e: f64, de: f64) -> PyResult<bool> {
        check_state(e, de)?;
        Ok(self.law.covers(e, de))
    }

    fn __repr__(&self) -> String {
        repr("Oaca", &self.law)
    }
}

fn repr(class: &str, o: &Oaca) -> String {
    let bound = if o.accel_bound().is_finite() {
        o.accel_bound().to_string()
    } else {
        "None".to_string()
    };
    format!(
        "oaca.{class}(alpha={}, period={}, accel_bound={bound}, position_tolerance={}, margin={}, \
         disturbance={})",
        o.alpha(),
        o.period(),
        o.position_tolerance(),
        o.margin(),
        o.disturbance()
    )
}

/// OACA on one axis with one period of memory, the axis every controller runs: it finishes
/// a stop the last period began. Call `update` once per period, in order; the parameters
/// are `Oaca`'s.
#[pyclass(name = "StatefulOaca", module = "oaca")]
pub struct PyStatefulOaca(StatefulOaca);

#[pymethods]
impl PyStatefulOaca {
    #[new]
    #[pyo3(signature = (
        alpha, period, accel_bound=None, position_tolerance=0.0, margin=0.0, disturbance=0.0
    ))]
    fn new(
        alpha: f64,
        period: f64,
        accel_bound: Option<f64>,
        position_tolerance: f64,
        margin: f64,
        disturbance: f64,
    ) -> PyResult<Self> {
        build(
            alpha,
            period,
            accel_bound,
            position_tolerance,
            margin,
            disturbance,
        )
        .map(|o| Self(StatefulOaca::new(o)))
    }

    /// `(dde, law)` for this period's error `e` and rate `de`.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        e: f64,
        de: f64,
    ) -> PyResult<(f64, Bound<'py, PyString>)> {
        let axis = &mut self.0;
        command(py, e, de, |e, de| axis.update(e, de))
    }

    /// `update` on the elements of `e` and `de` in order, as successive periods (C order for
    /// arrays of more than one dimension): `(dde, laws)` as `Oaca.update_many` gives them.
    fn update_many<'py>(
        &mut self,
        py: Python<'py>,
        e: Floats,
        de: Floats,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let axis = &mut self.0;
        update_many(py, e, de, |e, de| axis.update(e, de))
    }

    /// Forgets the last period: the next `update` starts afresh.
    fn reset(&mut self) {
        self.0 = StatefulOaca::new(*self.0.law());
    }

    /// The stateless law this axis runs.
    #[getter]
    fn law(&self) -> PyOaca {
        PyOaca::from(*self.0.law())
    }

    fn __repr__(&self) -> String {
        repr("StatefulOaca", self.0.law())
    }
}
