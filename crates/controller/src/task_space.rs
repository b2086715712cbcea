//! Joint accelerations from task-space ones (`docs/paper.md` §6):
//! `q̈* = J⁺ (ẍ* − J̇ q̇)` with `J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹`, which is `J⁻¹` for a square
//! Jacobian and `λ = 0`, plus a null-space posture term on a redundant arm.

use crate::cycle::ControlError;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// A joint posture that a redundant arm is drawn to in the Jacobian's null space.
#[derive(Clone, Debug)]
pub struct Posture {
    pub q: Vec<f64>,
    pub kp: f64,
    pub kd: f64,
}

/// The scratch space of the task-space map, sized once for the robot.
#[derive(Clone, Debug)]
pub(crate) struct TaskWork {
    /// The tool Jacobian at the sample, and the tool point.
    pub(crate) j: DMatrix<f64>,
    pub(crate) x: Vec<f64>,
    /// `J̇ q̇`.
    pub(crate) jdv: Vec<f64>,
    /// The posture acceleration `z`, `J z`, and `J⁺ J z`.
    null: Vec<f64>,
    jz: Vec<f64>,
    projected: Vec<f64>,
}

impl TaskWork {
    pub(crate) fn new(task: usize, dof: usize) -> Self {
        Self {
            j: DMatrix::zeros(task, dof),
            x: vec![0.0; task],
            jdv: vec![0.0; task],
            null: vec![0.0; dof],
            jz: vec![0.0; task],
            projected: vec![0.0; dof],
        }
    }

    /// `qdd = J⁺ axis_acc` plus the posture term, with `J` at `q` (already in `self.j`) and
    /// `axis_acc` already less `J̇ q̇`.
    pub(crate) fn joint_accelerations(
        &mut self,
        damping2: f64,
        posture: Option<&Posture>,
        q: &[f64],
        dq: &[f64],
        axis_acc: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), ControlError> {
        damped_pseudo_inverse(&self.j, damping2, axis_acc, qdd)?;
        if let Some(p) = posture {
            // Add (I - J⁺J) z: the posture acceleration z less what the task would see of it.
            for k in 0..q.len() {
                self.null[k] = p.kp * (p.q[k] - q[k]) - p.kd * dq[k];
            }
            for a in 0..self.x.len() {
                self.jz[a] = (0..q.len()).map(|k| self.j[(a, k)] * self.null[k]).sum();
            }
            damped_pseudo_inverse(&self.j, damping2, &self.jz, &mut self.projected)?;
            for k in 0..q.len() {
                qdd[k] += self.null[k] - self.projected[k];
            }
        }
        Ok(())
    }
}

/// `out = Jᵀ (J Jᵀ + λ² I)⁻¹ r` for a Jacobian of at most three rows, without allocating.
fn damped_pseudo_inverse(
    j: &DMatrix<f64>,
    damping2: f64,
    r: &[f64],
    out: &mut [f64],
) -> Result<(), ControlError> {
    let (rows, cols) = j.shape();
    let mut jjt = Matrix3::identity();
    for a in 0..rows {
        for b in 0..rows {
            let dot: f64 = (0..cols).map(|k| j[(a, k)] * j[(b, k)]).sum();
            jjt[(a, b)] = dot + if a == b { damping2 } else { 0.0 };
        }
    }
    // Relative to the scale of the rows×rows block, so the test does not depend on units.
    let block = jjt.view((0, 0), (rows, rows));
    let det = block.determinant();
    let scale = block.trace() / rows as f64;
    if det.is_nan() || det.abs() <= 1e-12 * scale.powi(rows as i32) {
        return Err(ControlError::SingularJacobian { det });
    }
    let inv = jjt
        .try_inverse()
        .ok_or(ControlError::SingularJacobian { det })?;
    let mut rv = Vector3::zeros();
    rv.as_mut_slice()[..rows].copy_from_slice(r);
    let y = inv * rv;
    for (k, o) in out.iter_mut().enumerate() {
        *o = (0..rows).map(|a| j[(a, k)] * y[a]).sum();
    }
    Ok(())
}
