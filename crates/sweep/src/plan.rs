//! The sweep file and its expansion into runs.
//!
//! A sweep is a base run config and a list of keys to vary: a grid (`[[axis]]`, the
//! Cartesian product in file order, the last axis fastest) and, innermost, `samples`
//! random draws per grid point (`[random]`). Run `r` is the `r`-th point of that order;
//! its random values come from a generator seeded by the sweep's seed and `r` alone, so a
//! run is the same whichever thread, shard or resumed process computes it.

use crate::figure::FigureSpec;
use crate::SweepError;
use oaca_lab::config::{check_file_name, parse_toml, ConfigError, Experiment};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The most runs one sweep may have: the results are assembled in memory (about a
/// kilobyte a run, twice), so a million runs fit this project's 24 GB machines with room.
pub const MAX_RUNS: u64 = 1_000_000;

/// The most values one `linspace` may make.
pub const MAX_POINTS: u64 = 1_000_000;

/// The most elements a random list may have.
pub const MAX_LENGTH: usize = 10_000;

/// A sweep file, as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Names the sweep and its default output directory, `results/<name>`.
    pub name: String,
    /// The run config every run starts from, relative to the sweep file (a sweep without
    /// parts).
    pub base: Option<PathBuf>,
    /// Whether each run also writes its `run.csv`, as `runs/run-<r>.csv`.
    #[serde(default)]
    pub keep_runs: bool,
    /// The grid's axes, in file order; with parts, shared by every part, outside its own.
    #[serde(default, rename = "axis")]
    pub axes: Vec<GridAxis>,
    pub random: Option<RandomConfig>,
    /// Set-ups swept one after the other, each from its own base (a robot and the
    /// reference that fits it, say): their runs follow each other in file order.
    #[serde(default, rename = "part")]
    pub parts: Vec<PartFile>,
    /// The figures of `oaca sweep report`; without them it chooses from the axes.
    #[serde(default, rename = "figure")]
    pub figures: Vec<FigureSpec>,
}

/// `[[part]]`: one set-up of a sweep.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PartFile {
    /// The part's name, its runs' value in the `part` column.
    pub name: String,
    /// The part's base config, relative to the sweep file.
    pub base: PathBuf,
    /// The part's own axes, inside the sweep's shared ones.
    #[serde(default, rename = "axis")]
    pub axes: Vec<GridAxis>,
    pub random: Option<RandomConfig>,
}

/// One grid axis: a config key and its values, or several keys that move together.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GridAxis {
    /// A dotted config key, such as `controller.alpha`.
    pub key: Option<String>,
    /// Instead of `key`: keys set together, each value a list of one value per key (a
    /// robot and the reference that fits it, say).
    pub keys: Option<Vec<String>>,
    /// The values, of any type the key takes.
    pub values: Option<Vec<toml::Value>>,
    /// `[a, b, n]`: `n` evenly spaced numbers from `a` to `b`, both included.
    pub linspace: Option<(f64, f64, u64)>,
}

/// `[random]`: `samples` draws per grid point.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomConfig {
    pub samples: u64,
    pub seed: u64,
    /// Every grid point draws the same samples (common random numbers), so runs that
    /// differ in a grid key alone compare in pairs. Otherwise each run draws its own.
    #[serde(default)]
    pub common: bool,
    #[serde(default, rename = "axis")]
    pub axes: Vec<RandomAxis>,
}

/// One randomly drawn key.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RandomAxis {
    pub key: String,
    /// Uniform on `[a, b)`: `[a, b]` for every element, or one `[a, b]` per element.
    pub uniform: Uniform,
    /// The number of elements drawn for a vector key. Default: the number of bounds given
    /// per element, else the length of the base config's list at the key, else one
    /// number (not a list).
    pub length: Option<usize>,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Uniform {
    All([f64; 2]),
    PerElement(Vec<[f64; 2]>),
}

impl<'de> Deserialize<'de> for Uniform {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = toml::Value::deserialize(d)?;
        let bounds = |v: &toml::Value| -> Option<[f64; 2]> {
            let a = v.as_array()?;
            let num = |x: &toml::Value| x.as_float().or(x.as_integer().map(|i| i as f64));
            match a.as_slice() {
                [lo, hi] => Some([num(lo)?, num(hi)?]),
                _ => None,
            }
        };
        if let Some(b) = bounds(&v) {
            return Ok(Self::All(b));
        }
        let per: Option<Vec<_>> = v.as_array().and_then(|a| a.iter().map(bounds).collect());
        match per {
            Some(p) if !p.is_empty() => Ok(Self::PerElement(p)),
            _ => Err(D::Error::custom(
                "expected [a, b], or one [a, b] per element",
            )),
        }
    }
}

/// What a swept key holds in every run, which decides its result columns.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum KeyShape {
    /// Integers (one column).
    Int,
    /// Numbers (one column).
    Float,
    Bool,
    Text,
    /// Lists of numbers, up to this length (columns `key_1 … key_n`).
    Floats(usize),
    /// Anything else: one text column of each value in TOML.
    Toml,
}

/// A sweep ready to expand: the file, its parts and the texts' hashes.
#[derive(Clone, Debug)]
pub struct Plan {
    pub file: SweepFile,
    /// The sweep file's path, as given.
    pub path: PathBuf,
    /// SHA-256 of the sweep file's bytes, and of its base configs' (one base, or the hash
    /// of the parts' hashes in order).
    pub sweep_hash: String,
    pub base_hash: String,
    /// The sweep file's text.
    pub text: String,
    /// The result columns' keys: `part` (with parts), then the swept config keys in order
    /// of first appearance.
    keys: Vec<String>,
    parts: Vec<Part>,
    sweep_dir: PathBuf,
    runs: u64,
}

/// One base and what is swept over it.
#[derive(Clone, Debug)]
struct Part {
    /// The `part` column's value, with parts.
    name: Option<String>,
    /// Where each of its swept keys is in [`Plan::keys`]: the grid's, then the random ones.
    columns: Vec<usize>,
    /// Per axis, its points: one value per key of the axis.
    grid: Vec<Vec<Vec<toml::Value>>>,
    /// Per random axis: bounds per element, and whether the value is a list.
    random: Vec<(Vec<[f64; 2]>, bool)>,
    samples: u64,
    seed: u64,
    common: bool,
    base: toml::Table,
    base_dir: PathBuf,
    /// Its first run and its number of runs.
    first: u64,
    runs: u64,
}

/// SHA-256 of `bytes`, in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

impl Plan {
    /// Reads a sweep file and its base configs, and checks the sweep's own values.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = read(path)?;
        let file: SweepFile = parse_toml(&text).map_err(|e| SweepError::config(path, e))?;
        // Absolute, so that a path value joined to it is not resolved again against the base.
        let sweep_dir = parent(&std::path::absolute(path).map_err(|e| SweepError::io(path, e))?);
        let specs = part_specs(&file).map_err(|e| SweepError::config(path, e))?;
        let mut bases = Vec::new();
        for (k, spec) in specs.iter().enumerate() {
            let base_path = sweep_dir.join(spec.base);
            let base_text = std::fs::read_to_string(&base_path).map_err(|e| {
                let field = match spec.name {
                    Some(_) => format!("part[{k}].base"),
                    None => "base".to_string(),
                };
                let message = format!("cannot read {}: {e}", base_path.display());
                SweepError::config(path, ConfigError::new(field, message))
            })?;
            let fail = |error| SweepError::Base {
                path: base_path.clone(),
                error,
            };
            let table = base_text
                .parse::<toml::Table>()
                .map_err(|e| fail(ConfigError::new("config", e.message())))?;
            // The base must be a run config by itself, whatever the sweep sets.
            Experiment::from_toml(&base_text, &parent(&base_path)).map_err(fail)?;
            bases.push(Base {
                table,
                dir: parent(&base_path),
                hash: sha256_hex(base_text.as_bytes()),
            });
        }
        let mut plan =
            Self::new(file, text, bases, sweep_dir).map_err(|e| SweepError::config(path, e))?;
        plan.path = path.to_path_buf();
        Ok(plan)
    }

    fn new(
        file: SweepFile,
        text: String,
        bases: Vec<Base>,
        sweep_dir: PathBuf,
    ) -> Result<Self, ConfigError> {
        check_file_name("name", &file.name)?;
        let specs = part_specs(&file)?;
        let with_parts = !file.parts.is_empty();
        let mut keys: Vec<String> = Vec::new();
        if with_parts {
            keys.push(PART.to_string());
        }
        let mut parts = Vec::new();
        let mut total = 0_u64;
        for (spec, base) in specs.iter().zip(bases.iter()) {
            let part = Part::new(spec, base, &mut keys, total)?;
            total = total
                .checked_add(part.runs)
                .filter(|&r| r <= MAX_RUNS)
                .ok_or_else(|| {
                    ConfigError::new("part", format!("the sweep has more than {MAX_RUNS} runs"))
                })?;
            parts.push(part);
        }
        let base_hash = match bases.as_slice() {
            [one] => one.hash.clone(),
            all => sha256_hex(
                all.iter()
                    .map(|b| b.hash.as_str())
                    .collect::<Vec<_>>()
                    .join("\n")
                    .as_bytes(),
            ),
        };
        let plan = Self {
            file,
            path: PathBuf::new(),
            sweep_hash: sha256_hex(text.as_bytes()),
            base_hash,
            text,
            keys,
            parts,
            sweep_dir,
            runs: total,
        };
        let shapes = plan.shapes();
        for (i, figure) in plan.file.figures.iter().enumerate() {
            figure.check(&format!("figure[{i}]"), &plan.keys, &shapes)?;
        }
        Ok(plan)
    }

    /// The number of runs.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The result columns' keys: `part` with parts, then the swept keys in order of
    /// first appearance, each part's grid keys in file order, then its random ones.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// The part run `run` belongs to, and its place in that part.
    fn part(&self, run: u64) -> (&Part, u64) {
        assert!(run < self.runs, "run {run} of {}", self.runs);
        let k = self.parts.partition_point(|p| p.first <= run) - 1;
        (&self.parts[k], run - self.parts[k].first)
    }

    /// The value of every key in run `run`, in the order of [`keys`](Self::keys); none
    /// for a key that run's part does not sweep.
    pub fn values(&self, run: u64) -> Vec<Option<toml::Value>> {
        let (part, local) = self.part(run);
        let mut all = vec![None; self.keys.len()];
        for (&at, v) in part.columns.iter().zip(part.values(local)) {
            all[at] = Some(v);
        }
        all
    }

    /// The shape of each key's values over all runs.
    pub fn shapes(&self) -> Vec<KeyShape> {
        let mut all: Vec<Option<KeyShape>> = vec![None; self.keys.len()];
        for part in &self.parts {
            for (&at, s) in part.columns.iter().zip(part.shapes()) {
                all[at] = Some(match all[at].take() {
                    None => s,
                    Some(t) => merge_shapes(t, s),
                });
            }
        }
        all.into_iter()
            .map(|s| s.expect("every key is some part's"))
            .collect()
    }

    /// The keys that one grid axis sets together (`keys = [...]`), axis by axis.
    pub fn together(&self) -> Vec<Vec<String>> {
        let mut groups: Vec<Vec<String>> = Vec::new();
        for part in &self.parts {
            let mut at = usize::from(part.name.is_some());
            for points in &part.grid {
                let n = points[0].len();
                let group: Vec<String> = part.columns[at..at + n]
                    .iter()
                    .map(|&c| self.keys[c].clone())
                    .collect();
                at += n;
                if n > 1 && !groups.contains(&group) {
                    groups.push(group);
                }
            }
        }
        groups
    }

    /// Run `run`'s experiment: its base config with the swept keys set. Paths among the
    /// values are relative to the sweep file, the base's to the base.
    pub fn experiment(&self, run: u64) -> Result<Experiment, SweepError> {
        let (table, base_dir) = self.table(run)?;
        Experiment::from_table(table, base_dir).map_err(|e| self.run_error(run, e))
    }

    /// Run `run`'s config as TOML, its paths absolute: `oaca run` runs it from anywhere.
    pub fn config(&self, run: u64) -> Result<String, SweepError> {
        let (mut table, base_dir) = self.table(run)?;
        for key in Experiment::PATH_KEYS {
            if let Some(toml::Value::String(s)) = lookup(&table, key) {
                let path = base_dir.join(s).display().to_string();
                set(&mut table, key, toml::Value::String(path))
                    .map_err(|e| self.run_error(run, e))?;
            }
        }
        let text = toml::to_string(&table)
            .map_err(|e| self.run_error(run, ConfigError::new("config", e.to_string())))?;
        Ok(format!(
            "# Run {run} of the sweep {}.\n{text}",
            self.file.name
        ))
    }

    /// Run `run`'s config table, and the directory its base's paths are relative to.
    fn table(&self, run: u64) -> Result<(toml::Table, &Path), SweepError> {
        let (part, local) = self.part(run);
        let mut table = part.base.clone();
        let fail = |error: ConfigError| self.run_error(run, error);
        for (&at, mut value) in part.columns.iter().zip(part.values(local)) {
            let key = &self.keys[at];
            if part.name.is_some() && at == 0 {
                continue;
            }
            // A path among the values, set directly or inside a table, is the sweep file's.
            for path_key in Experiment::PATH_KEYS {
                let rest = match path_key.strip_prefix(key.as_str()) {
                    Some("") => None,
                    Some(rest) => match rest.strip_prefix('.') {
                        Some(rest) => Some(rest),
                        None => continue,
                    },
                    None => continue,
                };
                let slot = match rest {
                    None => Some(&mut value),
                    Some(rest) => value.as_table_mut().and_then(|t| lookup_mut(t, rest)),
                };
                if let Some(toml::Value::String(s)) = slot {
                    *s = self.sweep_dir.join(&*s).display().to_string();
                }
            }
            set(&mut table, key, value).map_err(fail)?;
        }
        Ok((table, &part.base_dir))
    }
}

impl Plan {
    /// Run `run`'s config is not valid: the error names the run and its swept values.
    pub fn run_error(&self, run: u64, error: ConfigError) -> SweepError {
        SweepError::Run {
            run,
            values: describe(&self.keys, &self.values(run)),
            error,
            others: 0,
        }
    }
}

/// A base config as read: its table, its directory and the hash of its text.
#[derive(Clone, Debug)]
struct Base {
    table: toml::Table,
    dir: PathBuf,
    hash: String,
}

/// The `part` column's key.
pub const PART: &str = "part";

/// A part as written: its name, base, axes and random draws, each with the field it
/// came from.
struct PartSpec<'a> {
    name: Option<&'a str>,
    base: &'a Path,
    axes: Vec<(String, &'a GridAxis)>,
    random: Option<(String, &'a RandomConfig)>,
}

/// The parts of a sweep: its `[[part]]`s, the shared axes outside each part's own, or
/// the sweep itself as one part.
fn part_specs(file: &SweepFile) -> Result<Vec<PartSpec<'_>>, ConfigError> {
    let shared = file
        .axes
        .iter()
        .enumerate()
        .map(|(i, a)| (format!("axis[{i}]"), a));
    if file.parts.is_empty() {
        let base = file.base.as_deref().ok_or_else(|| {
            ConfigError::new("base", "give the base config, or [[part]]s with theirs")
        })?;
        return Ok(vec![PartSpec {
            name: None,
            base,
            axes: shared.collect(),
            random: file.random.as_ref().map(|r| ("random".to_string(), r)),
        }]);
    }
    if file.base.is_some() {
        return Err(ConfigError::new(
            "base",
            "a sweep with [[part]]s gives each part its base",
        ));
    }
    if file.random.is_some() {
        return Err(ConfigError::new(
            "random",
            "a sweep with [[part]]s draws per part: [part.random]",
        ));
    }
    let mut specs: Vec<PartSpec> = Vec::new();
    for (k, p) in file.parts.iter().enumerate() {
        let at = format!("part[{k}]");
        check_file_name(&format!("{at}.name"), &p.name)?;
        if specs.iter().any(|s| s.name == Some(p.name.as_str())) {
            return Err(ConfigError::new(
                format!("{at}.name"),
                format!("`{}` names two parts", p.name),
            ));
        }
        let own = p
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| (format!("{at}.axis[{i}]"), a));
        specs.push(PartSpec {
            name: Some(&p.name),
            base: &p.base,
            axes: shared.clone().chain(own).collect(),
            random: p.random.as_ref().map(|r| (format!("{at}.random"), r)),
        });
    }
    Ok(specs)
}

impl Part {
    /// A part's grid and draws; its keys join `keys` where they are not there yet.
    fn new(
        spec: &PartSpec,
        base: &Base,
        keys: &mut Vec<String>,
        first: u64,
    ) -> Result<Self, ConfigError> {
        let mut columns: Vec<usize> = Vec::new();
        if spec.name.is_some() {
            columns.push(0);
        }
        let mut key = |field: String, key: &str| -> Result<(), ConfigError> {
            let plain = |s: &str| {
                !s.is_empty()
                    && s.chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            };
            if !key.split('.').all(plain) {
                return Err(ConfigError::new(
                    field,
                    format!("`{key}` is not a dotted config key such as controller.alpha"),
                ));
            }
            if key == PART {
                return Err(ConfigError::new(field, "`part` names the parts' column"));
            }
            let at = match keys.iter().position(|k| k == key) {
                Some(at) => at,
                None => {
                    keys.push(key.to_string());
                    keys.len() - 1
                }
            };
            if columns.contains(&at) {
                return Err(ConfigError::new(field, format!("`{key}` is swept twice")));
            }
            columns.push(at);
            Ok(())
        };
        // The run count so far, checked before any list of values is made.
        let mut runs = 1_u64;
        let mut count = |field: &str, n: u64| -> Result<(), ConfigError> {
            runs = runs
                .checked_mul(n)
                .filter(|&r| r <= MAX_RUNS)
                .ok_or_else(|| {
                    ConfigError::new(field, format!("the sweep has more than {MAX_RUNS} runs"))
                })?;
            Ok(())
        };
        let mut grid = Vec::new();
        for (prefix, axis) in &spec.axes {
            let at = |what: &str| format!("{prefix}.{what}");
            let names = match (&axis.key, &axis.keys) {
                (Some(k), None) => vec![k.clone()],
                (None, Some(ks)) if !ks.is_empty() && axis.linspace.is_none() => ks.clone(),
                (None, Some(_)) if axis.linspace.is_some() => {
                    return Err(ConfigError::new(at("linspace"), "takes one key, not keys"))
                }
                _ => {
                    return Err(ConfigError::new(
                        prefix.clone(),
                        "give either key or a non-empty list of keys",
                    ))
                }
            };
            for name in &names {
                key(at(if axis.keys.is_some() { "keys" } else { "key" }), name)?;
            }
            let values = match (&axis.values, axis.linspace) {
                (Some(v), None) if v.is_empty() => {
                    return Err(ConfigError::new(at("values"), "needs at least one value"))
                }
                (Some(v), None) => {
                    count("axis", v.len() as u64)?;
                    v.clone()
                }
                (None, Some((a, b, n))) => {
                    if !(a.is_finite() && b.is_finite()) || n == 0 {
                        return Err(ConfigError::new(
                            at("linspace"),
                            format!("needs finite a, b and n ≥ 1, got [{a}, {b}, {n}]"),
                        ));
                    }
                    if n > MAX_POINTS {
                        return Err(ConfigError::new(
                            at("linspace"),
                            format!("n = {n} is more than {MAX_POINTS} values"),
                        ));
                    }
                    count("axis", n)?;
                    linspace(a, b, n).map(toml::Value::Float).collect()
                }
                _ => {
                    return Err(ConfigError::new(
                        prefix.clone(),
                        "give either values or linspace",
                    ))
                }
            };
            // One list of values per point, one value per key.
            let points = match axis.keys {
                None => values.into_iter().map(|v| vec![v]).collect(),
                Some(_) => values
                    .into_iter()
                    .enumerate()
                    .map(|(j, v)| match v {
                        toml::Value::Array(a) if a.len() == names.len() => Ok(a),
                        _ => Err(ConfigError::new(
                            format!("{prefix}.values[{j}]"),
                            format!("needs a list of {} values, one per key", names.len()),
                        )),
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            };
            grid.push(points);
        }
        let (mut random, mut samples, mut seed, mut common) = (Vec::new(), 1, 0, false);
        if let Some((prefix, r)) = &spec.random {
            let at = |what: &str| format!("{prefix}.{what}");
            if r.samples == 0 {
                return Err(ConfigError::new(at("samples"), "must be at least 1"));
            }
            if r.axes.is_empty() {
                return Err(ConfigError::new(
                    at("axis"),
                    "needs at least one [[random.axis]]",
                ));
            }
            (samples, seed, common) = (r.samples, r.seed, r.common);
            count(&at("samples"), samples)?;
            for (i, axis) in r.axes.iter().enumerate() {
                let at = |what: &str| format!("{prefix}.axis[{i}].{what}");
                key(at("key"), &axis.key)?;
                let base_len = lookup(&base.table, &axis.key)
                    .and_then(toml::Value::as_array)
                    .map(Vec::len);
                let (bounds, list) = match (&axis.uniform, axis.length) {
                    (_, Some(n)) if n == 0 || n > MAX_LENGTH => {
                        return Err(ConfigError::new(
                            at("length"),
                            format!("must be between 1 and {MAX_LENGTH}, got {n}"),
                        ))
                    }
                    (Uniform::PerElement(p), Some(n)) if p.len() != n => {
                        return Err(ConfigError::new(
                            at("uniform"),
                            format!("gives {} bounds for length = {n}", p.len()),
                        ))
                    }
                    (Uniform::PerElement(p), _) => (p.clone(), true),
                    (Uniform::All(b), Some(n)) => (vec![*b; n], true),
                    (Uniform::All(b), None) => match base_len {
                        Some(n) if n > 0 => (vec![*b; n], true),
                        _ => (vec![*b], false),
                    },
                };
                if let Some(&[a, b]) = bounds
                    .iter()
                    .find(|[a, b]| !(a.is_finite() && b.is_finite() && a <= b))
                {
                    return Err(ConfigError::new(
                        at("uniform"),
                        format!("needs finite bounds a ≤ b, got [{a}, {b}]"),
                    ));
                }
                random.push((bounds, list));
            }
        }
        Ok(Self {
            name: spec.name.map(str::to_string),
            columns,
            grid,
            random,
            samples,
            seed,
            common,
            base: base.table.clone(),
            base_dir: base.dir.clone(),
            first,
            runs,
        })
    }

    /// The values of the part's keys in its run `local`, in the order of `columns`.
    fn values(&self, local: u64) -> Vec<toml::Value> {
        let mut rest = local / self.samples;
        let mut picks: Vec<&[toml::Value]> = self
            .grid
            .iter()
            .rev()
            .map(|points| {
                let n = points.len() as u64;
                let p = &points[(rest % n) as usize];
                rest /= n;
                p.as_slice()
            })
            .collect();
        picks.reverse();
        let mut point: Vec<toml::Value> = self
            .name
            .iter()
            .map(|n| toml::Value::String(n.clone()))
            .collect();
        point.extend(picks.concat());
        if !self.random.is_empty() {
            // Common draws depend on the sample alone; others on the run.
            let draw = match self.common {
                true => local % self.samples,
                false => self.first + local,
            };
            let mut rng = run_rng(self.seed, draw);
            for (bounds, list) in &self.random {
                let mut draws = bounds.iter().map(|&[a, b]| {
                    // 53 random bits: uniform on [0, 1).
                    let u = (rng.next_u64() >> 11) as f64 * (1.0 / (1_u64 << 53) as f64);
                    toml::Value::Float(a + (b - a) * u)
                });
                point.push(match list {
                    true => toml::Value::Array(draws.collect()),
                    false => draws.next().expect("one bound"),
                });
            }
        }
        point
    }

    /// The shape of each of the part's keys over its runs, in the order of `columns`.
    fn shapes(&self) -> Vec<KeyShape> {
        let name = self.name.iter().map(|_| KeyShape::Text);
        let grid = self.grid.iter().flat_map(|points| {
            (0..points[0].len())
                .map(|k| shape(&points.iter().map(|p| p[k].clone()).collect::<Vec<_>>()))
        });
        let random = self.random.iter().map(|(bounds, list)| match list {
            true => KeyShape::Floats(bounds.len()),
            false => KeyShape::Float,
        });
        name.chain(grid).chain(random).collect()
    }
}

/// `n` evenly spaced numbers from `a` to `b`, both exact.
fn linspace(a: f64, b: f64, n: u64) -> impl Iterator<Item = f64> {
    (0..n).map(move |i| match i {
        0 => a,
        i if i == n - 1 => b,
        i => a + (b - a) * (i as f64 / (n - 1) as f64),
    })
}

/// A generator for run `run` alone: seeded by a hash of the sweep's seed and the run.
fn run_rng(seed: u64, run: u64) -> Xoshiro256PlusPlus {
    let mut h = Sha256::new();
    h.update(b"oaca sweep run");
    h.update(seed.to_le_bytes());
    h.update(run.to_le_bytes());
    Xoshiro256PlusPlus::from_seed(h.finalize().into())
}

fn shape(values: &[toml::Value]) -> KeyShape {
    use toml::Value as V;
    let floats = |v: &V| {
        v.as_array()
            .filter(|a| a.iter().all(|x| x.is_float() || x.is_integer()))
            .map(Vec::len)
    };
    if values.iter().all(V::is_integer) {
        KeyShape::Int
    } else if values.iter().all(|v| v.is_float() || v.is_integer()) {
        KeyShape::Float
    } else if values.iter().all(V::is_bool) {
        KeyShape::Bool
    } else if values.iter().all(V::is_str) {
        KeyShape::Text
    } else if let Some(lens) = values.iter().map(floats).collect::<Option<Vec<_>>>() {
        KeyShape::Floats(lens.into_iter().max().unwrap_or(0))
    } else {
        KeyShape::Toml
    }
}

/// One shape for a key two parts sweep: the wider of two numbers or lists, else one
/// text column of TOML.
fn merge_shapes(a: KeyShape, b: KeyShape) -> KeyShape {
    use KeyShape as S;
    match (a, b) {
        (a, b) if a == b => a,
        (S::Int | S::Float, S::Int | S::Float) => S::Float,
        (S::Floats(m), S::Floats(n)) => S::Floats(m.max(n)),
        _ => S::Toml,
    }
}

/// `key = value, ...` of the keys a run sets, for messages.
fn describe(keys: &[String], values: &[Option<toml::Value>]) -> String {
    keys.iter()
        .zip(values)
        .filter_map(|(k, v)| Some(format!("{k} = {}", v.as_ref()?)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The value at a dotted key, if the table has one.
fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get(parts.next()?)?;
    for part in parts {
        value = value.as_table()?.get(part)?;
    }
    Some(value)
}

/// The value at a dotted key, to change it.
fn lookup_mut<'a>(table: &'a mut toml::Table, key: &str) -> Option<&'a mut toml::Value> {
    let mut parts = key.split('.');
    let mut value = table.get_mut(parts.next()?)?;
    for part in parts {
        value = value.as_table_mut()?.get_mut(part)?;
    }
    Some(value)
}

/// Sets a dotted key, creating the tables on the way.
fn set(table: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), ConfigError> {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().expect("a key has a part");
    let mut t = table;
    for (i, part) in parts.iter().enumerate() {
        let entry = t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            ConfigError::new(
                parts[..=i].join("."),
                format!("is not a table in the base config, so `{key}` cannot be set"),
            )
        })?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

fn read(path: &Path) -> Result<String, SweepError> {
    std::fs::read_to_string(path).map_err(|e| SweepError::io(path, e))
}

fn parent(path: &Path) -> PathBuf {
    path.parent().unwrap_or(Path::new("")).to_path_buf()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(sweep: &str, base: &str) -> Result<Plan, ConfigError> {
        let file: SweepFile = parse_toml(sweep)?;
        let base = Base {
            table: base.parse().unwrap(),
            dir: PathBuf::new(),
            hash: String::new(),
        };
        let bases = vec![base; file.parts.len().max(1)];
        Plan::new(file, sweep.to_string(), bases, PathBuf::new())
    }

    /// Run `r`'s values, every key set.
    fn vals(p: &Plan, r: u64) -> Vec<toml::Value> {
        p.values(r).into_iter().map(Option::unwrap).collect()
    }

    const BASE: &str = "[initial]\nerror = [0.1, 0.2]\n";

    #[test]
    fn the_grid_is_the_product_in_file_order_with_the_last_axis_fastest() {
        let p = plan(
            r#"
            name = "s"
            base = "b.toml"
            [[axis]]
            key = "controller.alpha"
            values = [10, 20]
            [[axis]]
            key = "controller.kind"
            values = ["oaca", "pd", "ij-pid"]
            "#,
            BASE,
        )
        .unwrap();
        assert_eq!(p.runs(), 6);
        let got: Vec<String> = (0..6)
            .map(|r| {
                let v = vals(&p, r);
                format!("{}/{}", v[0], v[1].as_str().unwrap())
            })
            .collect();
        assert_eq!(
            got,
            [
                "10/oaca",
                "10/pd",
                "10/ij-pid",
                "20/oaca",
                "20/pd",
                "20/ij-pid"
            ]
        );
        assert_eq!(p.shapes(), [KeyShape::Int, KeyShape::Text]);
    }

    #[test]
    fn keys_of_one_axis_move_together() {
        let p = plan(
            r#"
            name = "s"
            base = "b.toml"
            [[axis]]
            keys = ["robot.urdf", "initial.error"]
            values = [["a.urdf", [0.1]], ["b.urdf", [0.2, 0.3]]]
            [[axis]]
            key = "controller.alpha"
            values = [1, 2, 3]
            "#,
            BASE,
        )
        .unwrap();
        assert_eq!(
            p.keys(),
            ["robot.urdf", "initial.error", "controller.alpha"]
        );
        assert_eq!(p.runs(), 6);
        assert_eq!(p.together(), [["robot.urdf", "initial.error"]]);
        let v = vals(&p, 4);
        assert_eq!(v[0].as_str(), Some("b.urdf"));
        assert_eq!(v[1].as_array().unwrap().len(), 2);
        assert_eq!(v[2].as_integer(), Some(2));
        assert_eq!(
            p.shapes(),
            [KeyShape::Text, KeyShape::Floats(2), KeyShape::Int]
        );
    }

    #[test]
    fn parts_follow_each_other_inside_the_shared_axes_and_fill_their_own_keys() {
        let p = plan(
            r#"
            name = "s"
            [[axis]]
            key = "controller.kind"
            values = ["oaca", "pd"]
            [[part]]
            name = "arm"
            base = "arm.toml"
            [[part.axis]]
            key = "plant.payload"
            values = [0, 10, 20]
            [[part]]
            name = "ur5"
            base = "ur5.toml"
            [[part.axis]]
            key = "plant.payload"
            values = [0.0, 1.5]
            [part.random]
            samples = 2
            seed = 3
            [[part.random.axis]]
            key = "plant.mass_scale"
            uniform = [0.8, 1.2]
            "#,
            BASE,
        )
        .unwrap();
        assert_eq!(
            p.keys(),
            [
                "part",
                "controller.kind",
                "plant.payload",
                "plant.mass_scale"
            ]
        );
        assert_eq!(p.runs(), 6 + 8);
        let v = p.values(4);
        assert_eq!(v[0].as_ref().and_then(|v| v.as_str()), Some("arm"));
        assert_eq!(v[1].as_ref().and_then(|v| v.as_str()), Some("pd"));
        assert_eq!(v[2].as_ref().and_then(|v| v.as_integer()), Some(10));
        assert_eq!(v[3], None, "the arm part does not draw a mass scale");
        // The ur5 part: kind outermost, then payload, then the samples.
        let u = vals(&p, 6 + 7);
        assert_eq!(u[0].as_str(), Some("ur5"));
        assert_eq!(u[1].as_str(), Some("pd"));
        assert_eq!(u[2].as_float(), Some(1.5));
        assert!((0.8..1.2).contains(&u[3].as_float().unwrap()));
        // Integers of one part and floats of the other: one number column.
        assert_eq!(
            p.shapes(),
            [
                KeyShape::Text,
                KeyShape::Text,
                KeyShape::Float,
                KeyShape::Float
            ]
        );
        assert!(p
            .run_error(13, ConfigError::new("x", "y"))
            .to_string()
            .contains("part = \"ur5\""));
    }

    #[test]
    fn common_draws_repeat_at_every_grid_point() {
        let sweep = |common: bool| {
            format!("name = \"s\"\nbase = \"b\"\n[[axis]]\nkey = \"controller.kind\"\nvalues = [\"oaca\", \"pd\"]\n[random]\nsamples = 3\nseed = 1\ncommon = {common}\n[[random.axis]]\nkey = \"plant.mass_scale\"\nuniform = [0.8, 1.2]\n")
        };
        let p = plan(&sweep(true), BASE).unwrap();
        for s in 0..3 {
            assert_eq!(vals(&p, s)[1], vals(&p, 3 + s)[1]);
        }
        assert_ne!(vals(&p, 0)[1], vals(&p, 1)[1]);
        let q = plan(&sweep(false), BASE).unwrap();
        assert_ne!(vals(&q, 0)[1], vals(&q, 3)[1]);
    }

    #[test]
    fn bad_parts_name_the_field() {
        let part = "[[part]]\nname = \"a\"\nbase = \"a.toml\"\n";
        for (text, field) in [
            ("name = \"s\"\n".to_string(), "base"),
            (format!("name = \"s\"\nbase = \"b\"\n{part}"), "base"),
            (
                format!("name = \"s\"\n[random]\nsamples = 1\nseed = 1\n[[random.axis]]\nkey = \"x\"\nuniform = [0, 1]\n{part}"),
                "random",
            ),
            (format!("name = \"s\"\n{part}{part}"), "part[1].name"),
            ("name = \"s\"\n[[part]]\nname = \"a/b\"\nbase = \"a\"\n".to_string(), "part[0].name"),
            (format!("name = \"s\"\n{part}[[part.axis]]\nkey = \"part\"\nvalues = [1]\n"), "part[0].axis[0].key"),
            (format!("name = \"s\"\n{part}[[part.axis]]\nkey = \"x\"\nvalues = []\n"), "part[0].axis[0].values"),
            (format!("name = \"s\"\n[[axis]]\nkey = \"x\"\nvalues = [1]\n{part}[[part.axis]]\nkey = \"x\"\nvalues = [2]\n"), "part[0].axis[0].key"),
            (format!("name = \"s\"\n{part}[part.random]\nsamples = 0\nseed = 1\n"), "part[0].random.samples"),
            (format!("name = \"s\"\n{part}[[figure]]\nkind = \"lines\"\nx = \"y\"\nmetric = \"mae_joint\"\n"), "figure[0].x"),
        ] {
            let e = plan(&text, BASE).unwrap_err();
            assert_eq!(e.path, field, "{text}: {e}");
        }
    }

    #[test]
    fn linspace_includes_both_ends_exactly() {
        let v: Vec<f64> = linspace(0.1, 0.7, 4).collect();
        assert_eq!(v[0], 0.1);
        assert_eq!(v[3], 0.7);
        assert!((v[1] - 0.3).abs() < 1e-15 && (v[2] - 0.5).abs() < 1e-15);
        assert_eq!(linspace(2.0, 5.0, 1).collect::<Vec<_>>(), [2.0]);
    }

    #[test]
    fn random_samples_are_innermost_in_their_bounds_and_depend_on_the_run_only() {
        let p = plan(
            r#"
            name = "s"
            base = "b.toml"
            [[axis]]
            key = "plant.payload"
            linspace = [0.0, 1.0, 3]
            [random]
            samples = 4
            seed = 7
            [[random.axis]]
            key = "initial.error"
            uniform = [-0.5, 0.5]
            [[random.axis]]
            key = "initial.error_rate"
            uniform = [[0.0, 1.0], [10.0, 20.0], [5.0, 5.0]]
            [[random.axis]]
            key = "controller.alpha"
            uniform = [1.0, 2.0]
            "#,
            BASE,
        )
        .unwrap();
        assert_eq!(p.runs(), 12);
        assert_eq!(
            p.shapes(),
            [
                KeyShape::Float,
                KeyShape::Floats(2),
                KeyShape::Floats(3),
                KeyShape::Float
            ]
        );
        let mut seen = std::collections::HashSet::new();
        for r in 0..12 {
            let v = vals(&p, r);
            assert_eq!(v[0].as_float(), Some([0.0, 0.5, 1.0][(r / 4) as usize]));
            let e: Vec<f64> = v[1]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect();
            assert!(
                e.len() == 2 && e.iter().all(|x| (-0.5..0.5).contains(x)),
                "{e:?}"
            );
            let de: Vec<f64> = v[2]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_float().unwrap())
                .collect();
            assert!((0.0..1.0).contains(&de[0]) && (10.0..20.0).contains(&de[1]) && de[2] == 5.0);
            let a = v[3].as_float().unwrap();
            assert!((1.0..2.0).contains(&a));
            assert!(seen.insert(a.to_bits()), "run {r} repeats a draw");
            // The same run, asked again or out of order, draws the same.
            assert_eq!(vals(&p, r), v);
        }
        // Another seed draws otherwise.
        let other = plan(
            "name = \"s\"\nbase = \"b\"\n[random]\nsamples = 1\nseed = 8\n[[random.axis]]\nkey = \"controller.alpha\"\nuniform = [1.0, 2.0]\n",
            BASE,
        )
        .unwrap();
        assert_ne!(vals(&other, 0)[0], vals(&p, 0)[3]);
    }

    #[test]
    fn bad_sweeps_name_the_field() {
        let head = "name = \"s\"\nbase = \"b.toml\"\n";
        for (body, field) in [
            ("[[axis]]\nkey = \"controller.alpha\"\n", "axis[0]"),
            ("[[axis]]\nkey = \"controller.alpha\"\nvalues = []\n", "axis[0].values"),
            (
                "[[axis]]\nkey = \"controller.alpha\"\nvalues = [1]\nlinspace = [0, 1, 2]\n",
                "axis[0]",
            ),
            ("[[axis]]\nkey = \"a\"\nlinspace = [0.0, 1.0, 0]\n", "axis[0].linspace"),
            ("[[axis]]\nkey = \"a\"\nlinspace = [0.0, nan, 2]\n", "axis[0].linspace"),
            ("[[axis]]\nkey = \"a\"\nlinspace = [0.0, 1.0, 2.5]\n", "axis[0].linspace[2]"),
            ("[[axis]]\nkey = \"a..b\"\nvalues = [1]\n", "axis[0].key"),
            ("[[axis]]\nkey = \"a b\"\nvalues = [1]\n", "axis[0].key"),
            (
                "[[axis]]\nkey = \"a\"\nvalues = [1]\n[[axis]]\nkey = \"a\"\nvalues = [2]\n",
                "axis[1].key",
            ),
            ("[[axis]]\nkey = \"a\"\nvalues = [1]\nstep = 2\n", "axis[0].step"),
            ("[[axis]]\nkeys = []\nvalues = [1]\n", "axis[0]"),
            ("[[axis]]\nkey = \"a\"\nkeys = [\"b\"]\nvalues = [1]\n", "axis[0]"),
            ("[[axis]]\nkeys = [\"a\", \"b\"]\nlinspace = [0.0, 1.0, 2]\n", "axis[0].linspace"),
            ("[[axis]]\nkeys = [\"a\", \"a\"]\nvalues = [[1, 2]]\n", "axis[0].keys"),
            ("[[axis]]\nkeys = [\"a\", \"b\"]\nvalues = [[1, 2], [3]]\n", "axis[0].values[1]"),
            ("[[axis]]\nkeys = [\"a\", \"b\"]\nvalues = [7]\n", "axis[0].values[0]"),
            ("[random]\nsamples = 0\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\n", "random.samples"),
            ("[random]\nsamples = 2\nseed = 1\n", "random.axis"),
            ("[random]\nsamples = 2\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\n", "random.seed"),
            ("[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [1, 0]\n", "random.axis[0].uniform"),
            ("[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1, 2]\n", "random.axis[0].uniform"),
            ("[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [[0, 1]]\nlength = 2\n", "random.axis[0].uniform"),
            ("[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\nlength = 0\n", "random.axis[0].length"),
            (
                "[[axis]]\nkey = \"a\"\nvalues = [1]\n[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\n",
                "random.axis[0].key",
            ),
        ] {
            let e = plan(&format!("{head}{body}"), BASE).unwrap_err();
            assert_eq!(e.path, field, "{body}: {e}");
        }
        let e = plan("base = \"b\"\n", BASE).unwrap_err();
        assert_eq!(e.path, "name");
        let e = plan("name = \"a/b\"\nbase = \"b\"\n", BASE).unwrap_err();
        assert_eq!(e.path, "name");
        // Sizes are refused before any list is made.
        for body in [
            "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 18446744073709551615]\n",
            "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 4294967296]\n",
        ] {
            assert_eq!(
                plan(&format!("{head}{body}"), BASE).unwrap_err().path,
                "axis[0].linspace"
            );
        }
        let long = "[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\nlength = 100000000000\n";
        assert_eq!(
            plan(&format!("{head}{long}"), BASE).unwrap_err().path,
            "random.axis[0].length"
        );
        let many = "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 1000000]\n[random]\nsamples = 100000000\nseed = 1\n[[random.axis]]\nkey = \"b\"\nuniform = [0, 1]\n";
        assert_eq!(
            plan(&format!("{head}{many}"), BASE).unwrap_err().path,
            "random.samples"
        );
        // 10^6 × 10^6 × 2 runs is more than 2^40.
        let big = format!(
            "{head}[[axis]]\nkey = \"a\"\nlinspace = [0.0, 1.0, 1000000]\n[[axis]]\nkey = \"b\"\nlinspace = [0.0, 1.0, 1000000]\n[[axis]]\nkey = \"c\"\nvalues = [1, 2]\n"
        );
        assert_eq!(plan(&big, BASE).unwrap_err().path, "axis");
    }

    #[test]
    fn keys_are_set_into_the_base_creating_tables() {
        let mut t: toml::Table = "[controller]\nalpha = 1.0\n".parse().unwrap();
        set(&mut t, "controller.alpha", toml::Value::Float(2.0)).unwrap();
        set(&mut t, "plant.payload", toml::Value::Float(3.0)).unwrap();
        assert_eq!(
            lookup(&t, "controller.alpha"),
            Some(&toml::Value::Float(2.0))
        );
        assert_eq!(lookup(&t, "plant.payload"), Some(&toml::Value::Float(3.0)));
        let e = set(&mut t, "controller.alpha.x", toml::Value::Float(1.0)).unwrap_err();
        assert_eq!(e.path, "controller.alpha");
    }

    #[test]
    fn mixed_values_keep_one_text_column() {
        use toml::Value as V;
        let list = |v: &[f64]| V::Array(v.iter().map(|&x| V::Float(x)).collect());
        assert_eq!(shape(&[V::Integer(1), V::Float(2.5)]), KeyShape::Float);
        assert_eq!(
            shape(&[list(&[1.0]), list(&[1.0, 2.0])]),
            KeyShape::Floats(2)
        );
        assert_eq!(
            shape(&[V::String("urdf".into()), list(&[1.0])]),
            KeyShape::Toml
        );
        assert_eq!(shape(&[V::Boolean(true)]), KeyShape::Bool);
    }
}
