//! The sweep file's schema, as written: its grid and random axes, its parts and figures.

use crate::figure::FigureSpec;
use serde::de::Error as _;
use serde::{Deserialize, Deserializer};
use std::path::PathBuf;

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
