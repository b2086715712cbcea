//! Helpers shared by the tests.

use oaca_dynamics::bench::SplitMix64;
use oaca_dynamics::Model;
use std::path::PathBuf;

pub fn urdf_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("urdf")
        .join(file)
}

pub fn load(file: &str) -> Model {
    Model::from_urdf_file(urdf_path(file)).unwrap_or_else(|e| panic!("{file}: {e}"))
}

/// The test robots that every generic property is checked on.
pub const ALL: [&str; 6] = [
    "two_link.urdf",
    "three_dof.urdf",
    "branched.urdf",
    "prismatic.urdf",
    "ur5_robot.urdf",
    "panda.urdf",
];

/// A random state (q within limits or ±π, v, a in ±1.5).
pub fn random_state(model: &Model, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = Vec::new();
    for j in model.joints() {
        let l = &j.limits;
        let (lo, hi) = l.sampling_range();
        q.push(rng.uniform(lo, hi));
    }
    let v = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let a = (0..model.nv()).map(|_| rng.uniform(-1.5, 1.5)).collect();
    (q, v, a)
}

/// max |x - y| / max(1, max |y|)
pub fn rel_err(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len());
    let scale = y.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    x.iter()
        .zip(y)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / scale
}
