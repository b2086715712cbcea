//! `oaca dynamics`: every quantity of a robot at one state, as the JSON object other tools
//! read; one state from the flags, or one per line of a file.

use crate::args::{DynamicsArgs, Numbers};
use anyhow::Context;
use nalgebra::DMatrix;
use oaca_robot::Robot;
use serde::{Deserialize, Serialize};
use std::io::{BufRead, Write};

/// A state to evaluate; `tau` is optional and adds forward dynamics.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Query {
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    #[serde(default)]
    tau: Option<Vec<f64>>,
}

#[derive(Clone, Debug, Serialize)]
struct Answer {
    joints: Vec<String>,
    /// Inverse dynamics at (q, v, a).
    tau: Vec<f64>,
    mass_matrix: Vec<Vec<f64>>,
    gravity_torque: Vec<f64>,
    /// Coriolis/centrifugal plus gravity torque.
    bias: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    qdd: Option<Vec<f64>>,
}

/// A query that cannot be evaluated, by the vector's name.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
enum QueryError {
    #[error("{name} needs {expected} values (joints {joints}), got {got}")]
    Length {
        name: &'static str,
        expected: usize,
        joints: String,
        got: usize,
    },
    #[error("{name}[{index}] is not finite")]
    NonFinite { name: &'static str, index: usize },
}

pub fn run(args: &DynamicsArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let mut robot = args.robot.load(args.gravity)?.model();
    let mut emit = |query: &Query| -> anyhow::Result<()> {
        let a = answer(robot.as_mut(), query)?;
        let json = serde_json::to_string(&a).expect("an answer serialises");
        Ok(writeln!(out, "{json}")?)
    };
    let Some(path) = &args.batch else {
        let list = |v: &Option<Numbers>| v.clone().map(|Numbers(x)| x).unwrap_or_default();
        return emit(&Query {
            q: list(&args.q),
            v: list(&args.v),
            a: list(&args.a),
            tau: args.tau.clone().map(|Numbers(t)| t),
        });
    };
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let at = || format!("{} line {}", path.display(), i + 1);
        let line = line.with_context(at)?;
        if line.trim().is_empty() {
            continue;
        }
        let query: Query = serde_json::from_str(&line).with_context(at)?;
        emit(&query).with_context(at)?;
    }
    Ok(())
}

/// Evaluates `query` on `robot`, after checking lengths and finiteness by name.
fn answer(robot: &mut dyn Robot, query: &Query) -> Result<Answer, QueryError> {
    let n = robot.dof();
    let mut vectors = vec![("q", &query.q), ("v", &query.v), ("a", &query.a)];
    if let Some(tau) = &query.tau {
        vectors.push(("tau", tau));
    }
    for (name, v) in vectors {
        if v.len() != n {
            return Err(QueryError::Length {
                name,
                expected: n,
                joints: robot.joint_names().join(", "),
                got: v.len(),
            });
        }
        if let Some(index) = v.iter().position(|x| !x.is_finite()) {
            return Err(QueryError::NonFinite { name, index });
        }
    }
    let mut tau = vec![0.0; n];
    robot.inverse_dynamics(&query.q, &query.v, &query.a, &mut tau);
    let mut b = DMatrix::zeros(n, n);
    robot.mass_matrix(&query.q, &mut b);
    let mut gravity_torque = vec![0.0; n];
    robot.gravity(&query.q, &mut gravity_torque);
    let mut bias = vec![0.0; n];
    robot.bias(&query.q, &query.v, &mut bias);
    let qdd = query.tau.as_ref().map(|t| {
        let mut qdd = vec![0.0; n];
        robot.forward_dynamics(&query.q, &query.v, t, &mut qdd);
        qdd
    });
    Ok(Answer {
        joints: robot.joint_names().to_vec(),
        tau,
        mass_matrix: (0..n)
            .map(|i| (0..n).map(|j| b[(i, j)]).collect())
            .collect(),
        gravity_torque,
        bias,
        qdd,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use oaca_robot::TwoLinkArm;

    #[test]
    fn answers_are_consistent() {
        let mut arm = TwoLinkArm::default();
        let q = Query {
            q: vec![0.3, 0.5],
            v: vec![1.0, -1.0],
            a: vec![0.5, 2.0],
            tau: None,
        };
        let first = answer(&mut arm, &q).unwrap();
        let q2 = Query {
            tau: Some(first.tau.clone()),
            ..q
        };
        let second = answer(&mut arm, &q2).unwrap();
        let qdd = second.qdd.unwrap();
        assert!((qdd[0] - 0.5).abs() < 1e-10 && (qdd[1] - 2.0).abs() < 1e-10);
        assert_eq!(first.mass_matrix[0][1], first.mass_matrix[1][0]);
    }

    #[test]
    fn bad_queries_are_named() {
        let mut arm = TwoLinkArm::default();
        let q = Query {
            q: vec![0.3],
            v: vec![1.0, -1.0],
            a: vec![0.5, 2.0],
            tau: None,
        };
        assert!(answer(&mut arm, &q)
            .unwrap_err()
            .to_string()
            .starts_with("q needs 2"));
        let q = Query {
            q: vec![0.3, f64::NAN],
            v: vec![1.0, -1.0],
            a: vec![0.5, 2.0],
            tau: None,
        };
        assert_eq!(
            answer(&mut arm, &q).unwrap_err(),
            QueryError::NonFinite {
                name: "q",
                index: 1
            }
        );
    }
}
