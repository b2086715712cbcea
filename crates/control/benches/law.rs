//! One update of the per-axis law, in each of its regimes.
//!
//! `cargo bench -p oaca-control` (release, thin LTO, one codegen unit).

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_control::{Law, Oaca, StatefulOaca};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let law = Oaca::new(40.0, 1e-3).unwrap();
    let mut g = c.benchmark_group("per-axis law");
    // One state per law, each checked so the bench measures what it names.
    let bounded = law.with_accel_bound(40.0).unwrap();
    let cases = [
        ("pd", law, 0.5, -1.0, Law::Pd),
        ("cea", law, 0.5, -30.0, Law::Cea),
        // CEA's stop time 1.5 periods: the grid interval moves it.
        ("stop", law, 0.5, -0.5 / 0.75e-3, Law::Stop),
        // Just inside the grid limit, where CEA brakes too little: a stop at the bound.
        (
            "stop at the bound",
            bounded,
            bounded.stop_distance(2.02) * (1.0 + 1e-9),
            -2.02,
            Law::Stop,
        ),
        ("saturated", bounded, 0.01, -2.0, Law::Saturated),
    ];
    for (name, l, e, de, expected) in cases {
        assert_eq!(l.update(e, de).law, expected, "{name}");
        g.bench_function(format!("oaca, {name}"), |b| {
            b.iter(|| l.update(black_box(e), black_box(de)))
        });
    }
    let mut axis = StatefulOaca::new(law);
    g.bench_function("oaca axis (with memory)", |b| {
        b.iter(|| axis.update(black_box(0.5), black_box(-1.0)))
    });
    g.finish();
}

criterion_group! {
    name = law;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(law);
