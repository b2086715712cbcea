//! The law on one axis in exact error space: the stateful axis the controllers use, on
//! the plant it assumes, `e⁺ = e + ė h + ½ ë h²` and `ė⁺ = ė + ë h`.

use crate::spec::step;
use oaca_control::{Law, StatefulOaca};

/// One sample: the state at `t = k h` and the error acceleration held over `[t, t + h)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub k: u64,
    pub t: f64,
    pub e: f64,
    pub de: f64,
    pub dde: f64,
    pub law: Law,
}

/// Runs `periods` periods from `(e0, de0)` and hands every sample to `sink`, `periods + 1`
/// in all: the last is the final state with the command the law would hold next. Stops at
/// the first error of `sink`.
pub fn simulate<E>(
    mut axis: StatefulOaca,
    e0: f64,
    de0: f64,
    periods: u64,
    mut sink: impl FnMut(&Sample) -> Result<(), E>,
) -> Result<(), E> {
    let h = axis.law().period();
    let (mut e, mut de) = (e0, de0);
    for k in 0..=periods {
        let command = axis.update(e, de);
        sink(&Sample {
            k,
            t: k as f64 * h,
            e,
            de,
            dde: command.error_acceleration,
            law: command.law,
        })?;
        (e, de) = step(e, de, command.error_acceleration, h);
    }
    Ok(())
}
