//! The store's tests: what a kill, a second writer or a stranger's file meets.

use crate::atomic::temp_pid;
use crate::*;
use std::path::Path;

/// A pid no process can have: Linux's pids are below `pid_max`.
fn dead_pid() -> u32 {
    std::fs::read_to_string("/proc/sys/kernel/pid_max")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(4_194_304)
}

/// Writes `path` as a temporary file some time ago.
fn leave(path: &Path, seconds_ago: u64) {
    std::fs::write(path, b"half").unwrap();
    let then = std::time::SystemTime::now() - std::time::Duration::from_secs(seconds_ago);
    std::fs::File::options()
        .write(true)
        .open(path)
        .unwrap()
        .set_modified(then)
        .unwrap();
}

#[test]
fn writes_whole_files_and_removes_only_dead_runs_temps() {
    let dir = tempfile::tempdir().unwrap();
    let d = |name: String| dir.path().join(name);
    let dead = dead_pid();
    let stale = d(format!(".oaca-{dead}-abc123.tmp"));
    // The name of oaca 0.1.0's writer is no longer ours.
    let legacy = d(format!(".run.csv.{dead}.tmp"));
    let live = d(format!(".oaca-{}-def456.tmp", std::process::id()));
    // A writer in another PID namespace: its pid is not running here, but it holds the lock.
    let locked = d(format!(".oaca-{dead}-ghi789.tmp"));
    // Just created: its writer may not have locked it yet.
    let young = d(format!(".oaca-{dead}-jkl012.tmp"));
    let other = d(".oaca-notes.tmp".into());
    for p in [&stale, &legacy, &live, &locked, &other] {
        leave(p, 10);
    }
    leave(&young, 0);
    let holder = std::fs::File::open(&locked).unwrap();
    holder.lock().unwrap();
    #[cfg(unix)]
    let link = {
        let link = d(format!(".oaca-{dead}-mno345.tmp"));
        std::os::unix::fs::symlink(&other, &link).unwrap();
        link
    };
    let path = dir.path().join("sub").join("table.csv");
    let bytes: Vec<u8> = (0..100_000u32).flat_map(|i| i.to_le_bytes()).collect();
    write_atomic(&path, &bytes).unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
    // The stale files of `sub/` only are looked at when writing there.
    assert!(stale.exists());
    write_atomic(&dir.path().join("a.csv"), b"a\n").unwrap();
    if cfg!(target_os = "linux") {
        assert!(!stale.exists(), "a dead run's temporary file is removed");
    }
    assert!(legacy.exists(), "a name not of ours is kept");
    assert!(live.exists(), "a running process's temporary file is kept");
    assert!(locked.exists(), "a locked one is kept, whatever its pid");
    assert!(young.exists(), "a young one is kept");
    assert!(other.exists(), "a name not of ours is kept");
    #[cfg(unix)]
    assert!(
        link.symlink_metadata().is_ok(),
        "a link is not followed or removed"
    );
    drop(holder);
    // Overwrites, and leaves no temporary file of its own.
    write_atomic(&path, b"short").unwrap();
    assert_eq!(std::fs::read(&path).unwrap(), b"short");
    let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["table.csv"]);
    assert_eq!(temp_pid(".oaca-42-x1Y2z3.tmp"), Some(42));
    for other in [
        ".table.csv.42.tmp",
        ".42.tmp",
        "table.csv.42.tmp",
        ".table.csv.tmp",
        ".oaca-x-1.tmp",
        ".oaca-+30001-abcdef.tmp",
        ".oaca-030001-abcdef.tmp",
        ".oaca-30001-my-notes-for-tomorrow.tmp",
        ".oaca-30001-.tmp",
        ".oaca-30001-abc def.tmp",
        ".run.csv.+42.tmp",
    ] {
        assert_eq!(temp_pid(other), None, "{other}");
    }
}

#[test]
fn a_second_writer_is_refused_until_the_first_lets_go() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let first = DirLock::take(&out, ".lock").unwrap();
    assert!(out.join(".lock").exists());
    let e = DirLock::take(&out, ".lock").unwrap_err();
    assert!(matches!(&e, StoreError::Busy { dir } if *dir == out), "{e}");
    drop(first);
    assert!(
        !out.join(".lock").exists(),
        "dropping the lock removes its file"
    );
    // A lock file left by a killed writer is no one's.
    let held = std::fs::File::create(out.join(".lock")).unwrap();
    drop(held);
    let again = DirLock::take(&out, ".lock").unwrap();
    drop(again);
    // A file where the directory should be.
    let file = dir.path().join("file");
    std::fs::write(&file, "").unwrap();
    let e = DirLock::take(&file, ".lock").unwrap_err().to_string();
    assert!(e.ends_with("file: not a directory"), "{e}");
}

#[test]
fn a_journal_drops_its_half_written_last_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("journal");
    let (mut j, lines) = Journal::open(&path).unwrap();
    assert!(lines.is_empty());
    j.append("one").unwrap();
    j.append("two").unwrap();
    drop(j);
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .unwrap();
    std::io::Write::write_all(&mut file, b"thr").unwrap();
    let (mut j, lines) = Journal::open(&path).unwrap();
    assert_eq!(lines, ["one", "two"]);
    j.append("three").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "one\ntwo\nthree\n");
}

#[test]
fn a_manifest_reads_back_and_a_missing_one_is_none() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    assert_eq!(read_json::<Vec<u64>>(&path).unwrap(), None);
    write_json(&path, &vec![1_u64, 2]).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "[\n  1,\n  2\n]\n");
    assert_eq!(read_json::<Vec<u64>>(&path).unwrap(), Some(vec![1, 2]));
    std::fs::write(&path, "[1,").unwrap();
    let e = read_json::<Vec<u64>>(&path).unwrap_err();
    assert!(matches!(e, StoreError::NotJson { .. }), "{e}");
}

#[test]
fn clean_up_removes_our_files_only_and_follows_no_link() {
    fn ours(name: &str) -> bool {
        name.ends_with(".csv")
    }
    let dir = tempfile::tempdir().unwrap();
    let sub = dir.path().join("sub");
    std::fs::create_dir_all(&sub).unwrap();
    for name in [
        "0.csv",
        "1.csv",
        &format!(".oaca-{}-abc123.tmp", dead_pid()),
    ] {
        std::fs::write(sub.join(name), "x").unwrap();
    }
    remove_ours(&sub, ours).unwrap();
    assert!(!sub.exists(), "emptied, so removed");
    std::fs::create_dir_all(&sub).unwrap();
    std::fs::write(sub.join("0.csv"), "x").unwrap();
    std::fs::write(sub.join("notes.txt"), "mine").unwrap();
    remove_ours(&sub, ours).unwrap();
    assert!(sub.join("notes.txt").exists() && !sub.join("0.csv").exists());
    // A link to a directory elsewhere is not a directory of ours.
    let elsewhere = dir.path().join("elsewhere");
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::write(elsewhere.join("0.csv"), "mine").unwrap();
    #[cfg(unix)]
    {
        let link = dir.path().join("link");
        std::os::unix::fs::symlink(&elsewhere, &link).unwrap();
        assert!(!is_real_dir(&link) && files_named(&link, ours).is_empty());
        remove_ours(&link, ours).unwrap();
        assert!(elsewhere.join("0.csv").exists());
    }
    remove_file(&dir.path().join("absent")).unwrap();
}
