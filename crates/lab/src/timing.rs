//! A timing harness for the CLI's `oaca bench control` command, not part of the lab's API:
//! one control period of a robot as `oaca run` builds it, OACA's computed-torque update and
//! the plant at its default substeps, median over rounds.

use crate::config::{
    ConfigError, ControllerConfig, ControllerKind, Experiment, InitialConfig, LimitSource,
    LimitsConfig, PlantConfig, RobotConfig, TrajectoryConfig,
};
use crate::robot::LoadedRobot;
use crate::setup::Setup;
use oaca_controller::{Input, Output, Space};
use oaca_sim::trajectory::Interpolation;
use oaca_sim::DEFAULT_SUBSTEPS;
use std::hint::black_box;
use std::time::Instant;

/// Calls per round, whole runs per round and rounds of `oaca bench control`.
pub const DEFAULT_CALLS_PER_ROUND: usize = 20_000;
pub const DEFAULT_RUNS_PER_ROUND: usize = 4;
pub const DEFAULT_ROUNDS: usize = 5;

/// OACA's gain and the control period timed.
pub const ALPHA: f64 = 40.0;
pub const PERIOD: f64 = 1e-3;

/// Simulated time of the whole runs timed beside the period (s).
pub const RUN_DURATION: f64 = 5.0;

/// Median times, in microseconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlReport {
    /// OACA's joint-space computed-torque update.
    pub controller_us: f64,
    /// The plant over one period: `substeps` RK4 steps.
    pub plant_us: f64,
    /// Both, as one period of the closed loop.
    pub period_us: f64,
    pub substeps: usize,
    /// A whole run of [`RUN_DURATION`] s through `Setup::run` (reference, recording,
    /// limit watch and metrics included), per period.
    pub run_period_us: f64,
    /// Whether the controller kept the robot's limits (`ComputedTorque::with_limits`).
    pub limits: bool,
}

/// The experiment timed: joint-space OACA at [`ALPHA`] holding a posture just ahead of the
/// arm, which starts moving towards it (mid-approach), with the robot's own limits for the
/// controller and the plant if `limits` (none otherwise), and the default substeps.
pub fn experiment(robot: &RobotConfig, limits: bool) -> Result<Experiment, ConfigError> {
    let arm = LoadedRobot::load(robot)?;
    let model = arm.model();
    let n = model.dof();
    let ranges = arm.limits(&LimitsConfig::default())?;
    let (mut q0, mut target, mut dq0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for i in 0..n {
        let (lo, hi) = (ranges.lower[i], ranges.upper[i]);
        let (mid, width) = match lo.is_finite() && hi.is_finite() {
            true => (0.5 * (lo + hi), hi - lo),
            false => (0.0, 4.0),
        };
        // A posture off the middle of each range, a target a little ahead, and a rate that
        // heads for it at ten times the error (PD's side of OACA's boundary at α = 40).
        let offset = (0.05_f64).min(0.25 * width);
        q0[i] = mid + 0.2 * width * ((i + 1) as f64).sin() * 0.5;
        target[i] = q0[i] + offset;
        dq0[i] = 10.0 * offset;
    }
    let mut point = vec![0.0];
    point.extend(&target);
    Ok(Experiment {
        name: "bench-control".into(),
        duration: RUN_DURATION,
        period: PERIOD,
        substeps: DEFAULT_SUBSTEPS,
        robot: robot.clone(),
        plant: PlantConfig::default(),
        limits: match limits {
            true => LimitsConfig::default(),
            false => LimitsConfig {
                torque: Some(LimitSource::None),
                position: Some(LimitSource::None),
                velocity: Some(LimitSource::None),
            },
        },
        controller: ControllerConfig {
            kind: ControllerKind::Oaca,
            space: Space::Joint,
            alpha: ALPHA,
            accel_bound: None,
            position_tolerance: 1e-6,
            margin: 0.0,
            damping: None,
        },
        trajectory: TrajectoryConfig::Waypoints {
            space: Space::Joint,
            interpolation: Interpolation::Hold,
            points: Some(vec![point]),
            file: None,
            scale: 1.0,
        },
        initial: InitialConfig {
            q: Some(q0),
            dq: Some(dq0),
            ..InitialConfig::default()
        },
        output: None,
    })
}

/// Microseconds per call of `op` over `calls` calls.
fn time_calls(calls: usize, mut op: impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..calls {
        op();
    }
    start.elapsed().as_secs_f64() * 1e6 / calls as f64
}

/// Times [`experiment`]: the controller's update, the plant's period and both, each
/// `calls_per_round` times from the same state, and `runs_per_round` whole runs, for
/// `rounds` rounds (interleaved, after a warm-up), median per call.
pub fn bench(
    robot: &RobotConfig,
    limits: bool,
    calls_per_round: usize,
    runs_per_round: usize,
    rounds: usize,
) -> Result<ControlReport, ConfigError> {
    let (calls, runs, rounds) = (calls_per_round.max(1), runs_per_round.max(1), rounds.max(1));
    let exp = experiment(robot, limits)?;
    let Setup {
        mut controller,
        mut plant,
        start,
        ..
    } = Setup::try_from(&exp)?;
    let kept = limits && {
        let l = LoadedRobot::load(robot)?.limits(&exp.limits)?;
        l.has_torque() || l.has_motion()
    };
    let substeps = plant
        .substeps(PERIOD)
        .map_err(|e| ConfigError::new("period", e.to_string()))?;
    let TrajectoryConfig::Waypoints {
        points: Some(points),
        ..
    } = &exp.trajectory
    else {
        unreachable!("the experiment holds one posture")
    };
    let target = &points[0][1..];
    let zero = vec![0.0; target.len()];
    let input = Input {
        q: &start.q,
        dq: &start.dq,
        ref_pos: target,
        ref_vel: &zero,
        ref_acc: &zero,
    };
    let mut out = Output::for_controller(controller.as_ref());
    let bad = |e: &dyn std::fmt::Display| ConfigError::new("experiment", e.to_string());
    // Checked once: the loops below cannot fail.
    controller.update(&input, &mut out).map_err(|e| bad(&e))?;
    let tau = out.tau.clone();
    let mut state = start.clone();
    plant.step(&mut state, &tau).map_err(|e| bad(&e))?;
    let mut round = |calls: usize, runs: usize| -> Result<[f64; 4], ConfigError> {
        let c = time_calls(calls, || {
            let _ = controller.update(black_box(&input), &mut out);
        });
        let p = time_calls(calls, || {
            state.clone_from(&start);
            for _ in 0..substeps {
                let _ = plant.step(&mut state, black_box(&tau));
            }
        });
        let b = time_calls(calls, || {
            let _ = controller.update(black_box(&input), &mut out);
            state.clone_from(&start);
            for _ in 0..substeps {
                let _ = plant.step(&mut state, &out.tau);
            }
        });
        let mut run = 0.0;
        for _ in 0..runs {
            // Built outside the clock: a run's cost is its simulation and metrics.
            let setup = Setup::try_from(&exp)?;
            let t = Instant::now();
            let result = black_box(setup.run()?);
            run += t.elapsed().as_secs_f64();
            if let Some(stop) = result.halt {
                return Err(bad(&stop));
            }
        }
        let periods = (RUN_DURATION / PERIOD).round();
        Ok([c, p, b, run * 1e6 / (runs as f64 * periods)])
    };
    round((calls / 10).max(1), 1)?; // warm-up
    let mut samples: [Vec<f64>; 4] = Default::default();
    for _ in 0..rounds {
        for (s, t) in samples.iter_mut().zip(round(calls, runs)?) {
            s.push(t);
        }
    }
    let [c, p, b, r] = samples.map(oaca_dynamics::timing::median);
    Ok(ControlReport {
        controller_us: c,
        plant_us: p,
        period_us: b,
        substeps,
        run_period_us: r,
        limits: kept,
    })
}
