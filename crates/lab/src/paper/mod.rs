//! `oaca paper` as an experiment: every run of the article (Table III, Figs. 10 and 11, and
//! starts inside the overshoot region) and of the study past it ([`limits`]), returned as
//! runs. `oaca-report` writes them up.
//!
//! The configs are the files of `paper/` in this crate, carried by the program so that it
//! runs from anywhere. `examples/` links to them, so `oaca run examples/table3_alpha1.toml`
//! runs what `oaca paper` runs; their relative paths are relative to `examples/`.

pub mod limits;

use crate::config::Experiment;
use crate::error::ConfigError;
use crate::run::RunOutput;
use oaca_controller::Kind;
use rayon::prelude::*;
use std::path::Path;

/// The configs of Table III, one per α: `oaca paper` runs each with every controller.
pub const TABLE3: [&str; 6] = [
    include_str!("../../paper/table3_alpha1.toml"),
    include_str!("../../paper/table3_alpha4.toml"),
    include_str!("../../paper/table3_alpha10.toml"),
    include_str!("../../paper/table3_alpha40.toml"),
    include_str!("../../paper/table3_alpha100.toml"),
    include_str!("../../paper/table3_alpha400.toml"),
];
/// Fig. 10: a reference with jumps and reversals.
pub const FIG10: &str = include_str!("../../paper/fig10_discontinuous.toml");
/// Fig. 11: OACA against PID on θ1.
pub const FIG11: &str = include_str!("../../paper/fig11_oaca_vs_pid.toml");

/// The paper's Table III: α, MAE in x, MAE in y.
pub const PAPER_TABLE3: [(f64, [f64; 2]); 6] = [
    (1.0, [0.359247, 0.905532]),
    (4.0, [0.070233, 0.275848]),
    (10.0, [0.023898, 0.101000]),
    (40.0, [0.002165, 0.015413]),
    (100.0, [0.000058, 0.001293]),
    (400.0, [0.000040, 0.000065]),
];

/// The α values and initial error of the extra experiments that start inside the
/// overshoot region, with `ė0 = -k α e0` for each `k` of [`REGION_RATES`].
pub const REGION_ALPHAS: [f64; 3] = [4.0, 10.0, 40.0];
pub const REGION_ERROR: f64 = 0.1;
/// `k = 1` is twice the speed the region's boundary allows, with the CEA stop time
/// `-2 e0/ė0 = 2/α` a whole number of periods; `k = 1.0437` puts it between samples
/// (479.06, 191.63 and 47.91 periods), where a CEA held over the last period turns back.
pub const REGION_RATES: [f64; 2] = [1.0, 1.0437];

/// What a run of the article is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// Table III, experiment 1 to 6.
    Table3(usize),
    Fig10,
    Fig11,
    /// A start inside the overshoot region.
    Region,
}

/// Every run of `oaca paper`.
pub struct PaperRuns {
    /// The article's runs, in the order of [`experiments`].
    pub article: Vec<(Group, RunOutput)>,
    /// The study past the article, in the order of [`limits::plan`].
    pub limits: Vec<(limits::Planned, RunOutput)>,
}

impl PaperRuns {
    /// The Table III runs of one controller, by experiment.
    pub fn table3(&self, kind: Kind) -> Vec<&RunOutput> {
        self.article
            .iter()
            .filter(|(g, r)| matches!(g, Group::Table3(_)) && r.experiment.controller.kind == kind)
            .map(|(_, r)| r)
            .collect()
    }

    /// The runs of one group, in plan order.
    pub fn group(&self, group: Group) -> Vec<&RunOutput> {
        self.article
            .iter()
            .filter(|(g, _)| *g == group)
            .map(|(_, r)| r)
            .collect()
    }

    /// Every run, the article's first.
    pub fn all(&self) -> impl Iterator<Item = &RunOutput> {
        let limits = self.limits.iter().map(|(_, r)| r);
        self.article.iter().map(|(_, r)| r).chain(limits)
    }
}

/// A config of the paper, its relative paths resolved as from `examples/`.
fn parse(text: &str) -> Result<Experiment, ConfigError> {
    Experiment::from_toml(text, Path::new("examples"))
}

fn with_kind(exp: &Experiment, kind: Kind) -> Experiment {
    let mut e = exp.clone();
    e.controller.kind = kind;
    e
}

/// Every run of the article, tagged with what it is for.
pub fn experiments() -> Result<Vec<(Group, Experiment)>, ConfigError> {
    let mut all = Vec::new();
    for (i, text) in TABLE3.iter().enumerate() {
        let exp = parse(text)?;
        for kind in Kind::ALL {
            all.push((Group::Table3(i + 1), with_kind(&exp, kind)));
        }
    }
    let fig10 = parse(FIG10)?;
    for kind in [Kind::Oaca, Kind::Pd] {
        all.push((Group::Fig10, with_kind(&fig10, kind)));
    }
    let fig11 = parse(FIG11)?;
    for kind in [Kind::Oaca, Kind::IjPid] {
        all.push((Group::Fig11, with_kind(&fig11, kind)));
    }
    let base = parse(TABLE3[0])?;
    for alpha in REGION_ALPHAS {
        for (i, rate) in REGION_RATES.iter().enumerate() {
            let mut e = base.clone();
            e.name = match i {
                0 => format!("region-alpha{alpha}"),
                _ => format!("region-offgrid-alpha{alpha}"),
            };
            e.duration = 2.0;
            e.controller.alpha = alpha;
            e.initial.error = vec![REGION_ERROR];
            e.initial.error_rate = vec![-rate * alpha * REGION_ERROR];
            for kind in [Kind::Oaca, Kind::Pd] {
                all.push((Group::Region, with_kind(&e, kind)));
            }
        }
    }
    Ok(all)
}

/// Runs the article and the study past it, each run on its own core.
pub fn run() -> Result<PaperRuns, ConfigError> {
    let article = experiments()?
        .par_iter()
        .map(|(g, e)| crate::run::run(e).map(|r| (*g, r)))
        .collect::<Result<_, _>>()?;
    Ok(PaperRuns {
        article,
        limits: limits::run()?,
    })
}
