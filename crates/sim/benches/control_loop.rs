//! One controller update and one simulated control period of the two-link arm.
//!
//! `cargo bench -p oaca-sim` (release, thin LTO, one codegen unit). The controller
//! benches use a state in the middle of an approach, so OACA runs its full decision.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_control::{Law, Oaca, OacaAxis};
use oaca_robot::TwoLinkArm;
use oaca_sim::{ComputedTorque, Controller, ErrorLaw, Output, Plant, Reference, Space};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let (alpha, h) = (40.0, 1e-3);
    let law = Oaca::new(alpha, h).unwrap();

    let mut g = c.benchmark_group("per-axis law");
    g.bench_function("oaca, PD branch", |b| {
        b.iter(|| law.update(black_box(0.5), black_box(-1.0)))
    });
    g.bench_function("oaca, CEA branch", |b| {
        b.iter(|| law.update(black_box(0.5), black_box(-30.0)))
    });
    // PD would accelerate into a state that cannot stop within the bound: the halving
    // and averaging run in full.
    let bounded = law.with_accel_bound(16.3).unwrap();
    assert_eq!(bounded.update(0.5, -4.0).law, Law::Bisected);
    assert_eq!(law.update(0.5, -30.0).law, Law::Cea);
    g.bench_function("oaca, bisected branch", |b| {
        b.iter(|| bounded.update(black_box(0.5), black_box(-4.0)))
    });
    let mut axis = OacaAxis::new(law);
    g.bench_function("oaca axis (with memory)", |b| {
        b.iter(|| axis.update(black_box(0.5), black_box(-1.0)))
    });
    g.finish();

    let arm = TwoLinkArm::default();
    let (q, dq) = ([0.3, 1.1], [0.5, -0.4]);
    let (pos, vel, acc) = ([0.5, 0.9], [0.1, 0.2], [0.0, 0.0]);
    let reference = Reference {
        pos: &pos,
        vel: &vel,
        acc: &acc,
    };
    let mut out = Output::new(2, 2);

    let mut g = c.benchmark_group("two-link controller update");
    for (name, space, law) in [
        ("oaca joint", Space::Joint, ErrorLaw::oaca([law; 2])),
        ("pd joint", Space::Joint, ErrorLaw::Pd { alpha }),
        ("oaca task", Space::Task, ErrorLaw::oaca([law; 2])),
    ] {
        let mut ctl = ComputedTorque::new(name, arm.clone(), space, law)
            .unwrap()
            .with_period(h);
        let task_ref = Reference {
            pos: &[1.2, 0.8],
            ..reference
        };
        let r = if space == Space::Task {
            task_ref
        } else {
            reference
        };
        g.bench_function(name, |b| {
            b.iter(|| {
                ctl.update(black_box(&q), black_box(&dq), &r, &mut out)
                    .unwrap()
            })
        });
    }
    g.finish();

    let mut plant = Plant::new(arm);
    let mut g = c.benchmark_group("two-link plant");
    g.bench_function("one RK4 step", |b| {
        let (mut q, mut dq) = (q, dq);
        b.iter(|| plant.step(&mut q, &mut dq, black_box(&[100.0, 20.0]), 2.5e-4))
    });
    g.bench_function("one control period (4 RK4 substeps)", |b| {
        let (mut q, mut dq) = (q, dq);
        b.iter(|| {
            for _ in 0..4 {
                plant.step(&mut q, &mut dq, black_box(&[100.0, 20.0]), 2.5e-4);
            }
        })
    });
    g.finish();
}

criterion_group! {
    name = control_loop;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(control_loop);
