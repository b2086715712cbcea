//! Fuzzes the experiment config parser, `Experiment::from_toml`, and its one conversion
//! into what runs, `Setup::try_from`, with arbitrary text.
//!
//! Input: the bytes as UTF-8; inputs that are not valid UTF-8 are skipped (the parser
//! takes `&str`, and a crash file is then exactly the text that was parsed). The base
//! directory does not exist, and `from_toml` only joins paths to it, so nothing is read
//! or written. Asserts, besides never panicking:
//! - a parsed experiment's waypoint and URDF paths are resolved against the base
//!   (absolute, as the base is);
//! - the conversion never panics, and a `Setup` only comes from an experiment that passes
//!   its own `validate()`;
//! - every `Err`, of either step, says something: a non-empty `field` or `message`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oaca_lab::config::Experiment;
use oaca_lab::error::ConfigError;
use oaca_lab::setup::Setup;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match Experiment::from_toml(text, Path::new("/nonexistent-fuzz-base")) {
        Ok(exp) => {
            match Setup::try_from(&exp) {
                Ok(_) => assert!(exp.validate().is_ok(), "a setup from an invalid {exp:#?}"),
                Err(e) => says_something(&e, text),
            }
            for path in exp.trajectory.file().into_iter().chain(&exp.robot.urdf) {
                assert!(path.is_absolute(), "path not resolved: {path:?}");
            }
        }
        Err(e) => says_something(&e, text),
    }
});

fn says_something(e: &ConfigError, text: &str) {
    assert!(!e.message().is_empty(), "empty error for {text:?}");
}
