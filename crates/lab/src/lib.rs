//! Experiments: configs, their one conversion into what runs, the runner, metrics,
//! the run's files, and the article's experiments (`paper`). Figures and reports are
//! `oaca-report`'s.

pub mod config;
pub mod controller;
pub mod error;
mod initial;
mod locate;
pub mod metrics;
pub mod output;
pub mod paper;
pub mod parse;
mod reference;
pub mod robot;
pub mod run;
pub mod setup;
mod waypoints;
