//! The `oaca` binary from the outside: bad input gives a named error and a non-zero
//! exit, never a panic; good input gives the documented files and JSON.

use std::path::Path;
use std::process::{Command, Output};

fn oaca(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oaca"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Not a panic: Rust's panic message and exit code 101 never appear.
fn assert_clean_failure(o: &Output, needle: &str) {
    let err = stderr(o);
    assert!(!o.status.success(), "expected failure, got success: {err}");
    assert_ne!(o.status.code(), Some(101), "panicked: {err}");
    assert!(!err.contains("panicked"), "panicked: {err}");
    assert!(err.contains(needle), "expected {needle:?} in: {err}");
}

const GOOD: &str = oaca_testkit::SMALL_EXPERIMENT;

fn write(dir: &Path, name: &str, text: &str) -> String {
    std::fs::write(dir.join(name), text).unwrap();
    name.to_string()
}

/// The table of bad values is the lab's (`config.rs`); here, that the binary exits cleanly
/// with the field's name for a parse error and for a conversion error.
#[test]
fn a_broken_config_value_is_named() {
    let dir = tempfile::tempdir().unwrap();
    for (from, to, field) in [
        ("alpha = 20.0", "alpha = -3.0", "controller.alpha"),
        ("radius = 0.5", "radius = 5.0", "trajectory"),
        ("kind = \"oaca\"", "kind = \"lqr\"", "controller.kind"),
    ] {
        let name = write(dir.path(), "bad.toml", &GOOD.replace(from, to));
        let o = oaca(&["run", &name, "--out", "out"], dir.path());
        assert_clean_failure(&o, field);
    }
}

#[test]
fn missing_file_and_broken_toml_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    assert_clean_failure(
        &oaca(&["run", "nope.toml"], dir.path()),
        "cannot read nope.toml",
    );
    let name = write(
        dir.path(),
        "broken.toml",
        "name = \"x\"\n[controller\nkind = ",
    );
    assert_clean_failure(&oaca(&["run", &name], dir.path()), "broken.toml");
    let name = write(dir.path(), "missing.toml", "name = \"x\"\nduration = 1.0\n");
    assert_clean_failure(&oaca(&["run", &name], dir.path()), "controller");
    let name = write(
        dir.path(),
        "waypoints.toml",
        &GOOD
            .replace(
                "kind = \"circle\"",
                "kind = \"waypoints\"\nfile = \"none.csv\"",
            )
            .replace("center = [1.0, 0.5]\nradius = 0.5\nperiod = 10.0\n", ""),
    );
    assert_clean_failure(&oaca(&["run", &name], dir.path()), "trajectory.file");
}

#[test]
fn a_good_run_writes_its_files() {
    let dir = tempfile::tempdir().unwrap();
    let name = write(dir.path(), "good.toml", GOOD);
    let o = oaca(&["run", &name, "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(dir.path().join("out/run.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "t,q1,q2,dq1,dq2,q1_ref,q2_ref,x,y,x_ref,y_ref,tau1,tau2,tau_cmd1,tau_cmd2,law1,law2"
    );
    assert_eq!(csv.lines().count(), 1 + 501);
    let laws = ["pd", "cea", "stop", "saturated"];
    for line in csv.lines().skip(1) {
        let fields: Vec<_> = line.split(',').collect();
        assert!(fields[15..].iter().all(|l| laws.contains(l)), "{line}");
    }
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("out/summary.json")).unwrap(),
    )
    .unwrap();
    // Started inside the overshoot region: OACA used CEA and did not overshoot.
    assert!(summary["law_share"]["cea"].as_f64().unwrap() > 0.0);
    assert!(summary["overshoot_joint"][0].as_f64().unwrap() < 1e-4);
    assert!(
        dir.path().join("out/tracking.png").exists()
            && dir.path().join("out/tracking.svg").exists()
    );
}

#[test]
fn waypoints_from_csv() {
    let dir = tempfile::tempdir().unwrap();
    write(
        dir.path(),
        "path.csv",
        "t,theta1,theta2\n0,0.3,1.2\n0.2,0.5,1.0\n",
    );
    let text = GOOD
        .replace("kind = \"circle\"", "kind = \"waypoints\"\nspace = \"joint\"\ninterpolation = \"smooth\"\nfile = \"path.csv\"")
        .replace("center = [1.0, 0.5]\nradius = 0.5\nperiod = 10.0\n", "");
    let name = write(dir.path(), "wp.toml", &text);
    let o = oaca(&["run", &name, "--out", "out"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    write(dir.path(), "path.csv", "t,theta1,theta2\n0,0.3,x\n");
    assert_clean_failure(&oaca(&["run", &name, "--out", "out"], dir.path()), "line 2");
}

#[test]
fn every_example_config_is_valid() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let mut n = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let text = std::fs::read_to_string(&path).unwrap();
            let exp = oaca_lab::config::Experiment::from_toml(&text, &root)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            oaca_lab::setup::Setup::try_from(&exp)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            n += 1;
        }
    }
    assert!(n >= 8, "found {n} examples");
}

#[test]
fn dynamics_answers_json_and_checks_its_input() {
    let dir = tempfile::tempdir().unwrap();
    let o = oaca(
        &[
            "dynamics", "--robot", "two-link", "--q", "0.3,1.1", "--v", "-0.7,0.4", "--a",
            "2,-1.5", "--tau", "100,-20",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "joints",
        "tau",
        "mass_matrix",
        "gravity_torque",
        "bias",
        "qdd",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    // docs/paper.md §7: b22 = 122.5 and g2 = 245.25 cos(θ1 + θ2).
    assert!((v["mass_matrix"][1][1].as_f64().unwrap() - 122.5).abs() < 1e-12);
    assert!((v["gravity_torque"][1].as_f64().unwrap() - 245.25 * (1.4f64).cos()).abs() < 1e-9);

    assert_clean_failure(
        &oaca(
            &["dynamics", "--q", "0.3", "--v", "0,0", "--a", "0,0"],
            dir.path(),
        ),
        "q needs 2",
    );
    assert_clean_failure(
        &oaca(
            &["dynamics", "--q", "a,b", "--v", "0,0", "--a", "0,0"],
            dir.path(),
        ),
        "--q",
    );
    assert_clean_failure(
        &oaca(
            &[
                "dynamics", "--robot", "scara", "--q", "0,0", "--v", "0,0", "--a", "0,0",
            ],
            dir.path(),
        ),
        "--robot",
    );
    assert_clean_failure(
        &oaca(
            &[
                "dynamics",
                "--q",
                "0,0",
                "--v",
                "0,0",
                "--a",
                "0,0",
                "--gravity",
                "1,0,0",
            ],
            dir.path(),
        ),
        "--gravity",
    );

    write(dir.path(), "batch.jsonl", "{\"q\":[0,0],\"v\":[0,0],\"a\":[0,0]}\n{\"q\":[0.1,0.2],\"v\":[1,2],\"a\":[3,4],\"tau\":[0,0]}\n");
    let o = oaca(&["dynamics", "--batch", "batch.jsonl"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let lines: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 2);
    assert!(lines[0].get("qdd").is_none() && lines[1].get("qdd").is_some());
    write(
        dir.path(),
        "bad.jsonl",
        "{\"q\":[0,0],\"v\":[0,0],\"a\":[0,0]}\nnot json\n",
    );
    let o = oaca(&["dynamics", "--batch", "bad.jsonl"], dir.path());
    assert_clean_failure(&o, "line 2");
    assert_eq!(
        String::from_utf8_lossy(&o.stdout).lines().count(),
        1,
        "the answers before the bad line are kept"
    );
}

#[test]
fn paper_writes_every_artefact() {
    let dir = tempfile::tempdir().unwrap();
    let o = oaca(&["paper", "--out", "p"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let p = dir.path().join("p");
    let table = std::fs::read_to_string(p.join("table3.csv")).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next().unwrap(),
        "experiment,alpha,controller,mae_x,mae_y,run"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 6 * 4);
    for row in rows {
        let run = row.rsplit(',').next().unwrap();
        assert!(p.join("runs").join(run).exists(), "missing {run}");
    }
    for n in 4..=11 {
        let found = std::fs::read_dir(&p)
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| {
                e.file_name()
                    .to_string_lossy()
                    .starts_with(&format!("fig{n:02}_"))
            });
        assert!(found, "no fig{n:02}");
    }
    let html = std::fs::read_to_string(p.join("report.html")).unwrap();
    assert!(html.contains("data:image/png;base64,") && !html.contains("src=\"fig"));
    assert!(p.join("report.md").exists());
}

fn urdf(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../dynamics/tests/urdf")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

#[test]
fn dynamics_of_a_urdf_robot() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = urdf("ur5_robot.urdf");
    let zeros = "0,0,0,0,0,0";
    let o = oaca(
        &[
            "dynamics",
            "--urdf",
            &ur5,
            "--q",
            "0,-1.2,1.6,-1.9,-1.5,0",
            "--v",
            zeros,
            "--a",
            zeros,
            "--tau",
            zeros,
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["joints"].as_array().unwrap().len(), 6);
    // At rest with zero acceleration, inverse dynamics is the gravity torque.
    for j in 0..6 {
        let (tau, g) = (
            v["tau"][j].as_f64().unwrap(),
            v["gravity_torque"][j].as_f64().unwrap(),
        );
        assert!((tau - g).abs() < 1e-12, "joint {j}: {tau} vs {g}");
    }
    // No gravity, no torque, at rest: nothing moves.
    let o = oaca(
        &[
            "dynamics",
            "--urdf",
            &ur5,
            "--q",
            zeros,
            "--v",
            zeros,
            "--a",
            zeros,
            "--tau",
            zeros,
            "--gravity",
            "0,0,0",
        ],
        dir.path(),
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["qdd"]
        .as_array()
        .unwrap()
        .iter()
        .all(|x| x.as_f64().unwrap().abs() < 1e-12));

    write(dir.path(), "bad.urdf", "<robot name=\"r\"><link name=\"a\"/><joint name=\"j\" type=\"revolute\"><parent link=\"nope\"/><child link=\"a\"/><axis xyz=\"0 0 1\"/></joint></robot>");
    assert_clean_failure(
        &oaca(
            &[
                "dynamics", "--urdf", "bad.urdf", "--q", "0", "--v", "0", "--a", "0",
            ],
            dir.path(),
        ),
        "nope",
    );
    write(dir.path(), "junk.urdf", "this is not xml");
    assert_clean_failure(
        &oaca(
            &[
                "dynamics",
                "--urdf",
                "junk.urdf",
                "--q",
                "0",
                "--v",
                "0",
                "--a",
                "0",
            ],
            dir.path(),
        ),
        "junk.urdf",
    );
    assert_clean_failure(
        &oaca(
            &[
                "dynamics",
                "--urdf",
                "missing.urdf",
                "--q",
                "0",
                "--v",
                "0",
                "--a",
                "0",
            ],
            dir.path(),
        ),
        "missing.urdf",
    );
}

#[test]
fn the_two_link_urdf_differs_from_the_closed_form_by_the_rotor_terms_only() {
    let dir = tempfile::tempdir().unwrap();
    let args = ["--q", "0.3,1.1", "--v", "-0.7,0.4", "--a", "2,-1.5"];
    let closed = oaca(
        &[&["dynamics", "--robot", "two-link"][..], &args].concat(),
        dir.path(),
    );
    let general = oaca(
        &[
            &[
                "dynamics",
                "--urdf",
                &urdf("two_link.urdf"),
                "--gravity",
                "0,-9.81,0",
            ][..],
            &args,
        ]
        .concat(),
        dir.path(),
    );
    assert!(
        closed.status.success() && general.status.success(),
        "{}",
        stderr(&general)
    );
    let (c, g): (serde_json::Value, serde_json::Value) = (
        serde_json::from_slice(&closed.stdout).unwrap(),
        serde_json::from_slice(&general.stdout).unwrap(),
    );
    // Gravity does not involve the rotors at all.
    for j in 0..2 {
        let (a, b) = (
            c["gravity_torque"][j].as_f64().unwrap(),
            g["gravity_torque"][j].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-9, "g{j}: {a} vs {b}");
    }
    // A URDF has no rotors (Pinocchio's armature is zero too): the mass matrices differ by
    // exactly the rotor terms of docs/paper.md §7, k_r² I_m on the diagonal and k_r2 I_m2 in b12.
    let b = |v: &serde_json::Value, i: usize, j: usize| v["mass_matrix"][i][j].as_f64().unwrap();
    for (i, j, rotor) in [(0, 0, 100.0), (0, 1, 1.0), (1, 0, 1.0), (1, 1, 100.0)] {
        let d = b(&c, i, j) - b(&g, i, j);
        assert!(
            (d - rotor).abs() < 1e-9,
            "b{}{}: closed form - URDF = {d}, expected {rotor}",
            i + 1,
            j + 1
        );
    }
}

#[test]
fn bench_dynamics_ends_with_one_json_line() {
    let dir = tempfile::tempdir().unwrap();
    let o = oaca(
        &[
            "bench",
            "dynamics",
            "--urdf",
            &urdf("ur5_robot.urdf"),
            "--calls",
            "200",
            "--rounds",
            "2",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    let last: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    for key in ["rnea_us", "crba_us", "aba_us"] {
        assert!(last[key].as_f64().unwrap() > 0.0, "{key}");
    }
    assert_clean_failure(
        &oaca(&["bench", "dynamics", "--urdf", "none.urdf"], dir.path()),
        "none.urdf",
    );
}

#[test]
fn bench_control_ends_with_one_json_line() {
    let dir = tempfile::tempdir().unwrap();
    let ur5 = urdf("ur5_robot.urdf");
    for robot in [
        vec!["--robot", "two-link"],
        vec!["--urdf", &ur5],
        vec!["--urdf", &ur5, "--limits"],
    ] {
        let mut args = vec![
            "bench", "control", "--calls", "20", "--runs", "1", "--rounds", "1",
        ];
        args.extend(&robot);
        let o = oaca(&args, dir.path());
        assert!(o.status.success(), "{robot:?}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        let last: serde_json::Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
        let keys: Vec<&str> = last
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(keys.len(), 5, "{robot:?}: {keys:?}");
        for key in ["controller_us", "floor_us", "plant_us", "period_us"] {
            assert!(last[key].as_f64().unwrap() > 0.0, "{robot:?}: {key}");
        }
        assert_eq!(last["substeps"].as_u64(), Some(1), "{robot:?}: the default");
    }
    assert_clean_failure(
        &oaca(&["bench", "control", "--urdf", "none.urdf"], dir.path()),
        "none.urdf",
    );
    assert_clean_failure(
        &oaca(&["bench", "control", "--robot", "three-link"], dir.path()),
        "--robot",
    );
    assert_clean_failure(
        &oaca(&["bench", "control", "--rounds", "0"], dir.path()),
        "--rounds",
    );
}

#[test]
fn urdf_examples_run_and_oaca_stops_where_pd_overshoots() {
    let dir = tempfile::tempdir().unwrap();
    let examples = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    // A copy in the temporary directory, with the URDF path made absolute.
    let text = std::fs::read_to_string(examples.join("ur5_joint_steps.toml"))
        .unwrap()
        .replace(
            "../crates/dynamics/tests/urdf/ur5_robot.urdf",
            &urdf("ur5_robot.urdf"),
        );
    let mut overshoot = Vec::new();
    for kind in ["oaca", "pd"] {
        let config = write(
            dir.path(),
            &format!("{kind}.toml"),
            &text.replace("kind = \"oaca\"", &format!("kind = \"{kind}\"")),
        );
        let o = oaca(&["run", &config, "--out", kind], dir.path());
        assert!(o.status.success(), "{}", stderr(&o));
        let csv = std::fs::read_to_string(dir.path().join(kind).join("run.csv")).unwrap();
        assert!(
            csv.starts_with("t,q1,q2,q3,q4,q5,q6,dq1,"),
            "{}",
            csv.lines().next().unwrap()
        );
        let s: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(kind).join("summary.json")).unwrap(),
        )
        .unwrap();
        overshoot.push(
            s["overshoot_joint"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap())
                .fold(0.0, f64::max),
        );
    }
    assert!(overshoot[0] < 1e-4, "OACA overshoot {}", overshoot[0]);
    assert!(overshoot[1] > 1e-3, "PD overshoot {}", overshoot[1]);
    for name in ["ur5_task_circle.toml", "panda_task_circle.toml"] {
        let o = oaca(
            &["run", &examples.join(name).to_string_lossy(), "--out", name],
            dir.path(),
        );
        assert!(o.status.success(), "{name}: {}", stderr(&o));
    }
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn axis_prints_the_exact_plant_sample_by_sample() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "axis",
        "--alpha",
        "40",
        "--period",
        "1e-3",
        "--accel-bound",
        "1000",
        "--e0",
        "1",
        "--de0",
        "-41.7",
        "--periods",
        "300",
    ];
    let o = oaca(&args, dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("k,t,e,de,dde,law"));
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 301);
    let num = |r: &[String], i: usize| r[i].parse::<f64>().unwrap();
    for (k, pair) in rows.windows(2).enumerate() {
        let (r, next) = (&pair[0], &pair[1]);
        assert_eq!(r[0], k.to_string());
        // The printed numbers round-trip, so the step can be checked to the bit.
        let (e, de, a, h) = (num(r, 2), num(r, 3), num(r, 4), 1e-3);
        assert_eq!(num(next, 2), e + de * h + 0.5 * a * h * h, "row {k}");
        assert_eq!(num(next, 3), de + a * h, "row {k}");
        assert!(a.abs() <= 1000.0 && num(r, 2) >= 0.0, "row {k}");
        assert!(["pd", "cea", "stop", "saturated"].contains(&r[5].as_str()));
    }
    assert!(rows.iter().any(|r| r[5] == "cea") && rows.iter().any(|r| r[5] == "stop"));
}

#[test]
fn axis_rejects_bad_arguments_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let base = [
        "axis", "--alpha", "40", "--period", "1e-3", "--e0", "1", "--de0", "-2",
    ];
    let with = |extra: &[&str]| {
        let mut v: Vec<&str> = base.to_vec();
        v.extend_from_slice(extra);
        oaca(&v, dir.path())
    };
    let cases: [(&[&str], &str); 6] = [
        (&["--alpha", "2000"], "--alpha"),
        (&["--accel-bound", "0"], "--accel-bound"),
        (&["--position-tolerance", "-1"], "--position-tolerance"),
        (&["--periods", "10000001"], "--periods"),
        (&["--e0", "NaN"], "--e0"),
        (&["--de0", "inf"], "--de0"),
    ];
    for (extra, needle) in cases {
        assert_clean_failure(&with(extra), needle);
    }
    assert_clean_failure(&oaca(&["axis", "--alpha", "40"], dir.path()), "--period");
}

#[test]
fn verify_axis_reports_every_stratum_and_no_violation() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "verify", "axis", "--cases", "20000", "--runs", "90", "--seed", "5",
    ];
    let o = oaca(&args, dir.path());
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let text = stdout(&o);
    for stratum in [
        "region",
        "region-boundary",
        "outside-region",
        "knife-edge",
        "grid-limit",
        "moving-away",
        "alpha-h-edge",
        "extreme-magnitudes",
        "uncovered",
        "with-tolerance",
        "limit-behind",
        "limit-at-target",
        "speed-limit",
    ] {
        assert!(
            text.contains(&format!("  {stratum} ")),
            "{stratum} missing in {text}"
        );
    }
    assert!(text.contains("0 violations"), "{text}");
    // The same seed gives the same tallies (the timings aside).
    let rows = |t: &str| -> Vec<String> {
        t.lines()
            .filter(|l| l.starts_with("  "))
            .map(str::to_string)
            .collect()
    };
    assert_eq!(rows(&stdout(&oaca(&args, dir.path()))), rows(&text));
    assert_clean_failure(
        &oaca(&["verify", "axis", "--cases", "0"], dir.path()),
        "--cases",
    );
}

#[test]
fn verify_arm_reports_both_starts_and_checks_its_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let o = oaca(
        &["verify", "arm", "--robot", "two-link", "--runs", "16"],
        dir.path(),
    );
    assert!(o.status.success(), "{}{}", stdout(&o), stderr(&o));
    let text = stdout(&o);
    for needle in ["in-region", "step-ahead", "0 runs over the stated bounds"] {
        assert!(text.contains(needle), "{needle} missing in {text}");
    }
    assert_clean_failure(
        &oaca(&["verify", "arm", "--runs", "0"], dir.path()),
        "--runs",
    );
    assert_clean_failure(
        &oaca(
            &["verify", "arm", "--urdf", "missing.urdf", "--runs", "2"],
            dir.path(),
        ),
        "--urdf",
    );
    assert_clean_failure(
        &oaca(
            &["verify", "arm", "--robot", "scara", "--runs", "2"],
            dir.path(),
        ),
        "--robot",
    );
}

/// A reader that goes away (`| head`, `| true`) or a full disk loses printed lines, never
/// the run: no panic, and the files are written.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let config = oaca_testkit::SMALL_EXPERIMENT_PATH;
    let mut child = Command::new(env!("CARGO_BIN_EXE_oaca"))
        .args(["run", config, "--out"])
        .arg(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(result.status.success(), "{stderr}");
    assert!(dir.path().join("summary.json").exists());
}
