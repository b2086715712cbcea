//! The parts of a sweep and their expansion: each part's grid of axes and random draws
//! over its base, and the values of its keys in each of its runs.

use super::key::lookup;
use super::shape::{shape, KeyShape};
use super::{Base, GridAxis, RandomConfig, SweepFile, Uniform};
use super::{MAX_LENGTH, MAX_POINTS, MAX_RUNS, PART};
use oaca_lab::config::check_file_name;
use oaca_lab::error::ConfigError;
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// One base and what is swept over it.
#[derive(Clone, Debug)]
pub(super) struct Part {
    /// The `part` column's value, with parts.
    pub(super) name: Option<String>,
    /// Where each of its swept keys is in [`Plan::keys`](super::Plan::keys): the grid's, then the random ones.
    pub(super) columns: Vec<usize>,
    /// Per axis, its points: one value per key of the axis.
    pub(super) grid: Vec<Vec<Vec<toml::Value>>>,
    /// Per random axis: bounds per element, and whether the value is a list.
    random: Vec<(Vec<[f64; 2]>, bool)>,
    samples: u64,
    seed: u64,
    common: bool,
    pub(super) base: toml::Table,
    pub(super) base_dir: PathBuf,
    /// Its first run and its number of runs.
    pub(super) first: u64,
    pub(super) runs: u64,
}

/// A part as written: its name, base, axes and random draws, each with the field it
/// came from.
pub(super) struct PartSpec<'a> {
    pub(super) name: Option<&'a str>,
    pub(super) base: &'a Path,
    pub(super) axes: Vec<(String, &'a GridAxis)>,
    random: Option<(String, &'a RandomConfig)>,
}

/// The parts of a sweep: its `[[part]]`s, the shared axes outside each part's own, or
/// the sweep itself as one part.
pub(super) fn part_specs(file: &SweepFile) -> Result<Vec<PartSpec<'_>>, ConfigError> {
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
    pub(super) fn new(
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
    pub(super) fn values(&self, local: u64) -> Vec<toml::Value> {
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
    pub(super) fn shapes(&self) -> Vec<KeyShape> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_includes_both_ends_exactly() {
        let v: Vec<f64> = linspace(0.1, 0.7, 4).collect();
        assert_eq!(v[0], 0.1);
        assert_eq!(v[3], 0.7);
        assert!((v[1] - 0.3).abs() < 1e-15 && (v[2] - 0.5).abs() < 1e-15);
        assert_eq!(linspace(2.0, 5.0, 1).collect::<Vec<_>>(), [2.0]);
    }
}
