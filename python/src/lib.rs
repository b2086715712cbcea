//! `oaca._oaca`, the compiled core of the Python package `oaca`: the per-axis law, the
//! dynamics of a robot, the controller's cycle API, runs and sweeps. `python/oaca/` wraps
//! it; `docs` and the stubs in `python/oaca/_oaca.pyi` describe the Python API.
//!
//! Every input array is taken as float64 (lists and other dtypes are converted), checked
//! for its shape and for NaN or infinity, and every error is a `ValueError` or `TypeError`
//! naming the argument or the config key. Long computations release the GIL.

mod arrays;
mod config;
mod controller;
mod law;
mod robot;
mod runs;

use pyo3::prelude::*;

#[pymodule]
fn _oaca(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("LAWS", law::law_names(m.py())?)?;
    m.add_class::<law::PyOaca>()?;
    m.add_class::<law::PyStatefulOaca>()?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<controller::PyController>()?;
    m.add_function(wrap_pyfunction!(runs::run_config, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run_sweep, m)?)?;
    Ok(())
}
