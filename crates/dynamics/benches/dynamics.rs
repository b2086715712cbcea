//! Criterion benchmarks of RNEA, CRBA and ABA on the two-link arm, UR5 and Panda
//! (`cargo bench -p oaca-dynamics`). Robots whose URDF is missing are skipped.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_dynamics::bench::random_states;
use oaca_dynamics::{aba, crba, rnea, Data, Model};
use std::hint::black_box;
use std::path::PathBuf;

const STATES: usize = 256;

fn robots() -> Vec<(String, Model)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("urdf");
    let mut out = Vec::new();
    for (name, file) in [
        ("two_link", "two_link.urdf"),
        ("ur5", "ur5_robot.urdf"),
        ("panda", "panda.urdf"),
    ] {
        match Model::from_urdf_file(dir.join(file)) {
            Ok(model) => out.push((name.to_owned(), model)),
            Err(e) => eprintln!("skipping {name}: {e}"),
        }
    }
    out
}

fn dynamics(c: &mut Criterion) {
    for (name, model) in robots() {
        let nv = model.nv();
        let [qs, vs, acc, taus] = random_states(&model, STATES, 1);
        let mut data = Data::new(&model);
        let at = |x: &[f64], s: usize| -> Vec<f64> { x[s * nv..(s + 1) * nv].to_vec() };
        let states: Vec<[Vec<f64>; 4]> = (0..STATES)
            .map(|s| [at(&qs, s), at(&vs, s), at(&acc, s), at(&taus, s)])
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
