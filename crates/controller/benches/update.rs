//! One controller update of the two-link arm, in joint and task space. The URDF arms'
//! updates are measured beside their plant in `oaca-sim`'s control-loop bench.
//!
//! `cargo bench -p oaca-controller` (release, thin LTO, one codegen unit). The state is in
//! the middle of an approach, so OACA runs its full decision.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_control::Oaca;
use oaca_controller::{ComputedTorque, Controller, ErrorLaw, Input, Output, Space};
use oaca_robot::TwoLinkArm;
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let (alpha, h) = (40.0, 1e-3);
    let law = Oaca::new(alpha, h).unwrap();
    let arm = TwoLinkArm::default();
    let (q, dq) = ([0.3, 1.1], [0.5, -0.4]);
    let (pos, vel, acc) = ([0.5, 0.9], [0.1, 0.2], [0.0, 0.0]);
    let joint_input = Input {
        q: &q,
        dq: &dq,
        ref_pos: &pos,
        ref_vel: &vel,
        ref_acc: &acc,
    };

    let mut g = c.benchmark_group("two-link controller update");
    for (name, space, law) in [
        ("oaca joint", Space::Joint, ErrorLaw::oaca([law; 2])),
        ("pd joint", Space::Joint, ErrorLaw::Pd { alpha }),
        ("oaca task", Space::Task, ErrorLaw::oaca([law; 2])),
    ] {
        let mut ctl = ComputedTorque::new(name, arm.clone(), space, law, h).unwrap();
        let mut out = Output::for_controller(&ctl);
        let input = match space {
            Space::Task => Input {
                ref_pos: &[1.2, 0.8],
                ..joint_input
            },
            Space::Joint => joint_input,
        };
        g.bench_function(name, |b| {
            b.iter(|| ctl.update(black_box(&input), &mut out).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = update;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(update);
