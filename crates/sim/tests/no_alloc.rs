//! A whole run allocates the same however long it is: `simulate` allocates its record up
//! front, and the controller and a shaped reference nothing per period (a counting global
//! allocator, per thread).

use oaca_control::Oaca;
use oaca_controller::{ComputedTorque, ErrorLaw, Limits, Space};
use oaca_dynamics::UrdfRobot;
use oaca_sim::trajectory::{Interpolation, MotionLimits, Shaped, Waypoints};
use oaca_sim::{simulate, Plant, SimOptions, Trajectory};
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

/// Joint steps from `Q` to `POS` and back, twice: the points of four waypoints.
fn steps() -> Vec<f64> {
    (0..4)
        .flat_map(|k| if k % 2 == 0 { POS } else { Q })
        .collect()
}

#[test]
fn a_run_allocates_the_same_however_long_it_is() {
    let h = 1e-3;
    let law = Oaca::new(30.0, h).unwrap().with_margin(0.2).unwrap();
    let limits = ur5_limits();
    // Joint steps there and back, every 50 ms.
    let points = steps();
    let reference =
        Waypoints::new(vec![0.0, 0.05, 0.1, 0.15], points, 6, Interpolation::Hold).unwrap();
    let mut plant = Plant::new(ur5(), h).unwrap();
    let start = plant.state(&Q, &[0.0; 6]).unwrap();
    let mut count = |duration: f64| {
        let mut ctl =
            ComputedTorque::new("oaca", ur5(), Space::Joint, ErrorLaw::oaca(vec![law; 6]), h)
                .unwrap()
                .with_limits(&limits, 0.2)
                .unwrap();
        let opts = SimOptions {
            duration,
            limits: Some(limits.clone()),
        };
        let before = allocations();
        let run = simulate(&mut plant, &mut ctl, &reference, &start, &opts).unwrap();
        assert!(run.halt.is_none() && run.record.violations.is_empty());
        allocations() - before
    };
    assert_eq!(count(0.05), count(0.5));
}

#[test]
fn a_shaped_reference_samples_without_allocating_and_its_run_allocates_the_same_however_long() {
    let h = 1e-3;
    let points = steps();
    let limits = MotionLimits {
        velocity: vec![3.15; 6],
        acceleration: vec![10.0; 6],
        jerk: vec![100.0; 6],
    };
    let reference = Shaped::new(vec![0.0, 0.05, 0.1, 0.15], points, 6, limits).unwrap();
    let (mut p, mut v, mut a, mut target) = ([0.0; 6], [0.0; 6], [0.0; 6], [0.0; 6]);
    let before = allocations();
    for k in 0..400 {
        let t = k as f64 * 1e-3 - 0.05;
        reference.sample(t, &mut p, &mut v, &mut a);
        assert!(reference.target(t, &mut target));
    }
    assert_eq!(allocations() - before, 0);

    let law = Oaca::new(30.0, h).unwrap();
    let mut plant = Plant::new(ur5(), h).unwrap();
    let start = plant.state(&Q, &[0.0; 6]).unwrap();
    let mut count = |duration: f64| {
        let mut ctl =
            ComputedTorque::new("oaca", ur5(), Space::Joint, ErrorLaw::oaca(vec![law; 6]), h)
                .unwrap();
        let opts = SimOptions {
            duration,
            limits: None,
        };
        let before = allocations();
        let run = simulate(&mut plant, &mut ctl, &reference, &start, &opts).unwrap();
        assert!(run.halt.is_none());
        assert!(run.record.target.is_some());
        allocations() - before
    };
    assert_eq!(count(0.05), count(0.5));
}
