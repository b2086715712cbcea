//! `oaca.Controller`: the cycle API, one period at a time, for a loop the caller runs.

use crate::arrays::{value_error, vector, Floats};
use crate::config::limits_config;
use crate::law::law_name;
use crate::robot::PyRobot;
use numpy::PyArray1;
use oaca_controller::{
    ControlError, Controller, ControllerParams, Input, Kind, Output, Signal, Space,
};
use oaca_lab::error::ConfigError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::Mutex;

/// A controller's error, with the argument it is about.
fn argument_error(e: ControlError) -> PyErr {
    let signal = match &e {
        ControlError::Length { signal, .. } | ControlError::NonFinite { signal } => Some(*signal),
        ControlError::SingularJacobian { .. } => Some(Signal::JointPosition),
    };
    let argument = match signal {
        Some(Signal::JointPosition) => "q",
        Some(Signal::JointVelocity) => "dq",
        Some(Signal::ReferencePosition) => "ref_pos",
        Some(Signal::ReferenceVelocity) => "ref_vel",
        Some(Signal::ReferenceAcceleration) => "ref_acc",
        _ => return value_error(e),
    };
    value_error(format!("{argument}: {e}"))
}

/// A controller's parameter error, worded as a config's.
fn config_error(e: impl Into<ConfigError>) -> PyErr {
    value_error(e.into())
}

/// A keyword that takes one number for every axis, or a list of one per axis.
fn one_or_per_axis(key: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Vec<f64>>> {
    let Some(v) = value else { return Ok(None) };
    match v.extract::<f64>() {
        Ok(x) => Ok(Some(vec![x])),
        Err(_) => v.extract::<Vec<f64>>().map(Some).map_err(|_| {
            value_error(format!(
                "controller.{key}: expected a number or a list of numbers"
            ))
        }),
    }
}

struct Cycle {
    controller: Box<dyn Controller>,
    /// Allocated once, written every period.
    output: Output,
}

/// A controller for `robot`, called once per control period by a loop of the caller's: an
/// external simulator or a robot. The keywords are a config's `[controller]` keys, with
/// `period` and `limits` (a dict of `[limits]`: `torque`, `position`, `velocity`, each a
/// list, `"urdf"` or `"none"`; unset ones take the URDF's values, as in a config). The
/// checks and their messages are the config's.
///
/// `kind` is `"oaca"` or `"pd"` (computed torque on the robot's model, OACA keeping the
/// limits itself, PD left to the plant's clipping), or `"ij-pd"` / `"ij-pid"` (the
/// independent-joint baselines, tuned at `posture`). `space="task"` controls the tool
/// point; a redundant arm's null space then pulls towards `posture`.
#[pyclass(frozen, name = "Controller", module = "oaca")]
pub struct PyController {
    /// `"oaca"`, `"pd"`, `"ij-pd"` or `"ij-pid"`.
    #[pyo3(get)]
    kind: &'static str,
    /// `"joint"` or `"task"`.
    #[pyo3(get)]
    space: &'static str,
    /// The number of joints: the length of `q`, `dq` and `tau`.
    #[pyo3(get)]
    dof: usize,
    /// The number of axes in the controller's space: the length of the reference's vectors.
    #[pyo3(get)]
    axes: usize,
    /// The control period (s) each torque is held over.
    #[pyo3(get)]
    period: f64,
    cycle: Mutex<Cycle>,
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (
        robot, kind="oaca", *, alpha, period, space="joint", accel_bound=None,
        position_tolerance=1e-6, margin=0.0, disturbance=None, plan_floor=false, damping=None,
        limits=None, posture=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: &PyRobot,
        kind: &str,
        alpha: f64,
        period: f64,
        space: &str,
        accel_bound: Option<&Bound<'_, PyAny>>,
        position_tolerance: f64,
        margin: f64,
        disturbance: Option<&Bound<'_, PyAny>>,
        plan_floor: bool,
        damping: Option<f64>,
        limits: Option<&Bound<'_, PyDict>>,
        posture: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let named = |key: &str, e: oaca_controller::UnknownName| {
            value_error(format!("controller.{key}: {e}"))
        };
        let kind: Kind = kind.parse().map_err(|e| named("kind", e))?;
        let space: Space = space.parse().map_err(|e| named("space", e))?;
        let params = ControllerParams {
            accel_bound: one_or_per_axis("accel_bound", accel_bound)?,
            disturbance: one_or_per_axis("disturbance", disturbance)?,
            ..ControllerParams::new(kind, alpha, period)
                .space(space)
                .position_tolerance(position_tolerance)
                .margin(margin)
                .plan_floor(plan_floor)
                .damping(damping)
        };
        params.validate().map_err(config_error)?;
        let limits = oaca_lab::controller::limits(&robot.arm, &limits_config(limits)?)
            .map_err(config_error)?;
        let controller = params
            .limits(Some(limits))
            .posture(posture)
            .build(robot.arm.model())
            .map_err(config_error)?;
        let output = Output::for_controller(controller.as_ref());
        Ok(Self {
            kind: kind.name(),
            space: controller.space().name(),
            dof: controller.dof(),
            axes: controller.axes(),
            period: controller.period(),
            cycle: Mutex::new(Cycle { controller, output }),
        })
    }

    /// Forgets every period so far: the controller is as new (OACA's axes remember the
    /// last period, a PID its integral).
    fn reset(&self) {
        let mut cycle = self.cycle.lock().unwrap_or_else(|e| e.into_inner());
        cycle.controller.reset();
    }

    /// One period: the joint state `q`, `dq` (`dof` values each) and the reference's
    /// position, velocity and acceleration in the controller's space (`axes` values each).
    /// Returns `(tau, laws)`: the joint torques to hold over the period, and the law each
    /// axis applied (names from `oaca.LAWS`).
    fn update<'py>(
        &self,
        py: Python<'py>,
        q: Floats,
        dq: Floats,
        ref_pos: Floats,
        ref_vel: Floats,
        ref_acc: Floats,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyTuple>)> {
        let (q, dq) = (vector("q", &q)?, vector("dq", &dq)?);
        let (ref_pos, ref_vel, ref_acc) = (
            vector("ref_pos", &ref_pos)?,
            vector("ref_vel", &ref_vel)?,
            vector("ref_acc", &ref_acc)?,
        );
        let input = Input {
            q,
            dq,
            ref_pos,
            ref_vel,
            ref_acc,
        };
        let mut cycle = self.cycle.lock().unwrap_or_else(|e| e.into_inner());
        let Cycle { controller, output } = &mut *cycle;
        controller.update(&input, output).map_err(argument_error)?;
        let tau = PyArray1::from_slice(py, &output.tau);
        let laws = PyTuple::new(py, output.laws.iter().map(|&l| law_name(py, l)))?;
        Ok((tau, laws))
    }

    fn __repr__(&self) -> String {
        format!(
            "<oaca.Controller {} in {} space: {} joints, {} axes, period {} s>",
            self.kind, self.space, self.dof, self.axes, self.period
        )
    }
}
