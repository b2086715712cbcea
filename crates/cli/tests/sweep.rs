//! `oaca sweep` from the outside: a sweep killed with SIGKILL at several moments continues
//! to the same bytes as one never interrupted; the Slurm script's shards merge to them too;
//! bad arguments fail cleanly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

const OACA: &str = env!("CARGO_BIN_EXE_oaca");

/// 1000 half-second runs of the two-link arm: a second or two of work.
const BASE: &str = r#"
name = "base"
duration = 0.5
[controller]
kind = "oaca"
alpha = 20.0
[trajectory]
kind = "waypoints"
space = "joint"
interpolation = "hold"
points = [[0.0, 0.3, 1.2], [0.25, 0.5, 1.0]]
"#;

const SWEEP: &str = r#"
name = "kill"
base = "base.toml"
[[axis]]
key = "controller.kind"
values = ["oaca", "pd"]
[[axis]]
key = "controller.alpha"
linspace = [10.0, 100.0, 5]
[random]
samples = 100
seed = 3
[[random.axis]]
key = "initial.error"
uniform = [-0.5, 0.5]
length = 2
"#;

fn fixture() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), BASE).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), SWEEP).unwrap();
    dir
}

fn oaca(dir: &Path, args: &[&str]) -> Output {
    Command::new(OACA)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn results(dir: &Path) -> [Vec<u8>; 3] {
    ["results.csv", "results.parquet", "sweep.json"].map(|f| std::fs::read(dir.join(f)).unwrap())
}

/// Every file under `dir`, hidden ones and those in subdirectories too.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        let name = e.file_name().into_string().unwrap();
        if e.file_type().unwrap().is_dir() {
            out.extend(tree(&e.path()).into_iter().map(|n| format!("{name}/{n}")));
        } else {
            out.push(name);
        }
    }
    out.sort();
    out
}

fn journal_lines(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("journal")).map_or(0, |j| j.lines().count())
}

#[test]
fn a_sweep_killed_at_any_moment_continues_to_the_same_files() {
    let dir = fixture();
    let whole = oaca(
        dir.path(),
        &["sweep", "run", "sweep.toml", "--out", "whole"],
    );
    assert!(
        whole.status.success(),
        "{}",
        String::from_utf8_lossy(&whole.stderr)
    );
    let stdout = String::from_utf8_lossy(&whole.stdout);
    assert!(
        stdout.starts_with("sweep kill: 1000 runs, 0 stopped, 1000 computed now in "),
        "{stdout}"
    );
    let want = results(&dir.path().join("whole"));
    let out = dir.path().join("out");
    // Killed before any chunk (while checking the runs), after the first chunks, and
    // halfway; 1000 runs are 250 chunks.
    let moments: [&dyn Fn(&Path) -> bool; 3] =
        [&|_| true, &|out| journal_lines(out) >= 3, &|out| {
            journal_lines(out) >= 125
        }];
    let mut killed_with_work = 0;
    for (i, moment) in moments.iter().enumerate() {
        let mut child = Command::new(OACA)
            .args(["sweep", "run", "sweep.toml", "--out", "out"])
            .current_dir(dir.path())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let start = Instant::now();
        while !moment(&out) && start.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(2));
        }
        if i == 0 {
            std::thread::sleep(Duration::from_millis(5));
        }
        child.kill().unwrap(); // SIGKILL
        let status = child.wait().unwrap();
        if status.code().is_none() {
            killed_with_work += usize::from(journal_lines(&out) > 0);
        }
    }
    assert!(killed_with_work >= 1, "no kill landed mid-sweep");
    let last = oaca(dir.path(), &["sweep", "run", "sweep.toml", "--out", "out"]);
    assert!(
        last.status.success(),
        "{}",
        String::from_utf8_lossy(&last.stderr)
    );
    assert!(results(&out) == want, "the resumed files differ");
    // Nothing is left behind: no chunks, journal, lock or temporary files.
    assert_eq!(tree(&out), ["results.csv", "results.parquet", "sweep.json"]);
    // --restart computes everything again, to the same files.
    let again = oaca(
        dir.path(),
        &[
            "sweep",
            "run",
            "sweep.toml",
            "--out",
            "out",
            "--restart",
            "--jobs",
            "1",
        ],
    );
    assert!(String::from_utf8_lossy(&again.stdout).contains("1000 computed now"));
    assert!(results(&out) == want);
}

#[test]
fn the_slurm_script_runs_shards_that_merge_to_the_whole_sweep() {
    let dir = fixture();
    let small = SWEEP.replace("samples = 100", "samples = 3");
    std::fs::write(dir.path().join("sweep.toml"), small).unwrap();
    let script: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "..",
        "..",
        "examples",
        "slurm_sweep.sh",
    ]
    .iter()
    .collect();
    let slurm = |args: &[&str], task: Option<u32>| {
        let mut c = Command::new("bash");
        c.arg(&script)
            .args(args)
            .current_dir(dir.path())
            .env("OACA", OACA);
        if let Some(k) = task {
            c.env("SLURM_ARRAY_TASK_ID", k.to_string())
                .env("SLURM_ARRAY_TASK_COUNT", "3")
                .env("SLURM_ARRAY_TASK_MIN", "1")
                .env("SLURM_ARRAY_TASK_MAX", "3")
                .env("SLURM_CPUS_PER_TASK", "1");
        }
        c.output().unwrap()
    };
    for k in 1..=3 {
        let o = slurm(&["sweep.toml", "cluster"], Some(k));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let m = slurm(&["--merge", "cluster"], None);
    assert!(m.status.success(), "{}", String::from_utf8_lossy(&m.stderr));
    let whole = oaca(
        dir.path(),
        &["sweep", "run", "sweep.toml", "--out", "whole"],
    );
    assert!(whole.status.success());
    assert!(results(&dir.path().join("cluster")) == results(&dir.path().join("whole")));
    // Outside an array job, the script says what it needs.
    let o = slurm(&["sweep.toml", "cluster"], None);
    assert!(String::from_utf8_lossy(&o.stderr).contains("not an array task"));
}

#[test]
fn bad_sweep_arguments_fail_cleanly() {
    let dir = fixture();
    std::fs::write(
        dir.path().join("nobase.toml"),
        "name = \"n\"\n[[part]]\nname = \"a\"\nbase = \"missing.toml\"\n",
    )
    .unwrap();
    for (args, needle) in [
        (
            &["sweep", "run", "sweep.toml", "--shard", "0/2"][..],
            "is not K/N with 1 ≤ K ≤ N",
        ),
        (
            &["sweep", "run", "sweep.toml", "--shard", "3/2"][..],
            "is not K/N",
        ),
        (
            &["sweep", "run", "sweep.toml", "--shard", "x"][..],
            "is not K/N",
        ),
        (&["sweep", "run", "sweep.toml", "--jobs", "0"][..], "--jobs"),
        (
            &["sweep", "run", "nowhere.toml"][..],
            "nowhere.toml: No such file",
        ),
        (
            &["sweep", "run", "nobase.toml"][..],
            "part[0].base: cannot read",
        ),
        (&["sweep", "merge", "m"][..], "DIRS"),
        (
            &["sweep", "merge", "m", "nowhere"][..],
            "nowhere holds no sweep",
        ),
    ] {
        let o = oaca(dir.path(), args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !o.status.success() && o.status.code() != Some(101),
            "{args:?}: {err}"
        );
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn paths_in_values_are_relative_to_the_sweep_file_wherever_it_is_run_from() {
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir_all(sub.join("bases")).unwrap();
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dynamics/tests/urdf/two_link.urdf"
    );
    std::fs::copy(urdf, sub.join("arm.urdf")).unwrap();
    let base = BASE.replace("[initial]", "") + "[initial]\nerror = [0.1]\nerror_rate = [0.0]\n";
    std::fs::write(sub.join("bases/base.toml"), base).unwrap();
    let sweep = "name = \"paths\"\nbase = \"bases/base.toml\"\n[[axis]]\nkey = \"robot.urdf\"\nvalues = [\"arm.urdf\"]\n";
    std::fs::write(sub.join("sweep.toml"), sweep).unwrap();
    for (cwd, path) in [
        (dir.path(), "sub/sweep.toml"),
        (sub.as_path(), "sweep.toml"),
    ] {
        let o = oaca(cwd, &["sweep", "run", path, "--out", "out"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
}

/// Two parts (the two-link arm with and without a payload), OACA and PD in pairs: the
/// report's tables agree with results.csv, its page is self-contained, and every run's
/// printed config reruns to the same metrics.
#[test]
fn the_report_agrees_with_the_results_and_any_run_reruns_from_its_config() {
    let dir = fixture();
    let d = dir.path();
    std::fs::write(
        d.join("parts.toml"),
        r#"
name = "parts"
[[axis]]
key = "controller.kind"
values = ["oaca", "pd"]
[[axis]]
key = "controller.alpha"
values = [20.0, 80.0]
[[part]]
name = "light"
base = "base.toml"
[part.random]
samples = 3
seed = 1
common = true
[[part.random.axis]]
key = "initial.error"
uniform = [-0.5, 0.5]
length = 2
[[part]]
name = "heavy"
base = "base.toml"
[[part.axis]]
key = "plant.payload"
values = [5.0]
[[figure]]
kind = "heatmap"
x = "controller.alpha"
y = "controller.kind"
metric = "mae_joint"
[[figure]]
kind = "lines"
x = "controller.alpha"
metric = "overshoot_joint"
"#,
    )
    .unwrap();
    let out = oaca(d, &["sweep", "run", "parts.toml", "--out", "r", "--report"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = d.join("r");
    // The heatmap once per part, then the lines.
    for f in [
        "report.md",
        "report.html",
        "report-1.png",
        "report-2.png",
        "report-3.svg",
    ] {
        assert!(r.join(f).exists(), "{f}");
    }
    assert!(!r.join("report-4.png").exists(), "three figures drawn");
    let md = std::fs::read_to_string(r.join("report.md")).unwrap();
    let html = std::fs::read_to_string(r.join("report.html")).unwrap();
    assert!(!html.contains("src=\"report-"), "figures are embedded");
    assert_eq!(html.matches("data:image/png;base64,").count(), 3);
    // The worst overshoot of each part and controller, found independently in results.csv.
    let csv = std::fs::read_to_string(r.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 2 * 2 * 3 + 2 * 2);
    for part in ["light", "heavy"] {
        for kind in ["oaca", "pd"] {
            let worst = rows
                .iter()
                .filter(|row| row[col("part")] == part && row[col("controller.kind")] == kind)
                .map(|row| {
                    let ov = |j: &str| {
                        row[col(&format!("overshoot_joint_{j}"))]
                            .parse::<f64>()
                            .unwrap()
                    };
                    (ov("1").max(ov("2")), row[0].clone())
                })
                .max_by(|a, b| a.0.total_cmp(&b.0))
                .unwrap();
            let line = md
                .lines()
                .find(|l| l.starts_with(&format!("| {part} | {kind} |")))
                .unwrap();
            let cell = line.split(" | ").nth(4).unwrap();
            assert!(
                cell.ends_with(&format!("({})", worst.1)),
                "{line}: worst run {}",
                worst.1
            );
            assert_eq!(
                cell.split(' ').next().unwrap(),
                oaca_report::report::number(worst.0),
                "{line}"
            );
        }
    }
    // Each part pairs OACA with PD on every run but the controller.
    assert!(md.contains("| light | pd | overshoot | 6 |"), "{md}");
    assert!(md.contains("| heavy | pd | overshoot | 2 |"), "{md}");
    // A run's config, printed and run elsewhere, gives its row's metrics to the bit.
    let run = 7;
    let out = oaca(
        d,
        &["sweep", "config", "parts.toml", "--run", &run.to_string()],
    );
    assert!(out.status.success());
    let elsewhere = tempfile::tempdir().unwrap();
    std::fs::write(elsewhere.path().join("run.toml"), &out.stdout).unwrap();
    let done = oaca(elsewhere.path(), &["run", "run.toml", "--out", "o"]);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    // Read as text: serde_json's default float parsing may miss the last bit.
    let summary = std::fs::read_to_string(elsewhere.path().join("o/summary.json")).unwrap();
    let list = summary.split("\"mae_joint\": [").nth(1).unwrap();
    let mae: Vec<f64> = list[..list.find(']').unwrap()]
        .split(',')
        .map(|x| x.trim().parse().unwrap())
        .collect();
    let row = &rows[run];
    assert_eq!(mae.len(), 2);
    for (j, v) in mae.iter().enumerate() {
        let cell: f64 = row[col(&format!("mae_joint_{}", j + 1))].parse().unwrap();
        assert_eq!(cell, *v, "joint {}", j + 1);
    }
    // Not a finished sweep, and a run that is not there: errors, no panic.
    for args in [
        vec!["sweep", "report", "."],
        vec!["sweep", "config", "parts.toml", "--run", "16"],
    ] {
        let out = oaca(d, &args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(String::from_utf8_lossy(&out.stderr).starts_with("error: "));
    }
}

/// What the review found: runs that differ in a random draw are not pairs; a figure's metric
/// must exist for the sweep's robots; a table value's path is the sweep file's; a report
/// refuses results that are not the sweep's.
#[test]
fn reports_pair_only_like_runs_and_refuse_what_is_not_the_sweep() {
    let dir = fixture();
    let d = dir.path();
    let sweep = |extra: &str| {
        format!(
            "name = \"r\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"controller.kind\"\nvalues = [\"oaca\", \"pd\"]\n[random]\nsamples = 1\nseed = 1\n[[random.axis]]\nkey = \"plant.mass_scale\"\nuniform = [0.5, 1.5]\n{extra}"
        )
    };
    std::fs::write(d.join("own.toml"), sweep("")).unwrap();
    let out = oaca(d, &["sweep", "run", "own.toml", "--out", "own", "--report"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let md = std::fs::read_to_string(d.join("own/report.md")).unwrap();
    assert!(
        !md.contains("run for run"),
        "runs with their own draws are no pairs"
    );
    let common = sweep("").replace("seed = 1\n", "seed = 1\ncommon = true\n");
    std::fs::write(d.join("common.toml"), common).unwrap();
    let out = oaca(
        d,
        &["sweep", "run", "common.toml", "--out", "common", "--report"],
    );
    assert!(out.status.success());
    let md = std::fs::read_to_string(d.join("common/report.md")).unwrap();
    assert!(md.contains("| pd | overshoot | 1 |"), "{md}");
    // The two-link arm has no third joint.
    let third = sweep("[[figure]]\nkind = \"distribution\"\nmetric = \"overshoot_joint_3\"\n");
    std::fs::write(d.join("third.toml"), third).unwrap();
    let out = oaca(d, &["sweep", "run", "third.toml", "--out", "third"]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("figure[0].metric"), "{err}");
    assert!(!d.join("third").exists(), "nothing is written");
    // A table's path, relative to the sweep file in another directory than the base.
    std::fs::create_dir(d.join("sub")).unwrap();
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../dynamics/tests/urdf/ur5_robot.urdf");
    std::fs::copy(urdf, d.join("sub/arm.urdf")).unwrap();
    std::fs::write(
        d.join("sub/ur5.toml"),
        "name = \"u\"\nbase = \"../ur5_base.toml\"\n[[axis]]\nkey = \"robot\"\nvalues = [{ urdf = \"arm.urdf\" }]\n",
    )
    .unwrap();
    std::fs::write(
        d.join("ur5_base.toml"),
        "name = \"b\"\nduration = 0.01\n[robot]\nurdf = \"sub/arm.urdf\"\n[controller]\nkind = \"pd\"\nalpha = 20.0\n[trajectory]\nkind = \"waypoints\"\ninterpolation = \"hold\"\npoints = [[0.0, 0.0, -1.2, 1.6, -1.97, -1.57, 0.0]]\n",
    )
    .unwrap();
    let out = oaca(d, &["sweep", "run", "sub/ur5.toml", "--out", "u"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Results cut short, or edited, are not the sweep's.
    let csv = d.join("common/results.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let cut: Vec<&str> = text.lines().take(2).collect();
    std::fs::write(&csv, cut.join("\n") + "\n").unwrap();
    let out = oaca(d, &["sweep", "report", "common"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("has 1 rows, not the 2 runs"));
}
