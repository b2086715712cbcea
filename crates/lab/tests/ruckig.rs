//! `kind = "ruckig"`: the config runs through `Setup` as `oaca run` does, bad values name
//! their field, and the metrics measure against the raw targets, not the shaped reference.

use oaca_lab::config::Experiment;
use oaca_lab::metrics::{overshoot, RunMetrics};
use oaca_lab::output::{run_csv, run_csv_header};
use oaca_lab::setup::Setup;
use oaca_sim::trajectory::{MotionLimits, Shaped};
use oaca_sim::{Record, Trajectory};
use std::path::Path;

const LIMITS: &str = "max_velocity = 1.0\nmax_acceleration = [4.0, 4.0]\nmax_jerk = 40";

/// OACA on the two-link arm, joint space, from the reference at t = 0.
fn config(points: &str, limits: &str) -> String {
    format!(
        r#"
name = "shaped"
duration = 2.0
[controller]
kind = "oaca"
alpha = 20.0
[trajectory]
kind = "ruckig"
space = "joint"
points = {points}
{limits}
"#
    )
}

fn setup(text: &str) -> Result<Setup, (String, String)> {
    let exp = Experiment::from_toml(text, Path::new("."))
        .map_err(|e| (e.path.to_string(), e.message()))?;
    Setup::try_from(&exp).map_err(|e| (e.path.to_string(), e.message()))
}

#[test]
fn bad_values_name_their_field() {
    let points = "[[0.0, 0.0, 0.9], [0.1, 1.0, 0.9]]";
    let cases = [
        (
            points,
            "max_velocity = 1.0\nmax_acceleration = 4.0\nmax_jerk = [40.0, -2.0]",
            "trajectory.max_jerk[1]",
            "must be finite and positive, got -2",
        ),
        (
            points,
            "max_velocity = 1.0\nmax_acceleration = [4.0, nan]\nmax_jerk = 40.0",
            "trajectory.max_acceleration[1]",
            "positive",
        ),
        (
            points,
            "max_velocity = 0\nmax_acceleration = 4.0\nmax_jerk = 40.0",
            "trajectory.max_velocity[0]",
            "positive",
        ),
        (
            points,
            "max_velocity = [1.0, 1.0, 1.0]\nmax_acceleration = 4.0\nmax_jerk = 40.0",
            "trajectory.max_velocity",
            "needs 1 or 2 values, got 3",
        ),
        (
            points,
            "max_velocity = []\nmax_acceleration = 4.0\nmax_jerk = 40.0",
            "trajectory.max_velocity",
            "needs 1 or 2 values, got 0",
        ),
        (
            points,
            "max_acceleration = 4.0\nmax_jerk = 40.0",
            "trajectory.max_velocity",
            "missing field",
        ),
        (
            points,
            "max_velocity = 1.0\nmax_acceleration = 4.0",
            "trajectory.max_jerk",
            "missing field",
        ),
        // The internally tagged table is buffered: a bad type names the table.
        (
            points,
            "max_velocity = \"fast\"\nmax_acceleration = 4.0\nmax_jerk = 40.0",
            "trajectory",
            "a number or a list",
        ),
        (
            points,
            &format!("{LIMITS}\ninterpolation = \"hold\""),
            "trajectory",
            "interpolation",
        ),
        // Points as for waypoints.
        (
            "[[0.0, 0.0, 0.9], [0.1, 1.0]]",
            LIMITS,
            "trajectory.points[1]",
            "needs [t, 2 values]",
        ),
        (
            "[[0.0, 0.0, 0.9], [0.0, 1.0, 0.9]]",
            LIMITS,
            "trajectory.points[1]",
            "increase",
        ),
        (
            "[[0.0, 0.0, 0.9], [0.1, inf, 0.9]]",
            LIMITS,
            "trajectory.points[1]",
            "non-finite",
        ),
        ("[]", LIMITS, "trajectory.points", "at least one point"),
        // Positive, but too small for Ruckig: its error, naming the point, not a panic.
        (
            points,
            "max_velocity = [1.0, 1e-300]\nmax_acceleration = 4.0\nmax_jerk = 40.0\n",
            "",
            "",
        ),
        (
            "[[0.0, 0.0, 0.9], [0.1, 1.0, 0.9], [0.2, 1.0, 1.0]]",
            "max_velocity = [1.0, 1e-300]\nmax_acceleration = 4.0\nmax_jerk = 40.0\n",
            "trajectory.points[2]",
            "Ruckig cannot compute the motion to waypoint 3",
        ),
    ];
    for (points, limits, field, message) in cases {
        let text = config(points, limits);
        match setup(&text) {
            Ok(_) => assert!(field.is_empty(), "{points} {limits}: accepted"),
            Err((f, m)) => {
                assert_eq!(f, field, "{points} {limits}: {m}");
                assert!(m.contains(message), "{points} {limits}: {m}");
            }
        }
    }
}

#[test]
fn a_file_of_points_works_as_for_waypoints() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("steps.csv"),
        "t,q1,q2\n0.0,0.0,0.9\n0.1,1.0,0.9\n",
    )
    .unwrap();
    let text = config("[[0.0, 0.0, 0.9]]", LIMITS)
        .replace("points = [[0.0, 0.0, 0.9]]", "file = \"steps.csv\"");
    let exp = Experiment::from_toml(&text, dir.path()).unwrap();
    let setup = Setup::try_from(&exp).unwrap();
    let mut target = [0.0; 2];
    assert!(setup.reference.target(0.5, &mut target));
    assert_eq!(target, [1.0, 0.9]);
    let bad = text.replace("steps.csv", "missing.csv");
    let e = Setup::try_from(&Experiment::from_toml(&bad, dir.path()).unwrap())
        .err()
        .unwrap();
    assert_eq!(e.path, "trajectory.file");
}

/// The target jumps from 0 to 1 at t = 0.1, and at t = 0.5, while the shaped reference
/// still moves at full speed, to just ahead of it: the reference (and the arm with it)
/// runs past that target and comes back. Against the raw target that is an overshoot of
/// the reference's excursion; against the shaped reference, which the arm tracks closely,
/// nearly none.
#[test]
fn metrics_measure_against_the_raw_target() {
    let limits = MotionLimits {
        velocity: vec![1.0; 2],
        acceleration: vec![4.0; 2],
        jerk: vec![40.0; 2],
    };
    let first = Shaped::new(vec![0.0, 0.1], vec![0.0, 0.9, 1.0, 0.9], 2, limits.clone()).unwrap();
    let (mut p, mut v, mut a) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    first.sample(0.5, &mut p, &mut v, &mut a);
    assert!((v[0] - 1.0).abs() < 1e-9, "cruising at t = 0.5: {v:?}");
    let ahead = p[0] + 0.05;
    let times = vec![0.0, 0.1, 0.5];
    let values = vec![0.0, 0.9, 1.0, 0.9, ahead, 0.9];
    let shaped = Shaped::new(times, values, 2, limits).unwrap();
    // The reference's excursion past `ahead`, sampled as the run samples it.
    let excursion = (0..=2000)
        .map(|k| {
            shaped.sample(k as f64 * 1e-3, &mut p, &mut v, &mut a);
            p[0] - ahead
        })
        .fold(0.0_f64, f64::max);
    assert!(excursion > 0.05, "{excursion}");

    let points = format!("[[0.0, 0.0, 0.9], [0.1, 1.0, 0.9], [0.5, {ahead:?}, 0.9]]");
    let out = setup(&config(&points, LIMITS)).unwrap().run().unwrap();
    assert!(out.halt.is_none());
    let r = &out.record;
    let target = r.target.as_ref().expect("a shaped run keeps its target");
    assert_eq!(target.q.len(), r.q_ref.len());
    assert_eq!(target.x.len(), r.x_ref.len());
    // q_ref is the shaped reference, the target the held points.
    assert_eq!(r.q_ref[2 * 300], {
        shaped.sample(0.3, &mut p, &mut v, &mut a);
        p[0]
    });
    assert_eq!(&target.q[2 * 300..2 * 301], &[1.0, 0.9]);
    assert_eq!(&target.q[2 * 600..2 * 601], &[ahead, 0.9]);
    assert_eq!(r.discontinuities, vec![0.1, 0.5]);

    let m = &out.metrics;
    assert!(
        (m.joint.overshoot[0] - excursion).abs() < 1e-3,
        "overshoot {} against the excursion {excursion}",
        m.joint.overshoot[0]
    );
    // The same measure against the shaped reference: the arm tracks it within 1e-3.
    let against = |reference: &[f64]| -> Vec<f64> {
        Record::column(reference, 2, 0)
            .zip(Record::column(&r.q, 2, 0))
            .map(|(r, q)| r - q)
            .collect()
    };
    let tracking = overshoot(&against(&r.q_ref), &r.t, &r.discontinuities);
    assert!(tracking < 1e-3, "{tracking}");
    assert_eq!(
        m.joint.overshoot[0],
        overshoot(&against(&target.q), &r.t, &r.discontinuities)
    );
    // The MAE against the target includes the shaped motion's own lag.
    assert!(m.joint.mae[0] > 10.0 * out_mae(&against(&r.q_ref)));

    // The task metrics too, against the tool point of the target.
    let plain = RunMetrics::of(&Record {
        target: None,
        ..r.clone()
    });
    assert_ne!(plain.task.mae, m.task.mae);
    assert_ne!(plain.joint.overshoot[0], m.joint.overshoot[0]);
    // Joint 2 holds 0.9 throughout, reference and target alike.
    assert_eq!(plain.joint.mae[1], m.joint.mae[1]);
    assert_eq!(plain.joint.overshoot[1], m.joint.overshoot[1]);

    // run.csv has the target last.
    let header = run_csv_header(r);
    assert_eq!(
        header[header.len() - 4..],
        ["q1_target", "q2_target", "x_target", "y_target"]
    );
    let csv = String::from_utf8(run_csv(r)).unwrap();
    let row: Vec<&str> = csv.lines().nth(601).unwrap().split(',').collect();
    assert_eq!(row.len(), header.len());
    assert_eq!(row[header.len() - 4].parse::<f64>().unwrap(), ahead);
}

fn out_mae(errors: &[f64]) -> f64 {
    oaca_lab::metrics::mean_absolute(errors)
}

#[test]
fn a_hold_run_keeps_no_target_and_its_csv_no_target_columns() {
    let text = config(
        "[[0.0, 0.0, 0.9], [0.1, 1.0, 0.9]]",
        "interpolation = \"hold\"",
    )
    .replace("kind = \"ruckig\"", "kind = \"waypoints\"")
    .replace("duration = 2.0", "duration = 0.2");
    let out = setup(&text).unwrap().run().unwrap();
    assert!(out.record.target.is_none());
    assert!(!run_csv_header(&out.record)
        .iter()
        .any(|c| c.contains("target")));
}

/// `scale` multiplies each point's offset from the first, for held steps and shaped ones
/// alike; 1 keeps the points to the bit, and a scale that is not finite names its field.
#[test]
fn scale_sizes_the_jumps_from_the_first_point() {
    let points = "[[0.0, 0.1, 0.9], [0.1, 1.0, 0.7]]";
    let hold = config(points, "interpolation = \"hold\"")
        .replace("kind = \"ruckig\"", "kind = \"waypoints\"")
        .replace("duration = 2.0", "duration = 0.2");
    let target = |text: &str, t: f64| {
        let out = setup(text).unwrap().run().unwrap();
        let k = out.record.t.iter().position(|&s| s >= t).unwrap();
        [
            out.record.q_target()[2 * k],
            out.record.q_target()[2 * k + 1],
        ]
    };
    assert_eq!(target(&hold, 0.15), [1.0, 0.7]);
    let double = hold.replace("interpolation", "scale = 2.0\ninterpolation");
    let [a, b] = target(&double, 0.15);
    assert!(
        (a - 1.9).abs() < 1e-15 && (b - 0.5).abs() < 1e-15,
        "{a} {b}"
    );
    let shaped = config(points, &format!("{LIMITS}\nscale = 0.5"));
    let [a, b] = target(&shaped, 1.5);
    assert!(
        (a - 0.55).abs() < 1e-15 && (b - 0.8).abs() < 1e-15,
        "{a} {b}"
    );
    for bad in ["nan", "inf"] {
        let text = hold.replace("interpolation", &format!("scale = {bad}\ninterpolation"));
        assert_eq!(setup(&text).err().unwrap().0, "trajectory.scale");
    }
}

/// A shaped target beyond a position limit is refused: the run's clamp would break the
/// shaper's limits.
#[test]
fn a_shaped_target_beyond_a_position_limit_is_refused() {
    let limits = format!("{LIMITS}\n[limits]\nposition = [[-1.0, 1.0], [-1.0, 2.0]]");
    let inside = config("[[0.0, 0.1, 0.9], [0.1, 0.9, 0.7]]", &limits);
    assert!(setup(&inside).is_ok());
    let beyond = config("[[0.0, 0.1, 0.9], [0.1, 1.2, 0.7]]", &limits);
    let (field, message) = setup(&beyond).err().unwrap();
    assert_eq!(field, "trajectory.points[1]");
    assert!(
        message.contains("beyond its position limits [-1, 1]"),
        "{message}"
    );
}
