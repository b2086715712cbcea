//! One simulated control period of the two-link arm, the UR5 and the Panda (the controller's
//! update and the plant's steps, apart and together), and whole simulated seconds of the
//! arms. The per-axis law and the two-link controller alone are `oaca-control`'s and
//! `oaca-controller`'s benches.
//!
//! `cargo bench -p oaca-sim` (release, thin LTO, one codegen unit). The arms are in the
//! middle of an approach, so OACA runs its full decision.

use criterion::{criterion_group, criterion_main, Criterion};
use oaca_control::Oaca;
use oaca_controller::{ComputedTorque, Controller, ErrorLaw, Input, Limits, Output, Space};
use oaca_dynamics::UrdfRobot;
use oaca_robot::TwoLinkArm;
use oaca_sim::trajectory::{Interpolation, Waypoints};
use oaca_sim::{simulate, Plant, SimOptions, State, DEFAULT_SUBSTEPS};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let law = Oaca::new(40.0, 1e-3).unwrap();
    let arm = TwoLinkArm::default();
    let (q, dq) = ([0.3, 1.1], [0.5, -0.4]);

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

    let ur5 = Arm {
        name: "UR5",
        urdf: "ur5_robot.urdf",
        q: vec![0.3, -1.2, 1.4, -1.6, -1.5, 0.2],
        dq: vec![0.5, -0.4, 0.8, 0.3, -0.6, 1.0],
        pos: vec![0.35, -1.15, 1.38, -1.58, -1.52, 0.25],
        limits: Limits {
            torque: vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
            lower: vec![-std::f64::consts::TAU; 6],
            upper: vec![std::f64::consts::TAU; 6],
            velocity: vec![3.15, 3.15, 3.15, 3.2, 3.2, 3.2],
        },
    };
    let panda = Arm {
        name: "Panda",
        urdf: "panda.urdf",
        q: vec![0.1, -0.5, 0.1, -2.2, 0.1, 1.7, 0.785, 0.02, 0.02],
        dq: vec![0.5, -0.4, 0.8, 0.3, -0.6, 1.0, 0.4, 0.0, 0.0],
        pos: vec![0.15, -0.45, 0.08, -2.18, 0.08, 1.75, 0.8, 0.02, 0.02],
        limits: Limits {
            torque: vec![87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0, 100.0, 100.0],
            lower: vec![
                -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973, 0.0, 0.0,
            ],
            upper: vec![
                2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973, 0.04, 0.04,
            ],
            velocity: vec![2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61, 0.2, 0.2],
        },
    };
    for arm in [ur5, panda] {
        arm_period(c, &arm, law);
    }
}

/// A URDF arm in the middle of an approach, with its URDF's limits.
struct Arm {
    name: &'static str,
    urdf: &'static str,
    q: Vec<f64>,
    dq: Vec<f64>,
    pos: Vec<f64>,
    limits: Limits,
}

/// One control period of `arm`: the controller's update (without and with the limits), the
/// plant at the default substeps (and at the old default of 4), both together, and whole
/// simulated seconds through `simulate` (reference, recording and limit watch included).
fn arm_period(c: &mut Criterion, arm: &Arm, law: Oaca) {
    let h = law.period();
    let urdf = format!(
        "{}/../dynamics/tests/urdf/{}",
        env!("CARGO_MANIFEST_DIR"),
        arm.urdf
    );
    let robot = || UrdfRobot::from_urdf_file(&urdf).unwrap();
    let n = arm.q.len();
    let zero = vec![0.0; n];
    let input = Input {
        q: &arm.q,
        dq: &arm.dq,
        ref_pos: &arm.pos,
        ref_vel: &zero,
        ref_acc: &zero,
    };
    let mut g = c.benchmark_group(format!("{} control period", arm.name));
    let mut ctl = ComputedTorque::new(
        "oaca",
        robot(),
        Space::Joint,
        ErrorLaw::oaca(vec![law; n]),
        h,
    )
    .unwrap();
    let mut out = Output::for_controller(&ctl);
    g.bench_function("oaca joint update", |b| {
        b.iter(|| ctl.update(black_box(&input), &mut out).unwrap())
    });
    // With the URDF's limits: the torque box (mass matrix and bias at mid-period), each
    // joint's viable accelerations, and the margin.
    let margin = 0.2;
    let limited = || {
        ComputedTorque::new(
            "oaca",
            robot(),
            Space::Joint,
            ErrorLaw::oaca(vec![law.with_margin(margin).unwrap(); n]),
            h,
        )
        .unwrap()
        .with_limits(&arm.limits, margin)
        .unwrap()
    };
    let mut with_limits = limited();
    g.bench_function("oaca joint update, URDF limits", |b| {
        b.iter(|| with_limits.update(black_box(&input), &mut out).unwrap())
    });
    let start = State {
        q: arm.q.clone(),
        dq: arm.dq.clone(),
    };
    for substeps in [DEFAULT_SUBSTEPS, 4] {
        let mut plant = Plant::new(robot(), h / substeps as f64).unwrap();
        let default = if substeps == DEFAULT_SUBSTEPS {
            " (default)"
        } else {
            ""
        };
        g.bench_function(format!("plant, {substeps} RK4 substeps{default}"), |b| {
            let mut state = start.clone();
            b.iter(|| {
                state.clone_from(&start);
                for _ in 0..substeps {
                    plant.step(&mut state, black_box(&out.tau)).unwrap();
                }
            })
        });
    }
    let mut plant = Plant::new(robot(), h / DEFAULT_SUBSTEPS as f64).unwrap();
    for (name, ctl) in [
        ("", &mut ctl as &mut dyn Controller),
        (", URDF limits", &mut with_limits),
    ] {
        g.bench_function(
            format!("update + plant at the default substeps{name}"),
            |b| {
                let mut state = start.clone();
                b.iter(|| {
                    state.clone_from(&start);
                    ctl.update(black_box(&input), &mut out).unwrap();
                    for _ in 0..DEFAULT_SUBSTEPS {
                        plant.step(&mut state, &out.tau).unwrap();
                    }
                })
            },
        );
    }
    // Joint steps between the start and the target posture, every 0.25 s, for 1 s.
    let mut points = Vec::new();
    for k in 0..4 {
        points.extend(if k % 2 == 0 { &arm.pos } else { &arm.q });
    }
    let reference =
        Waypoints::new(vec![0.0, 0.25, 0.5, 0.75], points, n, Interpolation::Hold).unwrap();
    let mut runs = |name: &str, ctl: &mut dyn Controller, limits: Option<Limits>| {
        let opts = SimOptions {
            duration: 1.0,
            limits,
        };
        g.bench_function(name, |b| {
            b.iter(|| simulate(&mut plant, ctl, &reference, &start, &opts).unwrap())
        });
    };
    runs("simulate 1 s (1000 periods)", &mut ctl, None);
    runs(
        "simulate 1 s (1000 periods), URDF limits",
        &mut limited(),
        Some(arm.limits.clone()),
    );
    g.finish();
}

criterion_group! {
    name = control_loop;
    config = Criterion::default().without_plots();
    targets = benches
}
criterion_main!(control_loop);
