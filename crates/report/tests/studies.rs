//! The studies' files say what their docs say they are.

use oaca_controller::Kind;
use oaca_lab::config::LimitSource;
use oaca_lab::paper::limits::{self, Case, TORQUE_SHARES};
use oaca_lab::run::run;
use oaca_sweep::Plan;
use std::path::Path;

fn study(name: &str) -> Plan {
    Plan::load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../studies")
            .join(name),
    )
    .unwrap()
}

/// The robustness study's torque limits are `oaca_lab::paper::limits`'s rule: each share of PD's peak
/// command with the example's α, never below 1.5× the postures' gravity torque; written
/// rounded up to 0.1 N m.
#[test]
fn the_robustness_torque_limits_follow_the_rule() {
    let peaks: Vec<Vec<f64>> = limits::calibration()
        .unwrap()
        .iter()
        .map(|e| run(e).unwrap().metrics.peak_command)
        .collect();
    let planned = limits::plan(&peaks).unwrap();
    let plan = study("robustness.toml");
    for (robot, part) in [("two-link", "two-link"), ("ur5", "ur5")] {
        for share in TORQUE_SHARES {
            let want = planned
                .iter()
                .find(|p| {
                    p.robot == robot
                        && p.case == Case::Torque(share)
                        && p.experiment.controller.kind == Kind::Pd
                })
                .map(|p| match &p.experiment.limits.torque {
                    Some(LimitSource::Values(v)) => v.clone(),
                    other => panic!("{other:?}"),
                })
                .unwrap();
            let name = format!("{part}-torque-{:.0}", 100.0 * share);
            let rounded: Vec<f64> = want.iter().map(|w| (w * 10.0).ceil() / 10.0).collect();
            let run = (0..plan.runs())
                .find(|&r| {
                    plan.values(r)[0].as_ref().and_then(|v| v.as_str()) == Some(name.as_str())
                })
                .unwrap_or_else(|| panic!("no part {name}; want limits {rounded:?}"));
            let got = match plan.experiment(run).unwrap().limits.torque {
                Some(LimitSource::Values(v)) => v,
                other => panic!("{name}: {other:?}; want {rounded:?}"),
            };
            assert_eq!(got.len(), want.len(), "{name}");
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    *g >= *w && *g <= w + 0.1 + 1e-9,
                    "{name}: {got:?}, want {rounded:?}"
                );
            }
        }
    }
}
