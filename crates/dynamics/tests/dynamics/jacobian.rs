//! Kinematics against finite differences: the point Jacobian (linear and angular rows),
//! and J̇ v against the derivative of J(q(t)) v along q̇ = v.

use crate::common::{load, random_state, seeded, ALL};
use nalgebra::{Matrix3, Vector3};
use oaca_dynamics::*;

/// The angular velocity vector of R(t) from R(t+h) and R(t−h): skew part of Ṙ Rᵀ.
fn angular_rate(rp: &Matrix3<f64>, rm: &Matrix3<f64>, r: &Matrix3<f64>, h: f64) -> Vector3<f64> {
    let w = (rp - rm) / (2.0 * h) * r.transpose();
    Vector3::new(
        w[(2, 1)] - w[(1, 2)],
        w[(0, 2)] - w[(2, 0)],
        w[(1, 0)] - w[(0, 1)],
    ) * 0.5
}

#[test]
fn jacobian_matches_finite_differences() {
    let mut rng = seeded(21);
    for file in ALL {
        let model = load(file);
        let mut data = Data::new(&model);
        for link in 0..model.links().len() {
            let (q, _, _) = random_state(&model, &mut rng);
            let point = Vector3::new(0.03, -0.02, 0.05);
            let j = frame_jacobian(&model, &mut data, &q, link, &point).clone();
            let r = link_pose(&model, &mut data, &q, link).rot;
            let h = 1e-6;
            for k in 0..model.nv() {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[k] += h;
                qm[k] -= h;
                let pp = point_position(&model, &mut data, &qp, link, &point);
                let rp = link_pose(&model, &mut data, &qp, link).rot;
                let pm = point_position(&model, &mut data, &qm, link, &point);
                let rm = link_pose(&model, &mut data, &qm, link).rot;
                let lin = (pp - pm) / (2.0 * h);
                let ang = angular_rate(&rp, &rm, &r, h);
                for i in 0..3 {
                    assert!(
                        (j[(i, k)] - lin[i]).abs() < 1e-8,
                        "{file} link {link}: J[{i},{k}]"
                    );
                    assert!(
                        (j[(i + 3, k)] - ang[i]).abs() < 1e-8,
                        "{file} link {link}: J[{},{k}]",
                        i + 3
                    );
                }
            }
        }
    }
}

#[test]
fn jacobian_dot_v_matches_finite_differences() {
    let mut rng = seeded(23);
    for file in ALL {
        let model = load(file);
        let mut data = Data::new(&model);
        let link = model.last_link();
        let point = Vector3::new(0.01, 0.04, -0.02);
        for _ in 0..5 {
            let (q, v, _) = random_state(&model, &mut rng);
            let jdv = frame_jacobian_dot_v(&model, &mut data, &q, &v, link, &point);
            let h = 1e-6;
            let qp: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x + h * y).collect();
            let qm: Vec<f64> = q.iter().zip(&v).map(|(x, y)| x - h * y).collect();
            let vv = nalgebra::DVector::from_column_slice(&v);
            let jp = frame_jacobian(&model, &mut data, &qp, link, &point) * &vv;
            let jm = frame_jacobian(&model, &mut data, &qm, link, &point) * &vv;
            let fd = (jp - jm) / (2.0 * h);
            for i in 0..6 {
                assert!(
                    (jdv[i] - fd[i]).abs() < 1e-7 * (1.0 + fd[i].abs()),
                    "{file}: J̇v[{i}] {} vs {}",
                    jdv[i],
                    fd[i]
                );
            }
        }
    }
}

#[test]
fn link_poses_follow_the_chain() {
    // Two-link arm: link frames at the joints, tip at a1 c1 + a2 c12.
    let model = load("two_link.urdf");
    let mut data = Data::new(&model);
    let q = [0.4, -1.1];
    let tip = model.find_link("tip").unwrap();
    let p = link_pose(&model, &mut data, &q, tip);
    let (x, y) = (
        q[0].cos() + (q[0] + q[1]).cos(),
        q[0].sin() + (q[0] + q[1]).sin(),
    );
    assert!((p.trans - Vector3::new(x, y, 0.0)).norm() < 1e-14);
    let expected = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), q[0] + q[1]);
    assert!((p.rot - expected.matrix()).abs().max() < 1e-14);
    let motor = model.find_link("motor2").unwrap();
    let pm = link_pose(&model, &mut data, &q, motor);
    assert!((pm.trans - Vector3::new(q[0].cos(), q[0].sin(), 0.0)).norm() < 1e-14);
    // The base link is fixed, and its Jacobian is zero.
    let base = model.find_link("base").unwrap();
    assert_eq!(link_pose(&model, &mut data, &q, base), Se3::identity());
    assert!(
        frame_jacobian(&model, &mut data, &q, base, &Vector3::x())
            .abs()
            .max()
            == 0.0
    );
    // Every link frame is orthonormal.
    for file in ALL {
        let model = load(file);
        let mut data = Data::new(&model);
        let (q, _, _) = random_state(&model, &mut seeded(1));
        forward_kinematics(&model, &mut data, &q);
        for l in 0..model.links().len() {
            let r = link_placement(&model, &data, l).rot;
            assert!(
                (r * r.transpose() - Matrix3::identity()).abs().max() < 1e-14,
                "{file} link {l}"
            );
        }
    }
}
