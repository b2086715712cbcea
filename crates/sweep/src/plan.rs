//! The sweep file and its expansion into runs.
//!
//! A sweep is a base run config and a list of keys to vary: a grid (`[[axis]]`, the
//! Cartesian product in file order, the last axis fastest) and, innermost, `samples`
//! random draws per grid point (`[random]`). Run `r` is the `r`-th point of that order;
//! its random values come from a generator seeded by the sweep's seed and `r` alone, so a
//! run is the same whichever thread, shard or resumed process computes it.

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
    /// The run config every run starts from, relative to the sweep file.
    pub base: PathBuf,
    /// Whether each run also writes its `run.csv`, as `runs/run-<r>.csv`.
    #[serde(default)]
    pub keep_runs: bool,
    /// The grid's axes, in file order.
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

/// A sweep ready to expand: the file, its base config and both texts' hashes.
#[derive(Clone, Debug)]
pub struct Plan {
    pub file: SweepFile,
    /// SHA-256 of the sweep file's and the base config's bytes.
    pub sweep_hash: String,
    pub base_hash: String,
    keys: Vec<String>,
    /// Per axis, its points: one value per key of the axis.
    grid: Vec<Vec<Vec<toml::Value>>>,
    /// Per random axis: bounds per element, and whether the value is a list.
    random: Vec<(Vec<[f64; 2]>, bool)>,
    samples: u64,
    seed: u64,
    base: toml::Table,
    base_dir: PathBuf,
    sweep_dir: PathBuf,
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
    /// Reads a sweep file and its base config, and checks the sweep's own values.
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = read(path)?;
        let file: SweepFile = parse_toml(&text).map_err(|e| SweepError::config(path, e))?;
        // Absolute, so that a path value joined to it is not resolved again against the base.
        let sweep_dir = parent(&std::path::absolute(path).map_err(|e| SweepError::io(path, e))?);
        let base_path = sweep_dir.join(&file.base);
        let base_text = read(&base_path)?;
        let base = base_text
            .parse::<toml::Table>()
            .map_err(|e| SweepError::Base {
                path: base_path.clone(),
                error: ConfigError::new("config", e.message()),
            })?;
        // The base must be a run config by itself, whatever the sweep sets.
        Experiment::from_toml(&base_text, &parent(&base_path)).map_err(|error| {
            SweepError::Base {
                path: base_path.clone(),
                error,
            }
        })?;
        Self::new(
            file,
            sha256_hex(text.as_bytes()),
            sha256_hex(base_text.as_bytes()),
            base,
            parent(&base_path),
            sweep_dir,
        )
        .map_err(|e| SweepError::config(path, e))
    }

    fn new(
        file: SweepFile,
        sweep_hash: String,
        base_hash: String,
        base: toml::Table,
        base_dir: PathBuf,
        sweep_dir: PathBuf,
    ) -> Result<Self, ConfigError> {
        check_file_name("name", &file.name)?;
        let mut keys: Vec<String> = Vec::new();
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
            if keys.iter().any(|k| k == key) {
                return Err(ConfigError::new(field, format!("`{key}` is swept twice")));
            }
            keys.push(key.to_string());
            Ok(())
        };
        // The run count so far, checked before any list of values is made.
        let mut runs = 1_u64;
        let mut count = |n: u64| -> Result<(), ConfigError> {
            runs = runs
                .checked_mul(n)
                .filter(|&r| r <= MAX_RUNS)
                .ok_or_else(|| {
                    ConfigError::new("axis", format!("the sweep has more than {MAX_RUNS} runs"))
                })?;
            Ok(())
        };
        let mut grid = Vec::new();
        for (i, axis) in file.axes.iter().enumerate() {
            let at = |what: &str| format!("axis[{i}].{what}");
            let names = match (&axis.key, &axis.keys) {
                (Some(k), None) => vec![k.clone()],
                (None, Some(ks)) if !ks.is_empty() && axis.linspace.is_none() => ks.clone(),
                (None, Some(_)) if axis.linspace.is_some() => {
                    return Err(ConfigError::new(at("linspace"), "takes one key, not keys"))
                }
                _ => {
                    return Err(ConfigError::new(
                        format!("axis[{i}]"),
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
                    count(v.len() as u64)?;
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
                    count(n)?;
                    linspace(a, b, n).map(toml::Value::Float).collect()
                }
                _ => {
                    return Err(ConfigError::new(
                        format!("axis[{i}]"),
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
                            format!("axis[{i}].values[{j}]"),
                            format!("needs a list of {} values, one per key", names.len()),
                        )),
                    })
                    .collect::<Result<Vec<_>, _>>()?,
            };
            grid.push(points);
        }
        let (mut random, mut samples, mut seed) = (Vec::new(), 1, 0);
        if let Some(r) = &file.random {
            if r.samples == 0 {
                return Err(ConfigError::new("random.samples", "must be at least 1"));
            }
            if r.axes.is_empty() {
                return Err(ConfigError::new(
                    "random.axis",
                    "needs at least one [[random.axis]]",
                ));
            }
            (samples, seed) = (r.samples, r.seed);
            count(samples).map_err(|e| ConfigError::new("random.samples", e.message))?;
            for (i, axis) in r.axes.iter().enumerate() {
                let at = |what: &str| format!("random.axis[{i}].{what}");
                key(at("key"), &axis.key)?;
                let base_len = lookup(&base, &axis.key)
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
            file,
            sweep_hash,
            base_hash,
            keys,
            grid,
            random,
            samples,
            seed,
            base,
            base_dir,
            sweep_dir,
            runs,
        })
    }

    /// The number of runs.
    pub fn runs(&self) -> u64 {
        self.runs
    }

    /// The swept keys: the grid's in file order, then the random ones.
    pub fn keys(&self) -> &[String] {
        &self.keys
    }

    /// The value of every swept key in run `run`, in the order of [`keys`](Self::keys).
    pub fn values(&self, run: u64) -> Vec<toml::Value> {
        assert!(run < self.runs, "run {run} of {}", self.runs);
        let mut rest = run / self.samples;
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
        let mut point: Vec<toml::Value> = picks.concat();
        if !self.random.is_empty() {
            let mut rng = run_rng(self.seed, run);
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

    /// The shape of each swept key's values over all runs.
    pub fn shapes(&self) -> Vec<KeyShape> {
        let grid = self.grid.iter().flat_map(|points| {
            (0..points[0].len())
                .map(|k| shape(&points.iter().map(|p| p[k].clone()).collect::<Vec<_>>()))
        });
        let random = self.random.iter().map(|(bounds, list)| match list {
            true => KeyShape::Floats(bounds.len()),
            false => KeyShape::Float,
        });
        grid.chain(random).collect()
    }

    /// Run `run`'s experiment: the base config with the swept keys set. Paths among the
    /// values are relative to the sweep file, the base's to the base.
    pub fn experiment(&self, run: u64) -> Result<Experiment, SweepError> {
        let values = self.values(run);
        let mut table = self.base.clone();
        let fail = |error: ConfigError| self.run_error(run, error);
        for (key, value) in self.keys.iter().zip(&values) {
            let mut value = value.clone();
            if Experiment::PATH_KEYS.contains(&key.as_str()) {
                if let toml::Value::String(s) = &value {
                    value = toml::Value::String(self.sweep_dir.join(s).display().to_string());
                }
            }
            set(&mut table, key, value).map_err(fail)?;
        }
        Experiment::from_table(table, &self.base_dir).map_err(fail)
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

/// `key = value, ...`, for messages.
fn describe(keys: &[String], values: &[toml::Value]) -> String {
    keys.iter()
        .zip(values)
        .map(|(k, v)| format!("{k} = {v}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The value at a dotted key, if the table has one.
fn lookup<'a>(table: &'a toml::Table, key: &str) -> Option<&'a toml::Value> {
    let (path, last) = key
        .rsplit_once('.')
        .map_or((None, key), |(p, l)| (Some(p), l));
    let mut t = table;
    for part in path.into_iter().flat_map(|p| p.split('.')) {
        t = t.get(part)?.as_table()?;
    }
    t.get(last)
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
        Plan::new(
            file,
            String::new(),
            String::new(),
            base.parse().unwrap(),
            PathBuf::new(),
            PathBuf::new(),
        )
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
                let v = p.values(r);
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
        let v = p.values(4);
        assert_eq!(v[0].as_str(), Some("b.urdf"));
        assert_eq!(v[1].as_array().unwrap().len(), 2);
        assert_eq!(v[2].as_integer(), Some(2));
        assert_eq!(
            p.shapes(),
            [KeyShape::Text, KeyShape::Floats(2), KeyShape::Int]
        );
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
            let v = p.values(r);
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
            assert_eq!(p.values(r), v);
        }
        // Another seed draws otherwise.
        let other = plan(
            "name = \"s\"\nbase = \"b\"\n[random]\nsamples = 1\nseed = 8\n[[random.axis]]\nkey = \"controller.alpha\"\nuniform = [1.0, 2.0]\n",
            BASE,
        )
        .unwrap();
        assert_ne!(other.values(0)[0], p.values(0)[3]);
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
            assert_eq!(e.field, field, "{body}: {e}");
        }
        let e = plan("base = \"b\"\n", BASE).unwrap_err();
        assert_eq!(e.field, "name");
        let e = plan("name = \"a/b\"\nbase = \"b\"\n", BASE).unwrap_err();
        assert_eq!(e.field, "name");
        // Sizes are refused before any list is made.
        for body in [
            "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 18446744073709551615]\n",
            "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 4294967296]\n",
        ] {
            assert_eq!(
                plan(&format!("{head}{body}"), BASE).unwrap_err().field,
                "axis[0].linspace"
            );
        }
        let long = "[random]\nsamples = 2\nseed = 1\n[[random.axis]]\nkey = \"a\"\nuniform = [0, 1]\nlength = 100000000000\n";
        assert_eq!(
            plan(&format!("{head}{long}"), BASE).unwrap_err().field,
            "random.axis[0].length"
        );
        let many = "[[axis]]\nkey = \"a\"\nlinspace = [1.0, 2.0, 1000000]\n[random]\nsamples = 100000000\nseed = 1\n[[random.axis]]\nkey = \"b\"\nuniform = [0, 1]\n";
        assert_eq!(
            plan(&format!("{head}{many}"), BASE).unwrap_err().field,
            "random.samples"
        );
        // 10^6 × 10^6 × 2 runs is more than 2^40.
        let big = format!(
            "{head}[[axis]]\nkey = \"a\"\nlinspace = [0.0, 1.0, 1000000]\n[[axis]]\nkey = \"b\"\nlinspace = [0.0, 1.0, 1000000]\n[[axis]]\nkey = \"c\"\nvalues = [1, 2]\n"
        );
        assert_eq!(plan(&big, BASE).unwrap_err().field, "axis");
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
        assert_eq!(e.field, "controller.alpha");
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
