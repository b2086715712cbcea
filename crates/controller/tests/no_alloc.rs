//! The control cycle does not allocate: OACA's update on the UR5, without and with its
//! limits, in joint and task space, with the floor planned, and every kind a [`ControllerParams`] builds, under a
//! counting global allocator (per thread).

use oaca_control::Oaca;
use oaca_controller::{
    ComputedTorque, Controller, ControllerParams, ErrorLaw, Input, Kind, Limits, Output, Space,
};
use oaca_dynamics::UrdfRobot;
use oaca_testkit::allocations;

#[global_allocator]
static ALLOCATOR: oaca_testkit::Counting = oaca_testkit::Counting;

fn ur5() -> UrdfRobot {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dynamics/tests/urdf/ur5_robot.urdf"
    );
    UrdfRobot::from_urdf_file(urdf).unwrap()
}

/// The UR5's URDF limits.
fn ur5_limits() -> Limits {
    Limits {
        torque: vec![150.0, 150.0, 150.0, 28.0, 28.0, 28.0],
        lower: vec![-std::f64::consts::TAU; 6],
        upper: vec![std::f64::consts::TAU; 6],
        velocity: vec![3.15, 3.15, 3.15, 3.2, 3.2, 3.2],
    }
}

/// A posture, and one a little away from it.
const Q: [f64; 6] = [0.3, -1.2, 1.4, -1.6, -1.5, 0.2];
const POS: [f64; 6] = [0.35, -1.15, 1.38, -1.58, -1.52, 0.25];

#[test]
fn oaca_with_its_limits_does_not_allocate() {
    let h = 1e-3;
    let law = Oaca::new(30.0, h).unwrap().with_margin(0.2).unwrap();
    // Limits the UR5's gravity passes: the box's centre moves, from B's factor.
    let weak = Limits {
        torque: vec![10.0, 10.0, 10.0, 1.0, 1.0, 1.0],
        ..ur5_limits()
    };
    let dq = [0.5, -0.4, 0.8, 0.3, -0.6, 1.0];
    let pos = POS;
    let zero = [0.0; 6];
    let (x, v3, a3) = ([0.4, 0.1, 0.5], [0.0; 3], [0.0; 3]);
    for (space, axes, (ref_pos, ref_vel, ref_acc), limits) in [
        (Space::Joint, 6, (&pos[..], &zero[..], &zero[..]), None),
        (
            Space::Joint,
            6,
            (&pos[..], &zero[..], &zero[..]),
            Some(ur5_limits()),
        ),
        (
            Space::Joint,
            6,
            (&pos[..], &zero[..], &zero[..]),
            Some(weak.clone()),
        ),
        (
            Space::Task,
            3,
            (&x[..], &v3[..], &a3[..]),
            Some(ur5_limits()),
        ),
    ] {
        for floor in [false, true] {
            let mut ctl =
                ComputedTorque::new("oaca", ur5(), space, ErrorLaw::oaca(vec![law; axes]), h)
                    .unwrap();
            if let Some(limits) = &limits {
                ctl = ctl.with_limits(limits, 0.2).unwrap();
            }
            if floor && space == Space::Joint {
                ctl = ctl.with_floor_planning().unwrap();
            }
            let mut out = Output::for_controller(&ctl);
            let mut q = Q;
            let before = allocations();
            for _ in 0..3 {
                let input = Input {
                    q: &q,
                    dq: &dq,
                    ref_pos,
                    ref_vel,
                    ref_acc,
                };
                ctl.update(&input, &mut out).unwrap();
                for (q, v) in q.iter_mut().zip(&dq) {
                    *q += v * h;
                }
            }
            assert_eq!(
                allocations() - before,
                0,
                "{space:?}, limits {limits:?}, floor {floor}"
            );
        }
    }
}

#[test]
fn every_kind_params_build_updates_and_resets_without_allocating() {
    let h = 1e-3;
    let dq = [0.5, -0.4, 0.8, 0.3, -0.6, 1.0];
    for kind in Kind::ALL {
        let params = ControllerParams::new(kind, 30.0, h)
            .limits(Some(ur5_limits()))
            .posture(Some(Q.to_vec()))
            .plan_floor(kind == Kind::Oaca);
        let mut ctl = params.build(ur5()).unwrap();
        let mut out = Output::for_controller(ctl.as_ref());
        let before = allocations();
        for _ in 0..3 {
            let input = Input {
                q: &Q,
                dq: &dq,
                ref_pos: &POS,
                ref_vel: &[0.0; 6],
                ref_acc: &[0.0; 6],
            };
            ctl.update(&input, &mut out).unwrap();
            ctl.reset();
        }
        assert_eq!(allocations() - before, 0, "{kind:?}");
    }
}
