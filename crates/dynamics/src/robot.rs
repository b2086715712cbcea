//! [`UrdfRobot`]: a URDF model behind the project's [`Robot`] trait, with a tool point
//! on one link.

use crate::{
    aba, bias, crba, frame_jacobian, frame_jacobian_dot_v, gravity_torque, point_position, rnea,
};
use crate::{Data, Model, ModelError};
use nalgebra::{DMatrix, Vector3};
use oaca_robot::Robot;

/// A [`Model`] with its [`Data`] and a tool point: `task_dim() == 3`, the tool position,
/// Jacobian and `J̇ q̇` are those of `offset` (in the tool link's frame), in world axes.
#[derive(Clone, Debug)]
pub struct UrdfRobot {
    model: Model,
    data: Data,
    names: Vec<String>,
    tool_link: usize,
    tool_offset: Vector3<f64>,
}

impl UrdfRobot {
    /// The tool is the origin of the last link in depth-first order.
    pub fn new(model: Model) -> Self {
        let data = Data::new(&model);
        let names = model.joint_names();
        let tool_link = model.last_link();
        Self {
            model,
            data,
            names,
            tool_link,
            tool_offset: Vector3::zeros(),
        }
    }

    pub fn from_urdf_file(path: impl AsRef<std::path::Path>) -> Result<Self, ModelError> {
        Ok(Self::new(Model::from_urdf_file(path)?))
    }

    pub fn from_urdf_str(xml: &str) -> Result<Self, ModelError> {
        Ok(Self::new(Model::from_urdf_str(xml)?))
    }

    /// Puts the tool at `offset` in the frame of the link named `link`.
    pub fn with_tool(mut self, link: &str, offset: Vector3<f64>) -> Result<Self, ModelError> {
        self.set_tool(link, offset)?;
        Ok(self)
    }

    pub fn set_tool(&mut self, link: &str, offset: Vector3<f64>) -> Result<(), ModelError> {
        let l = self.model.find_link(link)?;
        crate::model::finite3(&crate::model::link_element(link), "tool offset", &offset)?;
        self.tool_link = l;
        self.tool_offset = offset;
        Ok(())
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// For parameter overrides; they never change the sizes, so the workspace stays valid.
    pub fn model_mut(&mut self) -> &mut Model {
        &mut self.model
    }

    /// The workspace of the last computation.
    pub fn data(&self) -> &Data {
        &self.data
    }

    pub fn tool_link(&self) -> &str {
        &self.model.links()[self.tool_link].name
    }

    pub fn tool_offset(&self) -> Vector3<f64> {
        self.tool_offset
    }
}

impl Robot for UrdfRobot {
    fn dof(&self) -> usize {
        self.model.nv()
    }

    fn joint_names(&self) -> &[String] {
        &self.names
    }

    fn task_dim(&self) -> usize {
        3
    }

    fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64]) {
        tau.copy_from_slice(rnea(&self.model, &mut self.data, q, v, a).as_slice());
    }

    fn mass_matrix(&mut self, q: &[f64], b: &mut DMatrix<f64>) {
        b.copy_from(crba(&self.model, &mut self.data, q));
    }

    fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        out.copy_from_slice(bias(&self.model, &mut self.data, q, v).as_slice());
    }

    fn gravity(&mut self, q: &[f64], out: &mut [f64]) {
        out.copy_from_slice(gravity_torque(&self.model, &mut self.data, q).as_slice());
    }

    fn forward_dynamics(&mut self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64]) {
        qdd.copy_from_slice(aba(&self.model, &mut self.data, q, v, tau).as_slice());
    }

    fn tool_position(&mut self, q: &[f64], x: &mut [f64]) {
        let p = point_position(
            &self.model,
            &mut self.data,
            q,
            self.tool_link,
            &self.tool_offset,
        );
        x.copy_from_slice(p.as_slice());
    }

    fn tool_jacobian(&mut self, q: &[f64], j: &mut DMatrix<f64>) {
        let jac = frame_jacobian(
            &self.model,
            &mut self.data,
            q,
            self.tool_link,
            &self.tool_offset,
        );
        j.copy_from(&jac.rows(0, 3));
    }

    fn tool_jacobian_dot_v(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        let a = frame_jacobian_dot_v(
            &self.model,
            &mut self.data,
            q,
            v,
            self.tool_link,
            &self.tool_offset,
        );
        out.copy_from_slice(&a.as_slice()[..3]);
    }
}
