//! The sweep file and its expansion into runs.
//!
//! A sweep is a base run config and a list of keys to vary: a grid (`[[axis]]`, the
//! Cartesian product in file order, the last axis fastest) and, innermost, `samples`
//! random draws per grid point (`[random]`). Run `r` is the `r`-th point of that order;
//! its random values come from a generator seeded by the sweep's seed and `r` alone, so a
//! run is the same whichever thread, shard or resumed process computes it.

mod file;
mod key;
mod part;
mod shape;

pub use file::{GridAxis, PartFile, RandomAxis, RandomConfig, SweepFile, Uniform};
pub use shape::KeyShape;

use crate::SweepError;
use key::{lookup, lookup_mut, set};
use oaca_lab::config::{check_file_name, Experiment};
use oaca_lab::error::ConfigError;
use oaca_lab::parse::parse_toml;
use part::{part_specs, Part};
use sha2::{Digest, Sha256};
use shape::merge_shapes;
use std::path::{Path, PathBuf};

/// The most runs one sweep may have: the results are assembled in memory (about a
/// kilobyte a run, twice), so a million runs fit this project's 24 GB machines with room.
pub const MAX_RUNS: u64 = 1_000_000;

/// The most values one `linspace` may make.
pub const MAX_POINTS: u64 = 1_000_000;

/// The most elements a random list may have.
pub const MAX_LENGTH: usize = 10_000;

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
            // The base must be a run config by itself, whatever the sweep sets; parsed as one
            // first, so that a syntax error names its key.
            Experiment::from_toml(&base_text, &parent(&base_path)).map_err(fail)?;
            let table = base_text
                .parse::<toml::Table>()
                .map_err(|e| fail(ConfigError::new("config", e.message())))?;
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

/// `key = value, ...` of the keys a run sets, for messages.
fn describe(keys: &[String], values: &[Option<toml::Value>]) -> String {
    keys.iter()
        .zip(values)
        .filter_map(|(k, v)| Some(format!("{k} = {}", v.as_ref()?)))
        .collect::<Vec<_>>()
        .join(", ")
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
}
