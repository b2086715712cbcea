//! Past the paper: what a real arm adds. Torque, position and velocity limits, and a plant
//! the model does not know, on the two-link arm, the UR5 and the Panda, with OACA,
//! computed-torque PD and the independent-joint PID.

use super::parse;
use crate::config::{Experiment, LimitSource, TrajectoryConfig};
use crate::error::ConfigError;
use crate::run::{posture_gravity, run as run_one, RunOutput};
use oaca_controller::Kind;
use oaca_dynamics::robots::{PANDA_URDF, UR5_URDF};
use rayon::prelude::*;

/// One arm of the study.
pub struct StudyArm {
    pub name: &'static str,
    /// Its config: steps with a jump just ahead of the arm (Fig. 10 for the two-link arm).
    pub config: &'static str,
    /// The URDF the config names, carried by the program so that it runs from anywhere.
    pub urdf: Option<&'static str>,
    /// The payload it carries without knowing (kg).
    pub payload: f64,
}

pub const ROBOTS: [StudyArm; 3] = [
    StudyArm {
        name: "two-link",
        config: super::FIG10,
        urdf: None,
        payload: 20.0,
    },
    StudyArm {
        name: "ur5",
        config: include_str!("../../paper/ur5_joint_steps.toml"),
        urdf: Some(UR5_URDF),
        payload: 5.0,
    },
    StudyArm {
        name: "panda",
        config: include_str!("../../paper/panda_joint_steps.toml"),
        urdf: Some(PANDA_URDF),
        payload: 3.0,
    },
];

pub const KINDS: [Kind; 3] = [Kind::Oaca, Kind::Pd, Kind::IjPid];

/// OACA's stated margin in every run here: a plant that brakes up to 20% less than asked,
/// or torque limits that fall by up to 20% along a stop, still stop in time.
pub const MARGIN: f64 = 0.2;

/// The arm's crossing floor with the exact model (rad): the held torque's residual while
/// the dynamics change within a period. §10 of docs/guarantee.md stated it before its
/// jump-ahead and edge kinds of run (now 6e-5 there); the paper's runs still meet it.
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

fn base(arm: &StudyArm) -> Result<Experiment, ConfigError> {
    let mut e = parse(arm.config)?;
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
            e.controller.kind = Kind::Pd;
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
                Case::BeyondLimits => e.limits.position = Some(limits_inside_reference(&e)),
                Case::Payload => e.plant.payload = arm.payload,
                Case::Mass(s) => e.plant.mass_scale = Some(s),
            }
            for kind in KINDS {
                let mut run = e.clone();
                run.controller.kind = kind;
                if kind == Kind::Oaca {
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
fn limits_inside_reference(exp: &Experiment) -> LimitSource<Vec<[f64; 2]>> {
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

/// Runs the study: PD's calibration runs first, for the torque-limited cases, then every
/// planned run, each on its own core.
pub fn run() -> Result<Vec<(Planned, RunOutput)>, ConfigError> {
    let calibration = calibration()?
        .par_iter()
        .map(run_one)
        .collect::<Result<Vec<_>, _>>()?;
    let peaks: Vec<Vec<f64>> = calibration
        .into_iter()
        .map(|r| r.metrics.peak_command)
        .collect();
    let planned = plan(&peaks)?;
    let runs = planned
        .par_iter()
        .map(|p| run_one(&p.experiment))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(planned.into_iter().zip(runs).collect())
}
