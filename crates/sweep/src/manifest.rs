//! `sweep.json`: what a directory's results are of, and why found work is not the work
//! asked for.

use crate::shard::Shard;
use crate::table::Layout;
use crate::SweepError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub oaca: String,
    pub name: String,
    /// The sweep file's text, for the report (its hash is `sweep_sha256`).
    pub definition: String,
    pub sweep_sha256: String,
    pub base_sha256: String,
    pub runs: u64,
    pub shard: Option<Shard>,
    /// The files the runs read (URDFs, trajectory CSVs), by path, with their SHA-256.
    pub inputs: BTreeMap<String, String>,
    pub layout: Layout,
}

impl Manifest {
    pub fn write(&self, path: &Path) -> Result<(), SweepError> {
        Ok(oaca_store::write_json(path, self)?)
    }

    /// The manifest at `path`, if there is one.
    pub fn read(path: &Path) -> Result<Option<Self>, SweepError> {
        Ok(oaca_store::read_json(path)?)
    }

    /// Why `self` (found) is not `want`, if it is not.
    pub fn differs(&self, want: &Self) -> Option<String> {
        if self.oaca != want.oaca {
            Some(format!(
                "it holds work of oaca {}, this is {}",
                self.oaca, want.oaca
            ))
        } else if self.sweep_sha256 != want.sweep_sha256 {
            Some("it holds work of another sweep file, or of this one before it changed".into())
        } else if self.base_sha256 != want.base_sha256 {
            Some("the base config changed since its work was done".into())
        } else if self.inputs != want.inputs {
            let changed = want
                .inputs
                .iter()
                .find(|(path, hash)| self.inputs.get(*path) != Some(hash))
                .map(|(path, _)| path)
                .or_else(|| self.inputs.keys().find(|p| !want.inputs.contains_key(*p)));
            Some(match changed {
                Some(path) => format!("{path} changed since its work was done"),
                None => "the files the runs read changed".into(),
            })
        } else if self.shard != want.shard {
            let name =
                |s: Option<Shard>| s.map_or("the whole sweep".into(), |s| format!("shard {s}"));
            Some(format!(
                "it holds {}, not {}",
                name(self.shard),
                name(want.shard)
            ))
        } else if self != want {
            Some("it holds work of a sweep with other columns".into())
        } else {
            None
        }
    }
}
