//! `oaca axis`: the OACA law on one axis in exact error space, sample by sample as CSV.

use crate::args::AxisArgs;
use anyhow::bail;
use oaca_control::{OacaParams, Param, ParamError, StatefulOaca};
use std::io::Write;

/// The most periods `oaca axis` runs.
const MAX_PERIODS: u64 = 10_000_000;

pub fn run(args: &AxisArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    for (flag, value) in [("--e0", args.e0), ("--de0", args.de0)] {
        if !value.is_finite() {
            bail!("{flag} must be finite, not {value}");
        }
    }
    if args.periods > MAX_PERIODS {
        bail!(
            "--periods {} is above the limit of {MAX_PERIODS}",
            args.periods
        );
    }
    let law = OacaParams {
        accel_bound: args.accel_bound.unwrap_or(f64::INFINITY),
        position_tolerance: args.position_tolerance,
        margin: args.margin,
        disturbance: args.disturbance,
        ..OacaParams::new(args.alpha, args.period)
    }
    .build()
    .map_err(flag_error)?;
    let mut out = std::io::BufWriter::new(out);
    let mut f = ryu::Buffer::new();
    let mut g = ryu::Buffer::new();
    writeln!(out, "k,t,e,de,dde,law")
        .and_then(|()| {
            oaca_verify::axis::simulate(
                StatefulOaca::new(law),
                args.e0,
                args.de0,
                args.periods,
                |s| {
                    write!(out, "{},{},", s.k, f.format(s.t))?;
                    write!(out, "{},", g.format(s.e))?;
                    write!(out, "{},", f.format(s.de))?;
                    writeln!(out, "{},{}", g.format(s.dde), s.law.name())
                },
            )
        })
        .and_then(|()| out.flush())?;
    Ok(())
}

/// A law parameter's error, worded with the flag that set it.
fn flag_error(e: ParamError) -> anyhow::Error {
    let flag = match e.param {
        Param::Alpha => "--alpha",
        Param::Period => "--period",
        Param::AccelBound => "--accel-bound",
        Param::PositionTolerance => "--position-tolerance",
        Param::Margin => "--margin",
        Param::Disturbance => "--disturbance",
        // No joint limits on one axis in error space.
        Param::Position | Param::Velocity => return e.into(),
    };
    anyhow::anyhow!("{flag} {}", e.reason)
}
