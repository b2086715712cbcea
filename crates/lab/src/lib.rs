//! Experiments: configs, their one conversion into what runs, the runner, metrics, the
//! run's files and the paper's experiments ([`paper`]). Figures and reports are
//! `oaca-report`'s.

pub mod config;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod query;
pub mod robot;
pub mod run;
pub mod setup;
pub mod timing;
