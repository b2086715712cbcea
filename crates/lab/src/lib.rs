//! Experiments, metrics, configs, plots and reports.

pub mod beyond;
pub mod config;
pub mod figures;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod plot;
pub mod query;
pub mod report;
pub mod robot;
pub mod run;
pub mod setup;
