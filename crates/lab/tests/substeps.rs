//! The plant's RK4 substeps per control period, chosen by step doubling: at every period of
//! a controlled run, the period from the same state with the same held torque integrated
//! with `s` steps against `2 s` steps (`oaca_lab::run::integration_error`). The default
//! (`oaca_sim::DEFAULT_SUBSTEPS`) must keep that within [`TOLERANCE`] rad per period on the
//! hardest motion of each robot.
//!
//! The whole table (docs/dynamics.md, "Plant substeps"):
//! `cargo test --release -p oaca-lab --test substeps -- --ignored --nocapture`

use oaca_controller::Kind;
use oaca_lab::config::{Experiment, LimitSource};
use oaca_lab::run::integration_error;
use oaca_sim::DEFAULT_SUBSTEPS;
use std::path::Path;

/// The largest position error per period the default substeps may leave (rad).
const TOLERANCE: f64 = 1e-10;

fn example(name: &str) -> Experiment {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let text = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
    Experiment::from_toml(&text, &dir).unwrap()
}

/// `exp` with another controller, gain and duration.
fn with(exp: &Experiment, kind: Kind, alpha: f64, duration: f64) -> Experiment {
    let mut e = exp.clone();
    e.controller.kind = kind;
    e.controller.alpha = alpha;
    e.duration = duration;
    e
}

/// `exp` with no limits at all (the URDF's are the default).
fn unlimited(mut exp: Experiment) -> Experiment {
    exp.limits.torque = Some(LimitSource::None);
    exp.limits.position = Some(LimitSource::None);
    exp.limits.velocity = Some(LimitSource::None);
    exp
}

/// The motions of one robot: the repository's examples, and fast joint steps by OACA at a
/// high gain, with the robot's torque limits binding and without any limit.
fn motions(robot: &str) -> Vec<(String, Experiment)> {
    use Kind::{IjPid, Oaca, Pd};
    let named = |name: &str, e: Experiment| (name.to_string(), e);
    match robot {
        "two-link" => {
            let fig10 = example("fig10_discontinuous");
            let table3 = example("table3_alpha400");
            let mut fast = with(&fig10, Oaca, 400.0, 4.0);
            fast.limits.torque = Some(LimitSource::Values(vec![20000.0, 5000.0]));
            fast.limits.velocity = Some(LimitSource::Values(vec![10.0, 10.0]));
            vec![
                named("Table III, OACA α = 400", table3.clone()),
                named("Table III, PD α = 400", with(&table3, Pd, 400.0, 10.0)),
                named(
                    "Table III, IJ-PID α = 400",
                    with(&table3, IjPid, 400.0, 10.0),
                ),
                named("Table III, OACA α = 100", example("table3_alpha100")),
                named(
                    "Table III, IJ-PID α = 100",
                    with(&example("table3_alpha100"), IjPid, 100.0, 10.0),
                ),
                named("Table III, OACA α = 40", example("table3_alpha40")),
                named("Fig. 10 reversals, OACA α = 40", fig10.clone()),
                named("Fig. 10 reversals, PD α = 40", with(&fig10, Pd, 40.0, 4.0)),
                named(
                    "Fig. 10 steps, OACA α = 400",
                    with(&fig10, Oaca, 400.0, 4.0),
                ),
                named(
                    "Fig. 10 steps, OACA α = 400, 20 kN m / 5 kN m, 10 rad/s",
                    fast,
                ),
                named(
                    "Fig. 11, PID α = 10",
                    with(&example("fig11_oaca_vs_pid"), IjPid, 10.0, 10.0),
                ),
            ]
        }
        "ur5" | "panda" => {
            let steps = example(&format!("{robot}_joint_steps"));
            vec![
                named(
                    "joint steps, OACA α = 300, no limits",
                    unlimited(with(&steps, Oaca, 300.0, 5.0)),
                ),
                named(
                    "joint steps, OACA α = 300, URDF limits",
                    with(&steps, Oaca, 300.0, 5.0),
                ),
                named("joint steps, OACA α = 30, URDF limits", steps.clone()),
                named(
                    "joint steps, PD α = 30, clipped",
                    with(&steps, Pd, 30.0, 5.0),
                ),
                named(
                    "task circle, OACA α = 20",
                    example(&format!("{robot}_task_circle")),
                ),
            ]
        }
        _ => unreachable!(),
    }
}

const SUBSTEPS: [usize; 4] = [1, 2, 4, 8];
const ROBOTS: [&str; 3] = ["two-link", "ur5", "panda"];

/// Every example config at its own substeps (the default where it names none).
#[test]
fn every_example_keeps_the_plant_within_the_tolerance() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|f| {
            let name = f.unwrap().file_name().into_string().unwrap();
            name.strip_suffix(".toml").map(str::to_string)
        })
        .collect();
    names.sort();
    assert!(names.len() >= 12, "{names:?}");
    for name in names {
        let exp = example(&name);
        // `oaca paper` runs Table III with every controller.
        let kinds = match name.starts_with("table3") {
            true => Kind::ALL.to_vec(),
            false => vec![exp.controller.kind],
        };
        for kind in kinds {
            let exp = with(&exp, kind, exp.controller.alpha, exp.duration);
            let [e] = integration_error(&exp, &[exp.substeps]).unwrap()[..] else {
                unreachable!()
            };
            assert!(
                e.q <= TOLERANCE,
                "{name}, {}: {} substeps leave {:e} rad per period, above {TOLERANCE:e}",
                kind.name(),
                exp.substeps,
                e.q
            );
        }
    }
}

/// The default on the hardest motion of each robot within its torque limits: joint steps
/// by OACA at a high gain.
#[test]
fn the_default_substeps_keep_fast_steps_within_the_tolerance() {
    let default = DEFAULT_SUBSTEPS;
    for (robot, motion) in [
        (
            "two-link",
            "Fig. 10 steps, OACA α = 400, 20 kN m / 5 kN m, 10 rad/s",
        ),
        ("ur5", "joint steps, OACA α = 300, URDF limits"),
        ("panda", "joint steps, OACA α = 300, URDF limits"),
    ] {
        let (_, exp) = motions(robot)
            .into_iter()
            .find(|(name, _)| name == motion)
            .unwrap();
        assert_eq!(exp.substeps, default, "{robot}, {motion}");
        let [e] = integration_error(&exp, &[default]).unwrap()[..] else {
            unreachable!()
        };
        assert!(
            e.q <= TOLERANCE,
            "{robot}, {motion}: {default} substeps leave {:e} rad per period, above {TOLERANCE:e}",
            e.q
        );
    }
}

#[test]
#[ignore = "the table of docs/dynamics.md; run in release with --nocapture"]
fn step_doubling_table() {
    println!("worst error per period by step doubling, |q_s - q_2s| rad and |dq_s - dq_2s| rad/s");
    println!(
        "{:<9} {:<50} {}",
        "robot",
        "motion",
        SUBSTEPS
            .map(|s| format!("{:>21}", format!("s = {s}")))
            .join("")
    );
    for robot in ROBOTS {
        let mut worst = vec![oaca_sim::PeriodError::default(); SUBSTEPS.len()];
        for (name, exp) in motions(robot) {
            let errors = integration_error(&exp, &SUBSTEPS).unwrap();
            let cells: String = errors
                .iter()
                .map(|e| format!("  {:>9.2e} {:>9.2e}", e.q, e.dq))
                .collect();
            let speed = oaca_lab::run::run(&exp)
                .unwrap()
                .record
                .dq
                .iter()
                .fold(0.0_f64, |m, v| m.max(v.abs()));
            println!("{robot:<9} {name:<50} {cells}  {speed:>6.1}");
            for (w, e) in worst.iter_mut().zip(&errors) {
                *w = w.max(*e);
            }
        }
        let cells: String = worst
            .iter()
            .map(|e| format!("  {:>9.2e} {:>9.2e}", e.q, e.dq))
            .collect();
        println!("{robot:<9} {:<50} {cells}", "worst");
    }
}
