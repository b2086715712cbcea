//! Helpers shared by the tests.

use oaca_dynamics::Model;
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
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

/// The tests' random number generator, from a fixed seed.
pub fn seeded(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// Uniform in `[lo, hi)`.
pub fn uniform(rng: &mut impl RngCore, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * ((rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
}

/// A random state (q within limits or ±π, v, a in ±1.5).
pub fn random_state(model: &Model, rng: &mut impl RngCore) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut q = Vec::new();
    for j in model.joints() {
        let l = &j.limits;
        let (lo, hi) = l.sampling_range();
        q.push(uniform(rng, lo, hi));
    }
    let v = (0..model.nv()).map(|_| uniform(rng, -1.5, 1.5)).collect();
    let a = (0..model.nv()).map(|_| uniform(rng, -1.5, 1.5)).collect();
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
