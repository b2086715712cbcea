//! Limits on real arms: the UR5 at a quarter of PD's torque, and references beyond a
//! position limit.

use oaca_controller::Kind;
use oaca_lab::config::{Experiment, LimitSource};
use oaca_lab::paper::limits::{calibration, plan, Case, FLOOR};
use oaca_lab::run::run;
use std::path::Path;

fn worst(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, &x| m.max(x))
}

#[test]
fn the_ur5_keeps_every_limit_at_a_quarter_of_pds_torque() {
    let peaks: Vec<Vec<f64>> = calibration()
        .unwrap()
        .iter()
        .map(|e| run(e).unwrap().metrics.peak_command)
        .collect();
    let planned = plan(&peaks).unwrap();
    let cases = [Case::Nominal, Case::Torque(0.25), Case::BeyondLimits];
    for p in planned.iter().filter(|p| {
        p.robot == "ur5" && cases.contains(&p.case) && p.experiment.controller.kind == Kind::Oaca
    }) {
        let r = run(&p.experiment).unwrap();
        let m = &r.metrics;
        let name = p.case.name();
        assert!(r.halt.is_none(), "{name}: {:?}", r.halt);
        assert!(
            r.record.violations.is_empty(),
            "{name}: {:?}",
            r.record.violations
        );
        assert!(
            m.command_over_limit <= 1.0,
            "{name}: {}",
            m.command_over_limit
        );
        // Every stop here is feasible within the torque box: no crossing beyond the floor.
        assert!(
            worst(&m.joint.overshoot) <= FLOOR,
            "{name}: {:?}",
            m.joint.overshoot
        );
        assert!(
            worst(&m.joint.growth) <= FLOOR,
            "{name}: {:?}",
            m.joint.growth
        );
    }
}

/// A ramp of 1 rad/s on θ1 to 1.3 rad, beyond its upper limit of 0.8 rad.
const STEP_BEYOND: &str = r#"
name = "beyond-upper"
duration = 3.0
[controller]
kind = "oaca"
alpha = 20.0
[limits]
position = [[-1.0, 0.8], [-3.0, 3.0]]
velocity = [2.0, 2.0]
[trajectory]
kind = "waypoints"
space = "joint"
interpolation = "linear"
points = [[0.0, 0.3, 1.0], [1.0, 1.3, 1.0], [3.0, 1.3, 1.0]]
"#;

#[test]
fn a_reference_beyond_the_upper_limit_stops_the_joint_at_the_limit() {
    let exp = Experiment::from_toml(STEP_BEYOND, Path::new(".")).unwrap();
    let r = run(&exp).unwrap();
    let q1: Vec<f64> = r.record.q.iter().step_by(2).copied().collect();
    let highest = q1.iter().fold(f64::NEG_INFINITY, |m, &q| m.max(q));
    assert!(r.record.violations.is_empty(), "{:?}", r.record.violations);
    assert!(highest <= 0.8, "{highest}");
    // At rest on the limit, to the reserve OACA keeps from it.
    let last = *q1.last().unwrap();
    assert!((0.8 - last).abs() <= 2e-5, "{last}");
    assert!((r.metrics.reference_beyond - 0.5).abs() < 1e-9);
    // PD, only clipped, tracks the ramp and runs past the limit where the clamped
    // reference stops short: a verdict, not an error.
    let mut pd = exp.clone();
    pd.controller.kind = Kind::Pd;
    let r = run(&pd).unwrap();
    assert!(r.halt.is_none());
    assert!(
        r.record.violations.iter().any(|v| v.joint == 0),
        "{:?}",
        r.record.violations
    );
}

#[test]
fn limits_come_from_the_urdf_unless_given() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/ur5_joint_steps.toml"),
    )
    .unwrap()
    .replace("duration = 5.0", "duration = 0.01");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let exp = Experiment::from_toml(&text, &base).unwrap();
    let r = run(&exp).unwrap();
    assert_eq!(
        r.record.limits.torque,
        [150.0, 150.0, 150.0, 28.0, 28.0, 28.0]
    );
    assert_eq!(r.record.limits.velocity, [3.15, 3.15, 3.15, 3.2, 3.2, 3.2]);
    assert!((r.record.limits.upper[2] - std::f64::consts::PI).abs() < 1e-9);
    let mut none = exp.clone();
    none.limits.torque = Some(LimitSource::None);
    let r = run(&none).unwrap();
    assert!(r.record.limits.torque.iter().all(|t| t.is_infinite()));
    assert_eq!(r.record.limits.velocity[0], 3.15);
}
