//! `oaca.Robot`: a robot's rigid-body dynamics and kinematics, one state or a batch.

use crate::arrays::{
    array, batch, filled, result_shape, same_rows, value_error, ArrayResult, Batch, Floats,
};
use crate::config::limits_config;
use nalgebra::{DMatrix, DVector, Vector3};
use oaca_dynamics::{aba, crba, frame_jacobian, gravity_torque, link_pose, rnea, Data, Model, Se3};
use oaca_lab::config::RobotConfig;
use oaca_lab::robot::LoadedRobot;
use oaca_robot::{Robot, TwoLinkArm, TwoLinkParams};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

/// The name of the two-link arm's only frame, its tool point.
const TWO_LINK_TOOL: &str = "tool";

/// One thread's scratch space for the robot's model.
#[allow(clippy::large_enum_variant)]
enum Workspace {
    Urdf(Data),
    /// The closed-form arm keeps its scratch space inside.
    TwoLink(TwoLinkArm),
}

/// The model and a workspace, as one state's computation sees them.
enum Dynamics<'a> {
    Urdf {
        model: &'a Model,
        data: &'a mut Data,
    },
    TwoLink(&'a mut TwoLinkArm),
}

fn workspace(arm: &LoadedRobot, model: Option<&Model>) -> Workspace {
    match (model, arm) {
        (Some(model), _) => Workspace::Urdf(Data::new(model)),
        (None, LoadedRobot::TwoLink(p)) => Workspace::TwoLink(TwoLinkArm::new(*p)),
        (None, LoadedRobot::Urdf(_)) => unreachable!("a URDF robot keeps its model"),
    }
}

/// A URDF robot's `rnea` or `aba`: `(q, v, x)` to an `nv` vector.
type UrdfVector = for<'d> fn(&Model, &'d mut Data, &[f64], &[f64], &[f64]) -> &'d DVector<f64>;
/// The two-link arm's `inverse_dynamics` or `forward_dynamics`: `(q, v, x)` into the last.
type TwoLinkVector = fn(&mut TwoLinkArm, &[f64], &[f64], &[f64], &mut [f64]);

/// Batches of at least this many states are spread over every core.
const PARALLEL_AT: usize = 256;

/// A frame `fk` and `jacobian` can name.
#[derive(Clone, Copy)]
enum Frame {
    /// A URDF link's frame, by index.
    Link(usize),
    /// The tool point: the tool link's axes at the tool point.
    Tool,
}

/// A robot's dynamics: the paper's two-link arm (`Robot.two_link()`) or a URDF robot
/// (`Robot.from_urdf(path)`), the same models `oaca run` loads.
///
/// Every method takes one state, as vectors of `nv` values, or a batch, as `(N, nv)`
/// arrays, and returns one result or `N` of them (the batch first). A batch is computed
/// with the GIL released.
#[pyclass(frozen, name = "Robot", module = "oaca")]
pub struct PyRobot {
    pub arm: LoadedRobot,
    /// A URDF robot's model, shared by the threads of a batch.
    model: Option<Model>,
    /// The moving joints, in the order of every vector.
    #[pyo3(get)]
    joint_names: Vec<String>,
    /// The frames `fk` and `jacobian` can name.
    #[pyo3(get)]
    links: Vec<String>,
    /// The number of joint positions.
    #[pyo3(get)]
    nq: usize,
    /// The number of joint velocities, the length of every vector.
    #[pyo3(get)]
    nv: usize,
    /// The workspace of one-state calls, made once.
    workspace: Mutex<Workspace>,
}

impl PyRobot {
    fn new(arm: LoadedRobot) -> Self {
        let model = match &arm {
            LoadedRobot::TwoLink(_) => None,
            LoadedRobot::Urdf(r) => Some(r.model().clone()),
        };
        let links = match &model {
            None => vec![TWO_LINK_TOOL.to_string()],
            Some(m) => m.links().iter().map(|l| l.name.clone()).collect(),
        };
        let dof = arm.model();
        Self {
            joint_names: dof.joint_names().to_vec(),
            nq: model.as_ref().map_or(dof.dof(), Model::nq),
            nv: dof.dof(),
            workspace: Mutex::new(workspace(&arm, model.as_ref())),
            arm,
            model,
            links,
        }
    }

    fn new_workspace(&self) -> Workspace {
        workspace(&self.arm, self.model.as_ref())
    }

    fn dynamics<'a>(&'a self, workspace: &'a mut Workspace) -> Dynamics<'a> {
        match workspace {
            Workspace::Urdf(data) => Dynamics::Urdf {
                model: self.model.as_ref().expect("a URDF robot keeps its model"),
                data,
            },
            Workspace::TwoLink(arm) => Dynamics::TwoLink(arm),
        }
    }

    fn frame(&self, link: Option<&str>) -> PyResult<Frame> {
        let Some(name) = link else {
            return Ok(Frame::Tool);
        };
        match &self.arm {
            LoadedRobot::TwoLink(_) if name == TWO_LINK_TOOL => Ok(Frame::Tool),
            LoadedRobot::TwoLink(_) => Err(value_error(format!(
                "link: the two-link arm has one frame, \"{TWO_LINK_TOOL}\" (its tool point), not \"{name}\""
            ))),
            LoadedRobot::Urdf(r) => r.model().find_link(name).map(Frame::Link).map_err(|e| {
                value_error(format!("link: {e} (the links are in Robot.links)"))
            }),
        }
    }

    /// `f` on each state of the batches `inputs` (each `nv` wide, at most three), writing a
    /// result of `item` shape; the results in one array, the batch first. A batch runs with
    /// the GIL released, a large one on every core.
    fn each<'py>(
        &self,
        py: Python<'py>,
        inputs: &[(&str, &Floats)],
        item: &[usize],
        f: impl Fn(Dynamics, &[&[f64]], &mut [f64]) + Send + Sync,
    ) -> ArrayResult<'py> {
        let batches = inputs
            .iter()
            .map(|&(name, a)| batch(name, a, self.nv))
            .collect::<PyResult<Vec<Batch>>>()?;
        let named: Vec<(&str, &Batch)> = inputs.iter().map(|i| i.0).zip(&batches).collect();
        let rows = same_rows(&named)?;
        let size: usize = item.iter().product();
        let len = (batches[0].len())
            .checked_mul(size)
            .ok_or_else(|| PyMemoryError::new_err("the result is too large"))?;
        let mut out = filled(len, 0.0)?;
        let nv = self.nv;
        let state = |workspace: &mut Workspace, k: usize, result: &mut [f64]| {
            let mut x: [&[f64]; 3] = [&[]; 3];
            for (x, b) in x.iter_mut().zip(&batches) {
                *x = &b.values[k * nv..(k + 1) * nv];
            }
            f(self.dynamics(workspace), &x[..batches.len()], result);
        };
        match rows {
            None => {
                let mut workspace = self.workspace.lock().unwrap_or_else(|e| e.into_inner());
                state(&mut workspace, 0, &mut out);
            }
            Some(0) => {}
            Some(n) => py.detach(|| {
                // Threads of this call only: a pool kept between calls would not survive
                // a fork, and a forked child would wait on it for ever.
                let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
                let threads = cores.min(n / PARALLEL_AT).max(1);
                let rows = n.div_ceil(threads);
                let block = |first: usize, out: &mut [f64]| {
                    let mut workspace = self.new_workspace();
                    for (k, r) in out.chunks_exact_mut(size).enumerate() {
                        state(&mut workspace, first + k, r);
                    }
                };
                // The blocks no thread could be had for, done here afterwards.
                let mut left = Vec::new();
                std::thread::scope(|s| {
                    let mut blocks = out.chunks_mut(rows * size).enumerate();
                    let (_, mine) = blocks.next().expect("a batch has a row");
                    for (t, theirs) in blocks {
                        let spawned = std::thread::Builder::new()
                            .spawn_scoped(s, move || block(t * rows, theirs));
                        if spawned.is_err() {
                            left.push(t);
                        }
                    }
                    block(0, mine);
                });
                for t in left {
                    let end = ((t + 1) * rows * size).min(out.len());
                    block(t * rows, &mut out[t * rows * size..end]);
                }
            }),
        }
        array(py, out, &result_shape(rows, item))
    }

    /// `rnea` and `aba`: `urdf`, or the two-link arm's `two_link`, on each state of the
    /// three batches `(q, v, x)`, each state's result an `nv` vector.
    fn each_vector<'py>(
        &self,
        py: Python<'py>,
        inputs: &[(&str, &Floats); 3],
        urdf: UrdfVector,
        two_link: TwoLinkVector,
    ) -> ArrayResult<'py> {
        self.each(py, inputs, &[self.nv], |d, x, out| match d {
            Dynamics::Urdf { model, data } => {
                out.copy_from_slice(urdf(model, data, x[0], x[1], x[2]).as_slice())
            }
            Dynamics::TwoLink(arm) => two_link(arm, x[0], x[1], x[2], out),
        })
    }
}

/// `m` (column-major) into `out`, row-major.
fn rows_of(m: &DMatrix<f64>, out: &mut [f64]) {
    let cols = m.ncols();
    for i in 0..m.nrows() {
        for j in 0..cols {
            out[i * cols + j] = m[(i, j)];
        }
    }
}

/// A placement as a 4×4 homogeneous matrix, row-major.
fn homogeneous(x: &Se3, out: &mut [f64]) {
    for i in 0..3 {
        for j in 0..3 {
            out[4 * i + j] = x.rot[(i, j)];
        }
        out[4 * i + 3] = x.trans[i];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

/// The two-link arm's tool point: in the x-y plane, its axes turned by `q1 + q2` about z.
fn two_link_tool(arm: &TwoLinkArm, q: &[f64]) -> Se3 {
    let tip = arm.tip(q);
    Se3::new(
        *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), q[0] + q[1]).matrix(),
        Vector3::new(tip.x, tip.y, 0.0),
    )
}

#[pymethods]
impl PyRobot {
    /// A robot from a URDF file. `gravity` is the world's gravity vector (m/s²); `tool`
    /// names the link that carries the tool point (default: the last link) and
    /// `tool_offset` the point in its frame (m), as `[robot]` in a config.
    #[staticmethod]
    #[pyo3(signature = (path, gravity=(0.0, 0.0, -9.81), tool=None, tool_offset=None))]
    #[pyo3(text_signature = "(path, gravity=(0.0, 0.0, -9.81), tool=None, tool_offset=None)")]
    fn from_urdf(
        path: PathBuf,
        gravity: (f64, f64, f64),
        tool: Option<String>,
        tool_offset: Option<(f64, f64, f64)>,
    ) -> PyResult<Self> {
        let config = RobotConfig {
            urdf: Some(path),
            gravity: Some(vec![gravity.0, gravity.1, gravity.2]),
            tool,
            tool_offset: tool_offset.map(|o| vec![o.0, o.1, o.2]),
            ..RobotConfig::default()
        };
        LoadedRobot::load(&config)
            .map(Self::new)
            .map_err(value_error)
    }

    /// The article's two-link planar arm (closed-form dynamics, with its motors), moving in
    /// the x-y plane with gravity `(0, -g, 0)`.
    #[staticmethod]
    #[pyo3(signature = (gravity=oaca_robot::GRAVITY))]
    #[pyo3(text_signature = "(gravity=9.81)")]
    fn two_link(gravity: f64) -> PyResult<Self> {
        let params = TwoLinkParams {
            g: gravity,
            ..TwoLinkParams::default()
        };
        params
            .validate()
            .map_err(|e| value_error(format!("gravity: {e}")))?;
        Ok(Self::new(LoadedRobot::TwoLink(params)))
    }

    /// Inverse dynamics: `tau = M(q) a + C(q, v) v + g(q)`.
    fn rnea<'py>(&self, py: Python<'py>, q: Floats, v: Floats, a: Floats) -> ArrayResult<'py> {
        let inputs = [("q", &q), ("v", &v), ("a", &a)];
        self.each_vector(py, &inputs, rnea, TwoLinkArm::inverse_dynamics)
    }

    /// The joint-space mass matrix `M(q)`, `(nv, nv)`.
    fn crba<'py>(&self, py: Python<'py>, q: Floats) -> ArrayResult<'py> {
        let n = self.nv;
        self.each(py, &[("q", &q)], &[n, n], move |d, x, out| match d {
            Dynamics::Urdf { model, data } => rows_of(crba(model, data, x[0]), out),
            // The closed form, without a matrix allocated per state.
            Dynamics::TwoLink(arm) => {
                let m = arm.b(x[0]);
                out.copy_from_slice(&[m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]]);
            }
        })
    }

    /// Forward dynamics: `qdd = M(q)^-1 (tau - C(q, v) v - g(q))`.
    fn aba<'py>(&self, py: Python<'py>, q: Floats, v: Floats, tau: Floats) -> ArrayResult<'py> {
        let inputs = [("q", &q), ("v", &v), ("tau", &tau)];
        self.each_vector(py, &inputs, aba, TwoLinkArm::forward_dynamics)
    }

    /// The gravity torque `g(q)`.
    fn gravity<'py>(&self, py: Python<'py>, q: Floats) -> ArrayResult<'py> {
        self.each(py, &[("q", &q)], &[self.nv], |d, x, out| match d {
            Dynamics::Urdf { model, data } => {
                out.copy_from_slice(gravity_torque(model, data, x[0]).as_slice())
            }
            Dynamics::TwoLink(arm) => Robot::gravity(arm, x[0], out),
        })
    }

    /// The world placement of a frame as a 4×4 homogeneous matrix: the link `link`'s
    /// frame, or with `link=None` the tool point (the tool link's axes at the tool point).
    #[pyo3(signature = (q, link=None))]
    fn fk<'py>(&self, py: Python<'py>, q: Floats, link: Option<&str>) -> ArrayResult<'py> {
        let frame = self.frame(link)?;
        let tool = self.tool();
        self.each(py, &[("q", &q)], &[4, 4], move |d, x, out| {
            let placement = match (d, frame) {
                (Dynamics::Urdf { model, data }, Frame::Link(l)) => link_pose(model, data, x[0], l),
                (Dynamics::Urdf { model, data }, Frame::Tool) => {
                    let (l, offset) = tool.expect("a URDF robot has a tool");
                    let mut p = link_pose(model, data, x[0], l);
                    p.trans = p.act_point(&offset);
                    p
                }
                (Dynamics::TwoLink(arm), _) => two_link_tool(arm, x[0]),
            };
            homogeneous(&placement, out)
        })
    }

    /// The Jacobian `(6, nv)` of a frame's origin, rows `[v; w]` in world axes (Pinocchio's
    /// `LOCAL_WORLD_ALIGNED`): the link `link`, or with `link=None` the tool point.
    #[pyo3(signature = (q, link=None))]
    fn jacobian<'py>(&self, py: Python<'py>, q: Floats, link: Option<&str>) -> ArrayResult<'py> {
        let frame = self.frame(link)?;
        let tool = self.tool();
        let n = self.nv;
        self.each(py, &[("q", &q)], &[6, n], move |d, x, out| {
            match (d, frame) {
                (Dynamics::Urdf { model, data }, frame) => {
                    let (l, point) = match frame {
                        Frame::Link(l) => (l, Vector3::zeros()),
                        Frame::Tool => tool.expect("a URDF robot has a tool"),
                    };
                    rows_of(frame_jacobian(model, data, x[0], l, &point), out)
                }
                (Dynamics::TwoLink(arm), _) => {
                    let j = arm.jacobian(x[0]);
                    out.fill(0.0);
                    for c in 0..2 {
                        out[c] = j[(0, c)];
                        out[n + c] = j[(1, c)];
                        // Both joints turn about z.
                        out[5 * n + c] = 1.0;
                    }
                }
            }
        })
    }

    /// The limits a controller keeps and the plant enforces, resolved as `[limits]` in a
    /// config: `limits` is a dict of `torque`, `position` and `velocity` (each a list,
    /// `"urdf"` or `"none"`; unset ones take the URDF's values). Returns a dict of arrays:
    /// `torque` and `velocity` bound `|tau|` and `|dq|`, `lower` and `upper` bound `q`;
    /// infinite where there is no limit.
    #[pyo3(signature = (limits=None))]
    fn limits<'py>(
        &self,
        py: Python<'py>,
        limits: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let l = oaca_lab::controller::limits(&self.arm, &limits_config(limits)?)
            .map_err(value_error)?;
        let d = PyDict::new(py);
        for (name, values) in [
            ("torque", l.torque),
            ("lower", l.lower),
            ("upper", l.upper),
            ("velocity", l.velocity),
        ] {
            d.set_item(name, array(py, values, &[self.nv])?)?;
        }
        Ok(d)
    }

    fn __repr__(&self) -> String {
        match &self.arm {
            LoadedRobot::TwoLink(_) => "oaca.Robot.two_link()".to_string(),
            LoadedRobot::Urdf(r) => format!(
                "<oaca.Robot {:?}: {} joints, tool {:?}>",
                r.model().name(),
                self.nv,
                r.tool_link()
            ),
        }
    }
}

impl PyRobot {
    /// A URDF robot's tool link and point.
    fn tool(&self) -> Option<(usize, Vector3<f64>)> {
        match &self.arm {
            LoadedRobot::TwoLink(_) => None,
            LoadedRobot::Urdf(r) => Some((
                r.model()
                    .find_link(r.tool_link())
                    .expect("the tool link exists"),
                r.tool_offset(),
            )),
        }
    }
}
