//! The end of a sweep: its rows written whole as `results.parquet` and `results.csv`, from
//! one process's chunks or from the shards of many.

use crate::columns::parquet;
use crate::dir::{refuse_foreign, tidy, JOURNAL, LOCK, MANIFEST, RESULTS_CSV, RESULTS_PARQUET};
use crate::manifest::Manifest;
use crate::results::{parse_results, read_results, stopped};
use crate::shard::Share;
use crate::table::{csv_rows, Layout};
use crate::{Outcome, SweepError};
use oaca_store::{write_atomic, DirLock};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Writes `results.parquet`, then `results.csv`, from the CSV text of every row of the
/// share; checks first that the rows are the share's runs in order. Returns the count of
/// rows and of stopped runs.
pub fn finish(
    dir: &Path,
    layout: &Layout,
    csv: &[u8],
    share: Share,
) -> Result<(u64, u64), SweepError> {
    let csv_path = dir.join(RESULTS_CSV);
    let rows = parse_results(&csv_path, csv, layout)?;
    let runs_ok = rows.len() as u64 == share.len
        && rows
            .iter()
            .enumerate()
            .all(|(p, row)| row[0].parse() == Ok(share.run(p as u64)));
    if !runs_ok {
        return Err(SweepError::Corrupt {
            path: csv_path,
            reason: "the rows are not the runs of the sweep in order".into(),
        });
    }
    let parquet_path = dir.join(RESULTS_PARQUET);
    write_atomic(&parquet_path, &parquet(layout, &rows)?)
        .map_err(|e| SweepError::io(&parquet_path, e))?;
    write_atomic(&csv_path, csv).map_err(|e| SweepError::io(&csv_path, e))?;
    Ok((rows.len() as u64, stopped(&rows)))
}

/// Merges the directories of a sweep's shards into `out`: every shard once, none missing.
/// The files are byte-identical to those of the sweep run whole.
pub fn merge(out: &Path, dirs: &[PathBuf]) -> Result<Outcome, SweepError> {
    let start = Instant::now();
    let mut shards: BTreeMap<u64, (PathBuf, Manifest)> = BTreeMap::new();
    let mut first: Option<Manifest> = None;
    for dir in dirs {
        let path = dir.join(MANIFEST);
        let m = Manifest::read(&path)?.ok_or_else(|| {
            SweepError::Shard(format!(
                "{} holds no sweep ({MANIFEST} is missing)",
                dir.display()
            ))
        })?;
        let shard = m.shard.ok_or_else(|| {
            SweepError::Shard(format!(
                "{} holds a whole sweep, not a shard",
                dir.display()
            ))
        })?;
        if let Some(f) = &first {
            let same = Manifest {
                shard: f.shard,
                ..m.clone()
            };
            if let Some(reason) = same.differs(f) {
                return Err(SweepError::Shard(format!(
                    "{} is not a shard of the same sweep as {}: {reason}",
                    dir.display(),
                    dirs[0].display()
                )));
            }
            if shard.count != f.shard.expect("a shard").count {
                return Err(SweepError::Shard(format!(
                    "{} is shard {shard}, but {} is shard {}",
                    dir.display(),
                    dirs[0].display(),
                    f.shard.expect("a shard")
                )));
            }
        }
        if let Some((other, _)) = shards.get(&shard.index) {
            return Err(SweepError::Shard(format!(
                "shards overlap: {} and {} are both shard {shard}",
                other.display(),
                dir.display()
            )));
        }
        first.get_or_insert_with(|| m.clone());
        shards.insert(shard.index, (dir.clone(), m));
    }
    let first = first.ok_or_else(|| SweepError::Shard("no shard directories given".into()))?;
    let count = first.shard.expect("a shard").count;
    let missing: Vec<String> = (1..=count)
        .filter(|k| !shards.contains_key(k))
        .map(|k| format!("{k}/{count}"))
        .collect();
    if !missing.is_empty() {
        return Err(SweepError::Shard(format!(
            "shard {} of the sweep {} is missing",
            missing.join(", "),
            first.name
        )));
    }
    let mut parts = Vec::new();
    for (dir, m) in shards.values() {
        if !dir.join(RESULTS_CSV).exists() || dir.join(JOURNAL).exists() {
            return Err(SweepError::Shard(format!(
                "shard {} in {} is not finished: run it again to complete it",
                m.shard.expect("a shard"),
                dir.display()
            )));
        }
        let rows = read_results(dir, &m.layout)?;
        let want = Share::new(m.runs, m.shard).len;
        if rows.len() as u64 != want {
            return Err(SweepError::Shard(format!(
                "shard {} in {} has {} rows, not {want}",
                m.shard.expect("a shard"),
                dir.display(),
                rows.len()
            )));
        }
        parts.push(rows);
    }
    // Run r is row r / count of shard r % count + 1.
    let layout = &first.layout;
    let mut rows = Vec::with_capacity(first.runs as usize);
    let mut header = vec![layout
        .header()
        .iter()
        .map(|s| s.to_string())
        .collect::<Vec<_>>()];
    for r in 0..first.runs {
        let part = &parts[(r % count) as usize];
        let row = part.get((r / count) as usize).ok_or_else(|| {
            SweepError::Shard(format!("shard {}/{count} lacks run {r}", r % count + 1))
        })?;
        rows.push(row.iter().map(str::to_string).collect::<Vec<_>>());
    }
    let canonical = |d: &Path| std::fs::canonicalize(d).ok();
    if let Some(o) = canonical(out) {
        if let Some(dir) = dirs.iter().find(|d| canonical(d).as_ref() == Some(&o)) {
            return Err(SweepError::Shard(format!(
                "{} is a shard: merge into another directory",
                dir.display()
            )));
        }
    }
    let manifest = Manifest {
        shard: None,
        ..first.clone()
    };
    let _lock = DirLock::take(out, LOCK)?;
    if out.join(JOURNAL).exists() {
        return Err(SweepError::Changed {
            dir: out.to_path_buf(),
            reason: "a sweep is under way here".into(),
        });
    }
    match Manifest::read(&out.join(MANIFEST))? {
        Some(found) if found != manifest => {
            return Err(SweepError::Shard(format!(
                "{} holds other results; merge into a new directory or remove them",
                out.display()
            )));
        }
        Some(_) => {}
        None => refuse_foreign(out)?,
    }
    tidy(out, true);
    manifest.write(&out.join(MANIFEST))?;
    header.append(&mut rows);
    let csv = csv_rows(&header);
    let (n, stopped) = finish(out, layout, &csv, Share::new(first.runs, None))?;
    Ok(Outcome {
        dir: out.to_path_buf(),
        runs: n,
        computed: 0,
        stopped,
        seconds: start.elapsed().as_secs_f64(),
    })
}
