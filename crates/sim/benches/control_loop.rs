//! One controller update and one simulated control period of the two-link arm and the UR5.
//!
//! `cargo bench -p oaca-sim` (release, thin LTO, one codegen unit). The controller
//! benches use a state in the middle of an approach, so OACA runs its full decision.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_control::{Law, Oaca, StatefulOaca};
use oaca_dynamics::UrdfRobot;
use oaca_robot::TwoLinkArm;
use oaca_sim::{ComputedTorque, Controller, ErrorLaw, Input, Limits, Output, Plant, Space, State};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let (alpha, h) = (40.0, 1e-3);
    let law = Oaca::new(alpha, h).unwrap();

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

    let mut plant = Plant::new(arm, 2.5e-4).unwrap();
    let start = State {
        q: q.to_vec(),
        dq: dq.to_vec(),
    };
    let mut g = c.benchmark_group("two-link plant");
    g.bench_function("one RK4 step", |b| {
        let mut state = start.clone();
        b.iter(|| plant.step(&mut state, black_box(&[100.0, 20.0])).unwrap())
    });
    g.bench_function("one control period (4 RK4 substeps)", |b| {
        let mut state = start.clone();
        b.iter(|| {
            for _ in 0..4 {
                plant.step(&mut state, black_box(&[100.0, 20.0])).unwrap();
            }
        })
    });
    g.finish();

    // The UR5: one control period is the controller's update and the plant's 8 RK4 steps.
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dynamics/tests/urdf/ur5_robot.urdf"
    );
    let ur5 = || UrdfRobot::from_urdf_file(urdf).unwrap();
    let q = [0.3, -1.2, 1.4, -1.6, -1.5, 0.2];
    let dq = [0.5, -0.4, 0.8, 0.3, -0.6, 1.0];
    let pos = [0.35, -1.15, 1.38, -1.58, -1.52, 0.25];
    let zero = [0.0; 6];
    let input = Input {
        q: &q,
        dq: &dq,
        ref_pos: &pos,
        ref_vel: &zero,
        ref_acc: &zero,
    };
    let mut g = c.benchmark_group("UR5 control period");
    let mut ctl =
        ComputedTorque::new("oaca", ur5(), Space::Joint, ErrorLaw::oaca([law; 6]), h).unwrap();
    let mut out = Output::for_controller(&ctl);
    g.bench_function("oaca joint update", |b| {
        b.iter(|| ctl.update(black_box(&input), &mut out).unwrap())
    });
    // With the URDF's limits: the torque box (mass matrix and free acceleration at
    // mid-period), each joint's viable accelerations, and the margin.
    let limits = Limits {
        torque: vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
        lower: vec![-std::f64::consts::TAU; 6],
        upper: vec![std::f64::consts::TAU; 6],
        velocity: vec![3.15, 3.15, 3.15, 3.2, 3.2, 3.2],
    };
    let mut limited = ComputedTorque::new(
        "oaca",
        ur5(),
        Space::Joint,
        ErrorLaw::oaca([law.with_margin(0.2).unwrap(); 6]),
        h,
    )
    .unwrap()
    .with_limits(&limits, 0.2)
    .unwrap();
    g.bench_function("oaca joint update, URDF limits", |b| {
        b.iter(|| limited.update(black_box(&input), &mut out).unwrap())
    });
    let mut plant = Plant::new(ur5(), h / 8.0).unwrap();
    g.bench_function("plant, 8 RK4 substeps", |b| {
        let mut state = plant.state(&q, &dq).unwrap();
        b.iter(|| {
            for _ in 0..8 {
                plant.step(&mut state, black_box(&out.tau)).unwrap();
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
