//! Beyond the paper: what a real arm adds. Torque, position and velocity limits, and a
//! plant the model does not know, on the two-link arm, the UR5 and the Panda, with OACA,
//! computed-torque PD and the independent-joint PID.

use crate::report::{number as f, Document};
use oaca_lab::config::{ConfigError, ControllerKind, Experiment, LimitSource, TrajectoryConfig};
use oaca_lab::run::{posture_gravity, RunOutput};
use std::path::Path;

/// One arm of the study.
pub struct Arm {
    pub name: &'static str,
    /// Its config: steps with a jump just ahead of the arm (Fig. 10 for the two-link arm).
    pub config: &'static str,
    /// The URDF the config names, carried by the program so that it runs from anywhere.
    pub urdf: Option<&'static str>,
    /// The payload it carries without knowing (kg).
    pub payload: f64,
}

pub const ROBOTS: [Arm; 3] = [
    Arm {
        name: "two-link",
        config: include_str!("../../../examples/fig10_discontinuous.toml"),
        urdf: None,
        payload: 20.0,
    },
    Arm {
        name: "ur5",
        config: include_str!("../../../examples/ur5_joint_steps.toml"),
        urdf: Some(include_str!(
            "../../../crates/dynamics/tests/urdf/ur5_robot.urdf"
        )),
        payload: 5.0,
    },
    Arm {
        name: "panda",
        config: include_str!("../../../examples/panda_joint_steps.toml"),
        urdf: Some(include_str!(
            "../../../crates/dynamics/tests/urdf/panda.urdf"
        )),
        payload: 3.0,
    },
];

pub const KINDS: [ControllerKind; 3] = [
    ControllerKind::Oaca,
    ControllerKind::Pd,
    ControllerKind::IjPid,
];

/// OACA's stated margin in every run here: a plant that brakes up to 20% less than asked,
/// or torque limits that fall by up to 20% along a stop, still stop in time.
pub const MARGIN: f64 = 0.2;

/// The arm's crossing floor with the exact model (rad): the held torque's residual while
/// the dynamics change within a period (docs/guarantee.md §10, the largest Panda value).
pub const FLOOR: f64 = 1.5e-5;

/// Torque limits below this multiple of the postures' gravity torque hold no arm.
pub const GRAVITY_FLOOR: f64 = 1.5;

/// Shares of PD's peak commanded torque for the limited cases.
pub const TORQUE_SHARES: [f64; 2] = [0.5, 0.25];

/// The mass scales of the plant.
pub const MASS_SCALES: [f64; 2] = [0.8, 1.2];

#[derive(Clone, Debug, PartialEq)]
pub enum Case {
    /// The robot's own limits (the URDF's; none for the two-link arm).
    Nominal,
    /// Torque limits at this share of PD's peak command, not below the gravity floor.
    Torque(f64),
    /// Upper position limits inside the reference's range: the reference goes beyond.
    BeyondLimits,
    /// An unknown payload at the tool.
    Payload,
    /// Every mass and inertia of the plant scaled.
    Mass(f64),
}

impl Case {
    pub fn name(&self) -> String {
        match self {
            Case::Nominal => "nominal".into(),
            Case::Torque(s) => format!("torque {:.0}%", 100.0 * s),
            Case::BeyondLimits => "reference beyond limits".into(),
            Case::Payload => "unknown payload".into(),
            Case::Mass(s) => format!("mass x{s}"),
        }
    }

    pub fn exact_model(&self) -> bool {
        !matches!(self, Case::Payload | Case::Mass(_))
    }
}

/// One run of the study.
#[derive(Clone, Debug)]
pub struct Planned {
    pub robot: &'static str,
    pub case: Case,
    pub experiment: Experiment,
}

fn base(arm: &Arm) -> Result<Experiment, ConfigError> {
    let mut e = Experiment::from_toml(arm.config, Path::new("examples"))?;
    e.robot.urdf_text = arm.urdf;
    Ok(e)
}

/// The runs that give PD's peak commanded torque, one per robot.
pub fn calibration() -> Result<Vec<Experiment>, ConfigError> {
    ROBOTS
        .iter()
        .map(|arm| {
            let mut e = base(arm)?;
            e.name = format!("beyond-{}-calibration", arm.name);
            e.controller.kind = ControllerKind::Pd;
            Ok(e)
        })
        .collect()
}

/// Every run, from PD's peak commanded torque per robot (from [`calibration`]).
pub fn plan(pd_peaks: &[Vec<f64>]) -> Result<Vec<Planned>, ConfigError> {
    let mut all = Vec::new();
    for (arm, peak) in ROBOTS.iter().zip(pd_peaks) {
        let (robot, exp) = (arm.name, base(arm)?);
        let gravity = posture_gravity(&exp)?;
        let mut cases = vec![Case::Nominal];
        cases.extend(TORQUE_SHARES.iter().map(|&s| Case::Torque(s)));
        cases.push(Case::BeyondLimits);
        cases.push(Case::Payload);
        cases.extend(MASS_SCALES.iter().map(|&s| Case::Mass(s)));
        for case in cases {
            let mut e = exp.clone();
            e.name = format!("beyond-{robot}-{}", case.name().replace([' ', '%'], "-"));
            match case {
                Case::Nominal => {}
                Case::Torque(share) => {
                    let limit = peak
                        .iter()
                        .zip(&gravity)
                        .map(|(p, g)| (share * p).max(GRAVITY_FLOOR * g))
                        .collect();
                    e.limits.torque = Some(LimitSource::Values(limit));
                }
                Case::BeyondLimits => e.limits.position = Some(beyond_limits(&e)),
                Case::Payload => e.plant.payload = arm.payload,
                Case::Mass(s) => e.plant.mass_scale = Some(s),
            }
            for kind in KINDS {
                let mut run = e.clone();
                run.controller.kind = kind;
                if kind == ControllerKind::Oaca {
                    run.controller.margin = MARGIN;
                }
                all.push(Planned {
                    robot,
                    case: case.clone(),
                    experiment: run,
                });
            }
        }
    }
    Ok(all)
}

/// Upper limits 20% of the reference's span below its highest waypoint, on the joints
/// where that stays clear of the start (the arm must start inside its limits); the rest
/// are left a radian clear of the reference.
fn beyond_limits(exp: &Experiment) -> LimitSource<Vec<[f64; 2]>> {
    let TrajectoryConfig::Waypoints {
        points: Some(points),
        ..
    } = &exp.trajectory
    else {
        return LimitSource::None;
    };
    let n = points[0].len() - 1;
    let error = Experiment::expand(&exp.initial.error, n);
    let limits = (0..n)
        .map(|j| {
            let values = points.iter().map(|p| p[j + 1]);
            let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let start = points[0][j + 1];
            let clear = start.max(start - error[j]) + 0.02;
            let upper = (hi - 0.2 * (hi - lo)).max(clear);
            let upper = if upper < hi { upper } else { hi + 1.0 };
            [lo - 1.0, upper]
        })
        .collect();
    LimitSource::Values(limits)
}

fn worst(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, &x| m.max(x))
}

/// The goals, checked on the runs: `(goal, met, what was seen)`.
fn goals(runs: &[(&Planned, &RunOutput)]) -> Vec<(String, bool, String)> {
    let oaca = |exact: bool| {
        runs.iter()
            .filter(move |(p, r)| {
                p.case.exact_model() == exact
                    && r.experiment.controller.kind == ControllerKind::Oaca
            })
            .copied()
    };
    let violations: Vec<String> = oaca(true)
        .filter(|(_, r)| r.metrics.position_violation > 0.0 || r.metrics.velocity_violation > 0.0)
        .map(|(p, r)| {
            format!(
                "{} {}: {} rad, {} rad/s",
                p.robot,
                p.case.name(),
                f(r.metrics.position_violation),
                f(r.metrics.velocity_violation)
            )
        })
        .collect();
    let crossings: Vec<String> = oaca(true)
        .filter(|(_, r)| {
            worst(&r.metrics.joint.overshoot).max(worst(&r.metrics.joint.growth)) > FLOOR
        })
        .map(|(p, r)| {
            format!(
                "{} {}: overshoot {} rad, growth {} rad",
                p.robot,
                p.case.name(),
                f(worst(&r.metrics.joint.overshoot)),
                f(worst(&r.metrics.joint.growth))
            )
        })
        .collect();
    let mut worse = Vec::new();
    for (p, o) in oaca(false) {
        let pd = runs.iter().find(|(q, r)| {
            q.robot == p.robot
                && q.case == p.case
                && r.experiment.controller.kind == ControllerKind::Pd
        });
        if let Some((_, pd)) = pd {
            for (j, (a, b)) in o
                .metrics
                .joint
                .overshoot
                .iter()
                .zip(&pd.metrics.joint.overshoot)
                .enumerate()
            {
                if *a > b + FLOOR {
                    worse.push(format!(
                        "{} {} joint {}: {} against {} rad",
                        p.robot,
                        p.case.name(),
                        j + 1,
                        f(*a),
                        f(*b)
                    ));
                }
            }
        }
    }
    let over: Vec<String> = runs
        .iter()
        .filter(|(_, r)| {
            r.experiment.controller.kind == ControllerKind::Oaca
                && r.metrics.command_over_limit > 1.0
        })
        .map(|(p, r)| {
            format!(
                "{} {}: {}",
                p.robot,
                p.case.name(),
                f(r.metrics.command_over_limit)
            )
        })
        .collect();
    let seen = |list: Vec<String>, none: &str| {
        if list.is_empty() {
            none.to_string()
        } else {
            list.join("; ")
        }
    };
    vec![
        (
            "exact model: OACA keeps every position and velocity limit".into(),
            violations.is_empty(),
            seen(violations, "0 violations"),
        ),
        (
            format!(
                "exact model: no OACA target crossing or growth beyond the floor ({FLOOR:e} rad)"
            ),
            crossings.is_empty(),
            seen(crossings, "none"),
        ),
        (
            format!(
                "model error, margin {MARGIN}: OACA's overshoot ≤ PD's + the floor on every joint"
            ),
            worse.is_empty(),
            seen(worse, "met on every joint"),
        ),
        (
            "OACA's commanded torque never above the limit".into(),
            over.is_empty(),
            seen(over, "largest |τ_cmd|/τ_max ≤ 1 in every run"),
        ),
    ]
}

/// The section of the report.
pub fn report(d: &mut Document, planned: &[Planned], results: &[RunOutput]) {
    let runs: Vec<(&Planned, &RunOutput)> = planned.iter().zip(results).collect();
    d.h(1, "Beyond the paper: limits and model error");
    d.p(format!(
        "The paper applies no torque limits and leaves payload and model error to future work. These runs add them, on three arms: the two-link arm on the Fig. 10 reference (α = 40), the UR5 and the Panda on joint steps with a jump just ahead of the arm (α = 30). Every run has the robot's limits in `[limits]`: the URDF's for the UR5 (150/150/150/28/28/28 N m, 3.15/3.2 rad/s) and the Panda (87/12 N m, 2.175/2.61 rad/s), none for the two-link arm, as in the paper. OACA keeps them itself (docs/guarantee.md §11) with a margin of {MARGIN}; PD and `ij-pid` are only clipped by the plant, as industrial drives are. The cases: the nominal limits; torque limits at {} of PD's peak command (never below {GRAVITY_FLOOR}× the postures' gravity torque, below which no controller holds the arm); upper position limits inside the reference's range, so that the reference goes beyond them and is clamped; an unknown payload at the tool (20 / 5 / 3 kg); every mass and inertia scaled by {}.",
        TORQUE_SHARES.iter().map(|s| format!("{:.0}%", 100.0 * s)).collect::<Vec<_>>().join(" and "),
        MASS_SCALES.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(" and "),
    ));
    let find = |robot: &str, case: &Case, kind: ControllerKind| {
        runs.iter()
            .find(|(p, r)| {
                p.robot == robot && p.case == *case && r.experiment.controller.kind == kind
            })
            .map(|(_, r)| &r.metrics)
    };
    if let (Some(o), Some(p)) = (
        find("ur5", &Case::Nominal, ControllerKind::Oaca),
        find("ur5", &Case::Nominal, ControllerKind::Pd),
    ) {
        let mean = |m: &oaca_lab::metrics::RunMetrics| {
            m.joint.mae.iter().sum::<f64>() / m.joint.mae.len() as f64
        };
        d.p(format!(
            "**What the UR5's own limits change.** On its joint steps PD asks for {} N m on the shoulder pan joint, {:.1}× its 150 N m limit, and the plant clips it. Clipped, PD overshoots by {} rad and exceeds a speed limit by {} rad/s. OACA stays within every limit (largest |τ_cmd|/τ_max {}), with no crossing beyond {} rad. The price is time: its mean MAE is {} rad against PD's {} rad.",
            f(p.peak_command[0]), p.command_over_limit, f(worst(&p.joint.overshoot)), f(p.velocity_violation),
            f(o.command_over_limit), f(worst(&o.joint.overshoot)), f(mean(o)), f(mean(p)),
        ));
    }
    d.h(2, "Goals");
    d.table(
        &["goal", "met", "seen"],
        goals(&runs)
            .into_iter()
            .map(|(g, met, seen)| vec![g, if met { "yes" } else { "**no**" }.into(), seen])
            .collect(),
    );
    for robot in ROBOTS.map(|a| a.name) {
        d.h(2, robot);
        let rows = runs
            .iter()
            .filter(|(p, _)| p.robot == robot)
            .map(|(p, r)| {
                let m = &r.metrics;
                let within = m
                    .joint
                    .time_within
                    .iter()
                    .try_fold(0.0_f64, |a, t| t.map(|t| a.max(t)));
                vec![
                    p.case.name(),
                    r.experiment.controller.kind.name().to_string(),
                    f(worst(&m.joint.overshoot)),
                    f(worst(&m.joint.growth)),
                    format!("{} / {}", f(m.position_violation), f(m.velocity_violation)),
                    f(m.command_over_limit),
                    f(m.joint.mae.iter().sum::<f64>() / m.joint.mae.len() as f64),
                    within.map(|t| format!("{t:.3}")).unwrap_or("never".into()),
                    f(m.reference_beyond),
                    r.stop.as_ref().map(|e| e.to_string()).unwrap_or_default(),
                ]
            })
            .collect();
        d.table(
            &[
                "case",
                "controller",
                "overshoot (rad)",
                "growth (rad)",
                "violation pos / vel (rad, rad/s)",
                "peak τ_cmd / τ_max",
                "mean MAE (rad)",
                "to 1e-3 rad (s)",
                "reference clamped by (rad)",
                "stopped",
            ],
            rows,
        );
    }
    d.p(format!("Overshoot and growth are the worst joint's, after each stretch of the reference starts (growth: the largest rise of |e| after the error first heads for zero). Violations are the largest distance beyond a position or velocity limit at any integration step. Peak τ_cmd / τ_max is the controller's command before the plant clips it (0: no torque limit). *To 1e-3 rad* is the longest any step took to bring every joint within {} rad for good (never: some step did not). Each run's samples, with `tau` (applied) and `tau_cmd` (commanded), are in `runs/`.", oaca_lab::metrics::WITHIN));
}
