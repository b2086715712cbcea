//! Energy balance: under zero torque total energy is conserved (RK4 drift bounded); with
//! joint damping it decreases at the dissipated power; g(q) is the gradient of the
//! potential; ½ vᵀ M v is the kinetic energy.

use crate::common::{load, random_state, rel_err, seeded, ALL};
use nalgebra::DVector;
use oaca_dynamics::*;

fn energy(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> f64 {
    kinetic_energy(model, data, q, v) + potential_energy(model, data, q)
}

/// One RK4 step of q̈ = aba(q, v, τ(v)) with τ = −D v.
fn rk4(model: &Model, data: &mut Data, damping: &[f64], q: &mut [f64], v: &mut [f64], dt: f64) {
    let n = q.len();
    let f = |data: &mut Data, q: &[f64], v: &[f64]| -> Vec<f64> {
        let tau: Vec<f64> = v.iter().zip(damping).map(|(x, d)| -d * x).collect();
        aba(model, data, q, v, &tau).as_slice().to_vec()
    };
    let axpy = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + h * b).collect()
    };
    let a1 = f(data, q, v);
    let (q2, v2) = (axpy(q, v, dt / 2.0), axpy(v, &a1, dt / 2.0));
    let a2 = f(data, &q2, &v2);
    let (q3, v3) = (axpy(q, &v2, dt / 2.0), axpy(v, &a2, dt / 2.0));
    let a3 = f(data, &q3, &v3);
    let (q4, v4) = (axpy(q, &v3, dt), axpy(v, &a3, dt));
    let a4 = f(data, &q4, &v4);
    for i in 0..n {
        q[i] += dt / 6.0 * (v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        v[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
    }
}

fn geared(file: &str) -> Model {
    let mut model = load(file);
    for j in 0..model.nv() {
        model.set_rotor(j, 2e-3, 30.0).unwrap();
    }
    model
}

#[test]
fn energy_is_conserved_without_torque() {
    let mut rng = seeded(3);
    for (name, model) in [
        ("two_link", load("two_link.urdf")),
        ("three_dof", load("three_dof.urdf")),
        ("three_dof geared", geared("three_dof.urdf")),
        ("branched", load("branched.urdf")),
        ("prismatic", load("prismatic.urdf")),
        ("ur5", load("ur5_robot.urdf")),
        ("ur5 geared", geared("ur5_robot.urdf")),
    ] {
        let mut data = Data::new(&model);
        let (mut q, mut v, _) = random_state(&model, &mut rng);
        let zero = vec![0.0; model.nv()];
        let e0 = energy(&model, &mut data, &q, &v);
        let scale = kinetic_energy(&model, &mut data, &q, &v)
            + model.total_mass() * model.gravity().norm()
            + 1.0;
        let mut worst = 0.0f64;
        for _ in 0..2000 {
            rk4(&model, &mut data, &zero, &mut q, &mut v, 5e-4);
            worst = worst.max((energy(&model, &mut data, &q, &v) - e0).abs());
        }
        assert!(
            worst < 1e-6 * scale,
            "{name}: energy drift {worst:e} (scale {scale})"
        );
    }
}

#[test]
fn damping_dissipates_energy_at_the_damping_power() {
    let mut rng = seeded(5);
    for file in ["three_dof.urdf", "prismatic.urdf", "branched.urdf"] {
        let model = load(file);
        let mut damping: Vec<f64> = model.joints().iter().map(|j| j.damping).collect();
        if damping.iter().all(|d| *d == 0.0) {
            damping = vec![0.3; model.nv()];
        }
        let mut data = Data::new(&model);
        let (mut q, mut v, _) = random_state(&model, &mut rng);
        let dt = 5e-4;
        let mut e = energy(&model, &mut data, &q, &v);
        let e0 = e;
        let mut dissipated = 0.0;
        for _ in 0..2000 {
            let p0: f64 = v.iter().zip(&damping).map(|(x, d)| d * x * x).sum();
            rk4(&model, &mut data, &damping, &mut q, &mut v, dt);
            let p1: f64 = v.iter().zip(&damping).map(|(x, d)| d * x * x).sum();
            dissipated += 0.5 * dt * (p0 + p1);
            let e1 = energy(&model, &mut data, &q, &v);
            assert!(e1 <= e + 1e-9, "{file}: energy rose from {e} to {e1}");
            e = e1;
        }
        assert!(e < e0, "{file}: no energy was dissipated");
        let err = (e0 - e - dissipated).abs();
        assert!(
            err < 1e-3 * (e0 - e).abs() + 1e-9,
            "{file}: lost {} but dissipated {dissipated}",
            e0 - e
        );
    }
}

#[test]
fn gravity_torque_is_the_gradient_of_the_potential() {
    let mut rng = seeded(9);
    for file in ALL {
        let model = load(file);
        let mut data = Data::new(&model);
        let (q, _, _) = random_state(&model, &mut rng);
        let g = gravity_torque(&model, &mut data, &q).clone();
        let h = 1e-6;
        let grad: Vec<f64> = (0..model.nv())
            .map(|k| {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                (potential_energy(&model, &mut data, &qp)
                    - potential_energy(&model, &mut data, &qm))
                    / (2.0 * h)
            })
            .collect();
        assert!(
            rel_err(g.as_slice(), &grad) < 1e-7,
            "{file}: {g} vs {grad:?}"
        );
    }
}

#[test]
fn kinetic_energy_is_half_v_m_v() {
    let mut rng = seeded(13);
    for file in ALL {
        for model in [load(file), geared(file)] {
            let mut data = Data::new(&model);
            let (q, v, _) = random_state(&model, &mut rng);
            let m = crba(&model, &mut data, &q).clone();
            let vv = DVector::from_column_slice(&v);
            let expected = 0.5 * vv.dot(&(&m * &vv));
            let t = kinetic_energy(&model, &mut data, &q, &v);
            assert!(
                (t - expected).abs() < 1e-12 * (1.0 + expected),
                "{file}: {t} vs {expected}"
            );
        }
    }
}
