//! Files written by experiments: every file is written whole to a temporary name in its
//! directory and then renamed, so a reader never sees half a file.

use oaca_sim::Record;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically, creating the parent directory.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    match result.and_then(|()| std::fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Column names of a run CSV: `t, q1.., dq1.., q1_ref.., x, y[, z], x_ref.., tau1..,
/// tau_cmd1.., law1..`: `tau` is the torque applied, `tau_cmd` the controller's command
/// before the plant clipped it to the torque limits.
pub fn run_csv_header(record: &Record) -> Vec<String> {
    let task = ["x", "y", "z"];
    let n = record.dof;
    let mut h = vec!["t".to_string()];
    h.extend((1..=n).map(|i| format!("q{i}")));
    h.extend((1..=n).map(|i| format!("dq{i}")));
    h.extend((1..=n).map(|i| format!("q{i}_ref")));
    h.extend(task[..record.task_dim].iter().map(|s| s.to_string()));
    h.extend(task[..record.task_dim].iter().map(|s| format!("{s}_ref")));
    h.extend((1..=n).map(|i| format!("tau{i}")));
    h.extend((1..=n).map(|i| format!("tau_cmd{i}")));
    h.extend((1..=record.axes()).map(|i| format!("law{i}")));
    h
}

/// The run as CSV text. The `law` columns name the law each axis held (`Law::name`).
pub fn run_csv(record: &Record) -> Vec<u8> {
    let mut out =
        Vec::with_capacity(record.len() * 24 * (5 * record.dof + 2 * record.task_dim + 3));
    out.extend_from_slice(run_csv_header(record).join(",").as_bytes());
    out.push(b'\n');
    let mut buf = ryu::Buffer::new();
    let (n, m, a) = (record.dof, record.task_dim, record.axes());
    for k in 0..record.len() {
        let mut first = true;
        let mut put = |out: &mut Vec<u8>, v: f64| {
            if !first {
                out.push(b',');
            }
            first = false;
            if v.is_finite() {
                out.extend_from_slice(buf.format_finite(v).as_bytes());
            } else {
                out.extend_from_slice(b"NaN");
            }
        };
        put(&mut out, record.t[k]);
        for (values, w) in [
            (&record.q, n),
            (&record.dq, n),
            (&record.q_ref, n),
            (&record.x, m),
            (&record.x_ref, m),
            (&record.tau, n),
            (&record.tau_cmd, n),
        ] {
            for &v in &values[k * w..(k + 1) * w] {
                put(&mut out, v);
            }
        }
        for law in &record.laws[k * a..(k + 1) * a] {
            out.push(b',');
            out.extend_from_slice(law.name().as_bytes());
        }
        out.push(b'\n');
    }
    out
}
