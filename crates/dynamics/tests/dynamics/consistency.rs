//! The algorithms agree with each other: M symmetric positive definite, ABA inverts RNEA,
//! CRBA columns are RNEA on unit accelerations minus the bias, the power balance
//! vᵀ Ṁ v = 2 vᵀ C v, on every test robot, with and without rotor coupling.

use crate::common::{load, random_state, rel_err, seeded, ALL};
use nalgebra::{DMatrix, DVector};
use oaca_dynamics::*;
use proptest::prelude::*;

/// Every test robot, then the same robots with a geared rotor on every joint.
fn models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for file in ALL {
        let model = load(file);
        let mut geared = model.clone();
        for j in 0..geared.nv() {
            geared
                .set_rotor(j, 1e-3 * (j + 1) as f64, 20.0 + 10.0 * j as f64)
                .unwrap();
        }
        out.push((file.to_owned(), model));
        out.push((format!("{file} with rotors"), geared));
    }
    out
}

fn check_state(name: &str, model: &Model, data: &mut Data, q: &[f64], v: &[f64], a: &[f64]) {
    let nv = model.nv();
    let m = crba(model, data, q).clone();
    assert_eq!(m, m.transpose(), "{name}: M not symmetric");
    assert!(
        m.clone().cholesky().is_some(),
        "{name}: M not positive definite"
    );

    let tau = rnea(model, data, q, v, a).clone();
    let b = bias(model, data, q, v).clone();
    // CRBA = RNEA(unit acceleration) − bias, column by column.
    for k in 0..nv {
        let mut e = vec![0.0; nv];
        e[k] = 1.0;
        let col = rnea(model, data, q, v, &e) - &b;
        let err = rel_err(col.as_slice(), m.column(k).as_slice());
        assert!(
            err < 1e-11,
            "{name}: column {k} of M differs from RNEA by {err:e}"
        );
    }
    // τ = M a + bias.
    let av = DVector::from_column_slice(a);
    let err = rel_err(tau.as_slice(), (&m * &av + &b).as_slice());
    assert!(err < 1e-11, "{name}: rnea ≠ M a + bias ({err:e})");
    // ABA inverts RNEA, and equals M⁻¹ (τ − bias).
    let qdd = aba(model, data, q, v, tau.as_slice()).clone();
    let err = rel_err(qdd.as_slice(), a);
    assert!(err < 1e-9, "{name}: aba(rnea(a)) ≠ a ({err:e})");
    let tau2: Vec<f64> = (0..nv).map(|k| (k as f64 * 0.7).sin() * 3.0).collect();
    let qdd = aba(model, data, q, v, &tau2).clone();
    let direct = m
        .clone()
        .cholesky()
        .unwrap()
        .solve(&(DVector::from_column_slice(&tau2) - &b));
    let err = rel_err(qdd.as_slice(), direct.as_slice());
    assert!(err < 1e-9, "{name}: aba ≠ M⁻¹(τ − bias) ({err:e})");
    // bias = C v + g, rnea(q, 0, 0) = g.
    let g = gravity_torque(model, data, q).clone();
    let cv = coriolis(model, data, q, v).clone();
    assert!(
        rel_err(b.as_slice(), (&cv + &g).as_slice()) < 1e-12,
        "{name}: bias ≠ C v + g"
    );
    let zeros = vec![0.0; nv];
    assert!(
        rel_err(
            rnea(model, data, q, &zeros, &zeros).as_slice(),
            g.as_slice()
        ) < 1e-12
    );
    // C v is quadratic in v.
    let v2: Vec<f64> = v.iter().map(|x| 2.0 * x).collect();
    let cv2 = coriolis(model, data, q, &v2).clone();
    assert!(
        rel_err(cv2.as_slice(), (&cv * 4.0).as_slice()) < 1e-12,
        "{name}: C v not quadratic"
    );
    // Power balance: vᵀ Ṁ v = 2 vᵀ C v, with Ṁ by central differences along v.
    let h = 1e-6;
    let qp: Vec<f64> = q.iter().zip(v).map(|(x, y)| x + h * y).collect();
    let qm: Vec<f64> = q.iter().zip(v).map(|(x, y)| x - h * y).collect();
    let mp = crba(model, data, &qp).clone();
    let mdot: DMatrix<f64> = (mp - crba(model, data, &qm)) / (2.0 * h);
    let vv = DVector::from_column_slice(v);
    let lhs = vv.dot(&(&mdot * &vv));
    let rhs = 2.0 * vv.dot(&cv);
    let scale = 1.0 + lhs.abs().max(rhs.abs()) + vv.dot(&(&m * &vv));
    assert!(
        (lhs - rhs).abs() < 1e-6 * scale,
        "{name}: vᵀ Ṁ v = {lhs}, 2 vᵀ C v = {rhs}"
    );
}

#[test]
fn algorithms_agree_on_random_states() {
    let mut rng = seeded(7);
    for (name, model) in models() {
        let mut data = Data::new(&model);
        for _ in 0..20 {
            let (q, v, a) = random_state(&model, &mut rng);
            check_state(&name, &model, &mut data, &q, &v, &a);
        }
    }
}

#[test]
fn armature_adds_to_the_diagonal_only() {
    let mut rng = seeded(11);
    for file in ALL {
        let model = load(file);
        let mut with = model.clone();
        let arm: Vec<f64> = (0..model.nv()).map(|j| 0.1 + 0.05 * j as f64).collect();
        for (j, &x) in arm.iter().enumerate() {
            with.set_armature(j, x).unwrap();
            assert_eq!(with.armature(j), x);
        }
        let (mut d0, mut d1) = (Data::new(&model), Data::new(&with));
        let (q, v, a) = random_state(&model, &mut rng);
        let diff = crba(&with, &mut d1, &q) - crba(&model, &mut d0, &q);
        let expected = DMatrix::from_diagonal(&DVector::from_vec(arm.clone()));
        assert!((diff - expected).abs().max() < 1e-12, "{file}");
        let dtau = rnea(&with, &mut d1, &q, &v, &a) - rnea(&model, &mut d0, &q, &v, &a);
        let expected: Vec<f64> = arm.iter().zip(&a).map(|(x, y)| x * y).collect();
        assert!(rel_err(dtau.as_slice(), &expected) < 1e-12, "{file}");
        // Armature does not change the bias.
        let db = bias(&with, &mut d1, &q, &v) - bias(&model, &mut d0, &q, &v);
        assert!(db.abs().max() < 1e-12, "{file}");
    }
}

#[test]
fn a_base_rotor_is_plain_armature() {
    // A rotor on the fixed base has no parent motion to couple to.
    let mut model = load("two_link.urdf");
    model.set_rotor(0, 0.01, 100.0).unwrap();
    assert_eq!(model.armature(0), 100.0 * 100.0 * 0.01);
    let mut plain = load("two_link.urdf");
    plain.set_armature(0, 100.0).unwrap();
    let (mut d0, mut d1) = (Data::new(&model), Data::new(&plain));
    let q = [0.3, -0.8];
    let v = [1.2, -0.4];
    let a = [0.5, 2.0];
    let e = rel_err(
        rnea(&model, &mut d0, &q, &v, &a).as_slice(),
        rnea(&plain, &mut d1, &q, &v, &a).as_slice(),
    );
    assert!(e < 1e-14);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    #[test]
    fn consistency_holds_for_random_states_of_the_panda_with_rotors(
        q in proptest::collection::vec(-2.8f64..2.8, 9),
        v in proptest::collection::vec(-3.0f64..3.0, 9),
        a in proptest::collection::vec(-5.0f64..5.0, 9),
        rotor in 0.0f64..0.05,
        ratio in 1.0f64..150.0,
    ) {
        let mut model = load("panda.urdf");
        for j in 0..7 {
            model.set_rotor(j, rotor, ratio).unwrap();
        }
        let mut data = Data::new(&model);
        check_state("panda (proptest)", &model, &mut data, &q, &v, &a);
    }

    #[test]
    fn consistency_holds_for_random_states_of_the_branched_tree(
        q in proptest::collection::vec(-3.0f64..3.0, 6),
        v in proptest::collection::vec(-3.0f64..3.0, 6),
        a in proptest::collection::vec(-5.0f64..5.0, 6),
    ) {
        let model = load("branched.urdf");
        let mut data = Data::new(&model);
        check_state("branched (proptest)", &model, &mut data, &q, &v, &a);
    }
}
