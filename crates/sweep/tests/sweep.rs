//! Sweeps end to end, through the library: the files are byte-identical across workers,
//! shards and resumed runs; merge refuses incomplete or mixed shards; the Parquet file holds
//! the CSV's rows; bad runs are named before anything runs.

use oaca_sweep::{merge, run, Options, Plan, Progress, Shard, SweepError};
use std::path::{Path, PathBuf};

const URDF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../dynamics/tests/urdf");

/// The two-link arm on a fifth of a second of joint-space steps. A third of a second is
/// enough to cross zero error for PD from the random starts.
const BASE: &str = r#"
name = "base"
duration = 0.2
[controller]
kind = "oaca"
alpha = 20.0
[trajectory]
kind = "waypoints"
space = "joint"
interpolation = "hold"
points = [[0.0, 0.3, 1.2], [0.1, 0.5, 1.0]]
[initial]
error = [0.2, -0.1]
error_rate = [-8.0]
"#;

/// 2 × 2 grid points × 3 draws: half the runs have a plant a thousandth as heavy as the
/// model, and diverge.
const SWEEP: &str = r#"
name = "test"
base = "base.toml"
[[axis]]
key = "controller.kind"
values = ["oaca", "pd"]
[[axis]]
key = "plant.mass_scale"
values = [1.0, 0.001]
[random]
samples = 3
seed = 11
[[random.axis]]
key = "initial.error"
uniform = [-0.4, 0.4]
length = 2
"#;

struct Fixture {
    dir: tempfile::TempDir,
}

impl Fixture {
    fn new(sweep: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("base.toml"), BASE).unwrap();
        std::fs::write(dir.path().join("sweep.toml"), sweep).unwrap();
        Self { dir }
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    fn plan(&self) -> Plan {
        Plan::load(&self.path("sweep.toml")).unwrap()
    }

    fn run(
        &self,
        out: &str,
        jobs: usize,
        shard: Option<&str>,
    ) -> Result<oaca_sweep::Outcome, SweepError> {
        run(
            &self.plan(),
            &Options {
                out: self.path(out),
                jobs: Some(jobs),
                shard: shard.map(|s| s.parse().unwrap()),
                restart: false,
            },
            &(),
        )
    }
}

fn files(dir: &Path) -> [Vec<u8>; 3] {
    ["results.csv", "results.parquet", "sweep.json"].map(|f| std::fs::read(dir.join(f)).unwrap())
}

/// Every file in `dir`, hidden ones too.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    names
}

#[test]
fn workers_and_shards_write_the_same_bytes_and_failures_are_rows() {
    let f = Fixture::new(SWEEP);
    let one = f.run("one", 1, None).unwrap();
    assert_eq!((one.runs, one.computed, one.stopped), (12, 12, 6));
    f.run("two", 2, None).unwrap();
    assert_eq!(files(&f.path("one")), files(&f.path("two")));
    // Nothing but the results is left.
    assert_eq!(
        listing(&f.path("one")),
        ["results.csv", "results.parquet", "sweep.json"]
    );
    for k in 1..=5 {
        let o = f
            .run(&format!("shard{k}"), 2, Some(&format!("{k}/5")))
            .unwrap();
        assert_eq!(o.runs, if k <= 2 { 3 } else { 2 });
    }
    let dirs: Vec<PathBuf> = (1..=5).map(|k| f.path(&format!("shard{k}"))).collect();
    let merged = merge(&f.path("merged"), &dirs).unwrap();
    assert_eq!((merged.runs, merged.stopped), (12, 6));
    assert_eq!(files(&f.path("one")), files(&f.path("merged")));

    // The diverged runs are the light plant's, and say so; the others ran to the end.
    let csv = String::from_utf8(files(&f.path("one"))[0].clone()).unwrap();
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (r, row) in rows.records().enumerate() {
        let row = row.unwrap();
        assert_eq!(row[col("run")], r.to_string());
        let light = &row[col("plant.mass_scale")] == "0.001";
        assert_eq!(light, (r / 3) % 2 == 1, "run {r}");
        let stopped = &row[col("stopped")];
        assert_eq!(!stopped.is_empty(), light, "run {r}: {stopped}");
        if light {
            assert!(stopped.contains("diverged"), "{stopped}");
        } else {
            assert_eq!(&row[col("samples")], "201");
        }
        assert_eq!(&row[col("controller.kind")], ["oaca", "pd"][r / 6]);
        let e1: f64 = row[col("initial.error_1")].parse().unwrap();
        assert!((-0.4..0.4).contains(&e1));
    }
}

#[test]
fn merge_refuses_missing_overlapping_foreign_and_unfinished_shards() {
    let f = Fixture::new(SWEEP);
    for k in 1..=3 {
        f.run(&format!("s{k}"), 1, Some(&format!("{k}/3"))).unwrap();
    }
    let s = |k: u32| f.path(&format!("s{k}"));
    let err = |dirs: &[PathBuf]| merge(&f.path("m"), dirs).unwrap_err().to_string();
    assert!(err(&[s(1), s(3)]).contains("shard 2/3 of the sweep test is missing"));
    assert!(err(&[s(1), s(2), s(3), s(2)]).contains("shards overlap"));
    assert!(err(&[]).contains("no shard"));
    // A shard of another split of the same sweep.
    f.run("half", 1, Some("1/2")).unwrap();
    assert!(err(&[s(1), s(2), f.path("half")]).contains("is shard 1/2"));
    // The whole sweep is not a shard.
    f.run("whole", 1, None).unwrap();
    assert!(err(&[s(1), f.path("whole")]).contains("not a shard"));
    // A shard of another sweep.
    let other = Fixture::new(&SWEEP.replace("seed = 11", "seed = 12"));
    other.run("s2", 1, Some("2/3")).unwrap();
    assert!(err(&[s(1), other.path("s2"), s(3)]).contains("not a shard of the same sweep"));
    // A shard still running (its journal is there).
    std::fs::write(s(3).join("journal"), "").unwrap();
    assert!(err(&[s(1), s(2), s(3)]).contains("not finished"));
    std::fs::remove_file(s(3).join("journal")).unwrap();
    // A shard whose results lost a row.
    let csv = std::fs::read_to_string(s(2).join("results.csv")).unwrap();
    let cut: Vec<&str> = csv.lines().collect();
    std::fs::write(
        s(2).join("results.csv"),
        cut[..cut.len() - 1].join("\n") + "\n",
    )
    .unwrap();
    assert!(err(&[s(1), s(2), s(3)]).contains("has 3 rows, not 4"));
    assert!(!f.path("m").join("results.csv").exists());
}

#[test]
fn the_parquet_file_holds_the_csv_rows() {
    use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, StringArray};
    use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
    // limits.torque mixes text and lists: one text column of TOML; the tolerance mixes
    // integers and floats: numbers.
    let f = Fixture::new(&format!(
        "{SWEEP}[[axis]]\nkey = \"limits.torque\"\nvalues = [\"none\", [500.0, 300.0]]\n[[axis]]\nkey = \"controller.position_tolerance\"\nvalues = [0, 1e-5]\n"
    ));
    f.run("out", 2, None).unwrap();
    let [csv, parquet, _] = files(&f.path("out"));
    let mut reader = csv::Reader::from_reader(csv.as_slice());
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 48);
    assert_eq!(&parquet[..4], b"PAR1");
    let file = std::fs::File::open(f.path("out/results.parquet")).unwrap();
    let batches: Vec<_> = ParquetRecordBatchReaderBuilder::try_new(file)
        .unwrap()
        .build()
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let schema = batches[0].schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    assert_eq!(names, header);
    assert_eq!(batches.iter().map(|b| b.num_rows()).sum::<usize>(), 48);
    let mut offset = 0;
    for batch in &batches {
        for (j, column) in batch.columns().iter().enumerate() {
            for i in 0..batch.num_rows() {
                let cell = &rows[offset + i][j];
                let value = if column.is_null(i) {
                    String::new()
                } else if let Some(a) = column.as_any().downcast_ref::<Float64Array>() {
                    // The CSV's text parses to exactly the stored number.
                    assert_eq!(cell.parse::<f64>().unwrap().to_bits(), a.value(i).to_bits());
                    cell.to_string()
                } else if let Some(a) = column.as_any().downcast_ref::<Int64Array>() {
                    a.value(i).to_string()
                } else if let Some(a) = column.as_any().downcast_ref::<BooleanArray>() {
                    a.value(i).to_string()
                } else {
                    let a = column.as_any().downcast_ref::<StringArray>().unwrap();
                    a.value(i).to_string()
                };
                assert_eq!(&value, cell, "row {}, column {}", offset + i, header[j]);
            }
        }
        offset += batch.num_rows();
    }
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let torque: Vec<&str> = rows.iter().map(|r| &r[col("limits.torque")]).collect();
    // The torque axis moves every 2 × 3 runs.
    assert_eq!(torque[0], "\"none\"");
    assert_eq!(torque[6], "[500.0, 300.0]");
    assert_eq!(&rows[6][col("limits_torque_2")], "300.0");
    assert_eq!(&rows[0][col("limits_torque_2")], "");
    assert_eq!(&rows[0][col("controller.position_tolerance")], "0.0");
    assert_eq!(&rows[3][col("controller.position_tolerance")], "0.00001");
}

#[test]
fn robots_of_different_sizes_share_the_largest_columns() {
    let sweep = format!(
        r#"
name = "robots"
base = "base.toml"
[[axis]]
keys = ["robot.urdf", "trajectory.points", "initial.error", "initial.error_rate"]
values = [
  ["{URDF}/two_link.urdf", [[0.0, 0.3, 1.2]], [0.1], [0.0]],
  ["{URDF}/three_dof.urdf", [[0.0, 0.1, 0.2, 0.3]], [0.1], [0.0]],
]
"#
    );
    let f = Fixture::new(&sweep);
    f.run("out", 2, None).unwrap();
    let csv = std::fs::read_to_string(f.path("out/results.csv")).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert!(header.iter().all(|h| h != "mae_joint_4"));
    let rows: Vec<_> = reader.records().map(Result::unwrap).collect();
    assert_eq!(&rows[0][col("mae_joint_3")], "");
    assert_ne!(&rows[1][col("mae_joint_3")], "");
    assert_ne!(&rows[0][col("mae_joint_2")], "");
    // The URDF path is a text column as written; the reference's rows, TOML text.
    assert!(rows[1][col("robot.urdf")].ends_with("three_dof.urdf"));
    assert_eq!(&rows[1][col("trajectory.points")], "[[0.0, 0.1, 0.2, 0.3]]");
}

#[test]
fn a_bad_run_is_named_with_its_values_before_anything_runs() {
    let f = Fixture::new(&SWEEP.replace("values = [1.0, 0.001]", "values = [1.0, -2.0]"));
    let e = f.run("out", 2, None).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "run 3 (controller.kind = \"oaca\", plant.mass_scale = -2.0, initial.error = ["
        ),
        "{e}"
    );
    assert!(
        e.contains(": plant.mass_scale: must be finite and positive, got -2"),
        "{e}"
    );
    assert!(e.ends_with("(and 5 more runs are invalid)"), "{e}");
    assert!(!f.path("out").exists());
    // A key the config does not have.
    let f = Fixture::new(&SWEEP.replace("plant.mass_scale", "plant.mass_scael"));
    let e = f.run("out", 1, None).unwrap_err().to_string();
    assert!(
        e.contains("plant.mass_scael: unknown field `mass_scael`"),
        "{e}"
    );
    // A random draw that cannot be a list of the key's type.
    let f = Fixture::new(&SWEEP.replace("initial.error\"", "controller.space\""));
    let e = f.run("out", 1, None).unwrap_err().to_string();
    assert!(e.contains("): controller.space: "), "{e}");
    // A sweep file's own errors name its fields; a base that is not a config, its own.
    let f = Fixture::new(&SWEEP.replace("samples = 3", "samples = 0"));
    let e = Plan::load(&f.path("sweep.toml")).unwrap_err().to_string();
    assert!(
        e.ends_with("sweep.toml: random.samples: must be at least 1"),
        "{e}"
    );
    std::fs::write(
        f.path("base.toml"),
        BASE.replace("alpha = 20.0", "alpha = \"x\""),
    )
    .unwrap();
    let e = Plan::load(&f.path("sweep.toml")).unwrap_err().to_string();
    assert!(
        e.starts_with("base config ") && e.contains("controller.alpha"),
        "{e}"
    );
}

/// Stops the sweep, as a crash would, after some runs.
struct CrashAfter(std::sync::atomic::AtomicU64);

impl Progress for CrashAfter {
    fn run_finished(&self) {
        if self.0.fetch_sub(1, std::sync::atomic::Ordering::SeqCst) == 1 {
            panic!("crash");
        }
    }
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_bytes_and_checks_its_chunks() {
    // 60 runs in chunks of 4.
    let f = Fixture::new(&SWEEP.replace("samples = 3", "samples = 15"));
    f.run("whole", 2, None).unwrap();
    let opts = |restart| Options {
        out: f.path("out"),
        jobs: Some(1),
        shard: None,
        restart,
    };
    let crash = CrashAfter(30.into());
    let panicked = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run(&f.plan(), &opts(false), &crash)
    }));
    assert!(panicked.is_err());
    let journal = std::fs::read_to_string(f.path("out/journal")).unwrap();
    let lines: Vec<&str> = journal.lines().collect();
    assert!((5..=8).contains(&lines.len()), "{journal}");
    // A chunk whose bytes changed, and a half-written last line, are not done.
    let first = lines[0].split(' ').nth(1).unwrap();
    std::fs::write(f.path(&format!("out/chunks/{first}.csv")), "9,x\n").unwrap();
    let mut j = std::fs::OpenOptions::new()
        .append(true)
        .open(f.path("out/journal"))
        .unwrap();
    std::io::Write::write_all(&mut j, b"chunk 14 0123").unwrap();
    let resumed = run(&f.plan(), &opts(false), &()).unwrap();
    assert_eq!(resumed.computed, 60 - 4 * (lines.len() as u64 - 1));
    assert_eq!(files(&f.path("whole")), files(&f.path("out")));
    assert_eq!(
        listing(&f.path("out")),
        ["results.csv", "results.parquet", "sweep.json"]
    );
    // Done: the same command again computes nothing.
    assert_eq!(run(&f.plan(), &opts(false), &()).unwrap().computed, 0);

    // The sweep or its base changed: refused, with the reason; --restart starts over.
    std::fs::write(
        f.path("sweep.toml"),
        SWEEP.replace("samples = 3", "samples = 15") + "# edited\n",
    )
    .unwrap();
    let e = run(&f.plan(), &opts(false), &()).unwrap_err().to_string();
    assert!(
        e.contains("another sweep file, or of this one before it changed; `--restart` discards it"),
        "{e}"
    );
    std::fs::write(
        f.path("sweep.toml"),
        SWEEP.replace("samples = 3", "samples = 15"),
    )
    .unwrap();
    std::fs::write(f.path("base.toml"), BASE.to_string() + "# edited\n").unwrap();
    let e = run(&f.plan(), &opts(false), &()).unwrap_err().to_string();
    assert!(e.contains("the base config changed"), "{e}");
    let fresh = run(&f.plan(), &opts(true), &()).unwrap();
    assert_eq!(fresh.computed, 60);
    // The edit is a comment: the same rows, another base hash.
    assert_eq!(files(&f.path("whole"))[..2], files(&f.path("out"))[..2]);
    let shard = Options {
        shard: Some(Shard { index: 1, count: 2 }),
        ..opts(false)
    };
    let e = run(&f.plan(), &shard, &()).unwrap_err().to_string();
    assert!(e.contains("it holds the whole sweep, not shard 1/2"), "{e}");
}

/// Asks to stop once `0` runs have finished.
struct CancelAfter(std::sync::atomic::AtomicU64);

impl Progress for CancelAfter {
    fn run_finished(&self) {
        let _ = self.0.fetch_update(
            std::sync::atomic::Ordering::SeqCst,
            std::sync::atomic::Ordering::SeqCst,
            |n| n.checked_sub(1),
        );
    }
    fn cancelled(&self) -> bool {
        self.0.load(std::sync::atomic::Ordering::SeqCst) == 0
    }
}

#[test]
fn a_cancelled_sweep_stops_keeps_its_chunks_and_resumes_to_the_same_bytes() {
    // 60 runs in chunks of 4, on one worker: it stops within the chunk of the 10th run.
    let f = Fixture::new(&SWEEP.replace("samples = 3", "samples = 15"));
    f.run("whole", 2, None).unwrap();
    let opts = Options {
        out: f.path("out"),
        jobs: Some(1),
        shard: None,
        restart: false,
    };
    let e = run(&f.plan(), &opts, &CancelAfter(10.into())).unwrap_err();
    assert!(matches!(e, SweepError::Cancelled { .. }), "{e}");
    assert!(
        e.to_string().contains("a later run resumes from them"),
        "{e}"
    );
    let journal = std::fs::read_to_string(f.path("out/journal")).unwrap();
    assert_eq!(journal.lines().count(), 2, "{journal}");
    let resumed = run(&f.plan(), &opts, &()).unwrap();
    assert_eq!(resumed.computed, 60 - 8);
    assert_eq!(files(&f.path("whole")), files(&f.path("out")));
}

#[test]
fn a_directory_another_sweep_is_writing_is_refused_and_kept_runs_are_written() {
    let f = Fixture::new(&format!("keep_runs = true\n{SWEEP}"));
    std::fs::create_dir_all(f.path("out")).unwrap();
    let held = std::fs::File::create(f.path("out/.oaca-sweep.lock")).unwrap();
    held.lock().unwrap();
    let e = f.run("out", 1, None).unwrap_err().to_string();
    assert!(e.ends_with("another `oaca sweep` is writing here"), "{e}");
    drop(held);
    f.run("out", 2, None).unwrap();
    let runs = listing(&f.path("out/runs"));
    assert_eq!(runs.len(), 12);
    assert_eq!(runs[0], "run-00.csv");
    let csv = std::fs::read_to_string(f.path("out/runs/run-11.csv")).unwrap();
    assert!(csv.starts_with("t,q1,q2,dq1,dq2,"), "{csv}");
}

#[test]
fn what_a_kill_leaves_is_removed_and_restart_removes_only_the_sweeps_files() {
    let f = Fixture::new(&format!("keep_runs = true\n{SWEEP}"));
    f.run("out", 2, None).unwrap();
    let out = f.path("out");
    // A writer killed before its rename, in each directory, and chunks whose journal was
    // removed before them.
    let pid = std::process::id();
    for d in [out.clone(), out.join("runs")] {
        std::fs::write(d.join(format!(".oaca-{pid}-abc123.tmp")), "half").unwrap();
    }
    std::fs::create_dir_all(out.join("chunks")).unwrap();
    std::fs::write(out.join("chunks/0.csv"), "0,x\n").unwrap();
    assert_eq!(f.run("out", 1, None).unwrap().computed, 0);
    assert_eq!(
        listing(&out),
        ["results.csv", "results.parquet", "runs", "sweep.json"]
    );
    assert_eq!(listing(&out.join("runs")).len(), 12);
    // --restart removes the sweep's files; a note of the user's in runs/ or chunks/ stays,
    // and a link out of the directory is not followed.
    std::fs::write(out.join("runs/notes.txt"), "mine").unwrap();
    std::fs::write(out.join("mine.txt"), "mine").unwrap();
    std::fs::create_dir_all(out.join("chunks")).unwrap();
    std::fs::write(out.join("chunks/notes.txt"), "mine").unwrap();
    let elsewhere = f.path("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("run-00.csv"), "mine").unwrap();
    let restart = Options {
        out: out.clone(),
        jobs: Some(2),
        shard: None,
        restart: true,
    };
    assert_eq!(run(&f.plan(), &restart, &()).unwrap().computed, 12);
    assert!(out.join("runs/notes.txt").exists() && out.join("mine.txt").exists());
    assert!(out.join("chunks/notes.txt").exists());
    std::fs::rename(out.join("runs"), f.path("runs-moved")).unwrap();
    std::os::unix::fs::symlink(&elsewhere, out.join("runs")).unwrap();
    let keep = Options {
        jobs: Some(1),
        ..restart.clone()
    };
    let e = run(&f.plan(), &keep, &());
    assert!(elsewhere.join("run-00.csv").exists(), "{e:?}");
    // A directory that is not a sweep's keeps everything, --restart or not.
    let foreign = f.path("foreign");
    std::fs::create_dir_all(foreign.join("chunks")).unwrap();
    std::fs::write(foreign.join("chunks/1.csv"), "mine").unwrap();
    std::fs::write(foreign.join("journal"), "mine").unwrap();
    let e = run(
        &f.plan(),
        &Options {
            out: foreign.clone(),
            ..restart
        },
        &(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("it holds results without a sweep.json"), "{e}");
    assert!(foreign.join("chunks/1.csv").exists() && foreign.join("journal").exists());
    // An output that is a file.
    std::fs::write(f.path("file"), "").unwrap();
    let e = f.run("file", 1, None).unwrap_err().to_string();
    assert!(e.ends_with("file: not a directory"), "{e}");
}

#[test]
fn every_shard_checks_every_run_and_a_changed_urdf_is_refused() {
    let f = Fixture::new(&SWEEP.replace("values = [1.0, 0.001]", "values = [1.0, 0.001, -1.0]"));
    // The bad runs are 6.. of 18: every shard refuses, not only theirs.
    for k in 1..=3 {
        let e = f
            .run("s", 1, Some(&format!("{k}/18")))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("run 6 "), "{e}");
    }
    let urdf = f.path("arm.urdf");
    std::fs::copy(format!("{URDF}/two_link.urdf"), &urdf).unwrap();
    let sweep = "name = \"u\"\nbase = \"base.toml\"\n[[axis]]\nkey = \"robot.urdf\"\nvalues = [\"arm.urdf\"]\n[[axis]]\nkey = \"initial.error_rate\"\nvalues = [[0.0], [0.1]]\n";
    std::fs::write(f.path("sweep.toml"), sweep).unwrap();
    f.run("u", 1, None).unwrap();
    let text = std::fs::read_to_string(&urdf).unwrap();
    std::fs::write(&urdf, text.replacen("<mass value=\"", "<mass value=\"1", 1)).unwrap();
    let e = f.run("u", 1, None).unwrap_err().to_string();
    assert!(
        e.contains("arm.urdf changed since its work was done"),
        "{e}"
    );
}

#[test]
fn merge_never_overwrites_a_shard_or_other_results() {
    let f = Fixture::new(SWEEP);
    for k in 1..=2 {
        f.run(&format!("s{k}"), 1, Some(&format!("{k}/2"))).unwrap();
    }
    let dirs = [f.path("s1"), f.path("s2")];
    let e = merge(&f.path("s1"), &dirs).unwrap_err().to_string();
    assert!(e.contains("is a shard"), "{e}");
    let other = Fixture::new(&SWEEP.replace("seed = 11", "seed = 5"));
    other.run("whole", 1, None).unwrap();
    let e = merge(&other.path("whole"), &dirs).unwrap_err().to_string();
    assert!(e.contains("holds other results"), "{e}");
    std::fs::create_dir_all(f.path("stray")).unwrap();
    std::fs::write(f.path("stray/results.csv"), "mine").unwrap();
    let e = merge(&f.path("stray"), &dirs).unwrap_err().to_string();
    assert!(e.contains("it holds results without a sweep.json"), "{e}");
    // The same merge again is allowed: it writes the same files.
    merge(&f.path("m"), &dirs).unwrap();
    merge(&f.path("m"), &dirs).unwrap();
    f.run("whole", 2, None).unwrap();
    assert_eq!(files(&f.path("m")), files(&f.path("whole")));
}
