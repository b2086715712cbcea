//! Criterion benchmarks of RNEA, CRBA and ABA on the two-link arm, UR5 and Panda
//! (`cargo bench -p oaca-dynamics`). Robots whose URDF is missing are skipped.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_dynamics::{aba, crba, rnea, Data, Model};
use std::hint::black_box;

// The tests' helpers: the URDF directory and the random states.
#[allow(dead_code)]
#[path = "../tests/dynamics/common.rs"]
mod common;

const STATES: usize = 256;

fn robots() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    for (name, file) in [
        ("two_link", "two_link.urdf"),
        ("ur5", "ur5_robot.urdf"),
        ("panda", "panda.urdf"),
    ] {
        match Model::from_urdf_file(common::urdf_path(file)) {
            Ok(model) => out.push((name.to_owned(), model)),
            Err(e) => eprintln!("skipping {name}: {e}"),
        }
    }
    out
}

fn dynamics(c: &mut Criterion) {
    for (name, model) in robots() {
        let mut data = Data::new(&model);
        let mut rng = common::seeded(1);
        // ABA's torques are RNEA's, so that it returns the state's acceleration.
        let states: Vec<[Vec<f64>; 4]> = (0..STATES)
            .map(|_| {
                let (q, v, a) = common::random_state(&model, &mut rng);
                let tau = rnea(&model, &mut data, &q, &v, &a).as_slice().to_vec();
                [q, v, a, tau]
            })
            .collect();
        let mut group = c.benchmark_group(name);
        let mut k = 0;
        group.bench_function("rnea", |b| {
            b.iter(|| {
                let [q, v, a, _] = &states[k % STATES];
                k += 1;
                black_box(rnea(
                    &model,
                    &mut data,
                    black_box(q),
                    black_box(v),
                    black_box(a),
                ));
            })
        });
        group.bench_function("crba", |b| {
            b.iter(|| {
                let [q, ..] = &states[k % STATES];
                k += 1;
                black_box(crba(&model, &mut data, black_box(q)));
            })
        });
        group.bench_function("aba", |b| {
            b.iter(|| {
                let [q, v, _, tau] = &states[k % STATES];
                k += 1;
                black_box(aba(
                    &model,
                    &mut data,
                    black_box(q),
                    black_box(v),
                    black_box(tau),
                ));
            })
        });
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = dynamics
}
criterion_main!(benches);
