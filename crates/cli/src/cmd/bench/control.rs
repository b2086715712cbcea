//! `oaca bench control`: one control period of a robot as `oaca run` builds it, OACA's
//! computed-torque update and the plant at its default substeps, and whole runs; median
//! over rounds.

use crate::args::{robot_flag_error, BenchControlArgs};
use crate::timing::{per_call, rounds, Pick};
use anyhow::{bail, Context};
use oaca_controller::{Input, Kind, Output, Space};
use oaca_lab::config::{
    ControllerConfig, Experiment, InitialConfig, LimitSource, LimitsConfig, PlantConfig,
    RobotConfig, TrajectoryConfig,
};
use oaca_lab::error::ConfigError;
use oaca_lab::robot::LoadedRobot;
use oaca_lab::setup::Setup;
use oaca_sim::trajectory::Interpolation;
use oaca_sim::DEFAULT_SUBSTEPS;
use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

/// OACA's gain and the control period timed.
const ALPHA: f64 = 40.0;
const PERIOD: f64 = 1e-3;

/// Simulated time of the whole runs timed beside the period (s).
const RUN_DURATION: f64 = 5.0;

pub fn run(args: &BenchControlArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    if args.calls == 0 || args.runs == 0 || args.rounds == 0 {
        bail!("--calls, --runs and --rounds must be positive");
    }
    let robot = args.robot.config(None);
    let arm = args.robot.load(None)?;
    let exp = experiment(&robot, &arm, args.limits).map_err(robot_flag_error)?;
    let r = time(&exp, args.calls, args.runs, args.rounds)?;
    let kept = args.limits && {
        let l = arm.limits(&exp.limits).map_err(robot_flag_error)?;
        l.has_torque() || l.has_motion()
    };
    let limits = match (args.limits, kept) {
        (false, _) => "no limits",
        (true, true) => "the URDF's limits (ComputedTorque::with_limits)",
        (true, false) => "no limits (the robot has none)",
    };
    writeln!(
        out,
        "{}: {} joints, joint-space OACA alpha = {ALPHA}, h = {} ms, {limits}; {} calls per round, median of {} rounds",
        args.robot.name(),
        arm.model().dof(),
        PERIOD * 1e3,
        args.calls,
        args.rounds
    )?;
    writeln!(
        out,
        "controller update          {:>8.3} us",
        r.controller_us
    )?;
    writeln!(
        out,
        "update, floor planned      {:>8.3} us ({:.2}x the update; plan_floor: two forward dynamics more)",
        r.floor_us,
        r.floor_us / r.controller_us
    )?;
    writeln!(
        out,
        "plant, {} RK4 substep{}      {:>8.3} us (the default)",
        r.substeps,
        if r.substeps == 1 { " " } else { "s" },
        r.plant_us
    )?;
    writeln!(out, "period (update + plant)    {:>8.3} us", r.period_us)?;
    writeln!(
        out,
        "whole {RUN_DURATION} s run, per period {:>8.3} us (Setup::run: reference, record, limit watch, metrics; {} runs per round)",
        r.run_period_us,
        args.runs
    )?;
    writeln!(
        out,
        "{}",
        serde_json::json!({
            "controller_us": r.controller_us,
            "floor_us": r.floor_us,
            "plant_us": r.plant_us,
            "period_us": r.period_us,
            "substeps": r.substeps,
        })
    )?;
    Ok(())
}

/// Median times, in microseconds.
struct Times {
    /// OACA's joint-space computed-torque update.
    controller_us: f64,
    /// The same with the arm's floor planned for (`plan_floor`).
    floor_us: f64,
    /// The plant over one period: `substeps` RK4 steps.
    plant_us: f64,
    /// Both, as one period of the closed loop.
    period_us: f64,
    substeps: usize,
    /// A whole run of [`RUN_DURATION`] s through `Setup::run` (reference, recording,
    /// limit watch and metrics included), per period.
    run_period_us: f64,
}

/// The experiment timed: joint-space OACA at [`ALPHA`] holding a posture just ahead of the
/// arm, which starts moving towards it (mid-approach), with the robot's own limits for the
/// controller and the plant if `limits` (none otherwise), and the default substeps.
fn experiment(
    robot: &RobotConfig,
    arm: &LoadedRobot,
    limits: bool,
) -> Result<Experiment, ConfigError> {
    let n = arm.model().dof();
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
            kind: Kind::Oaca,
            space: Space::Joint,
            alpha: ALPHA,
            accel_bound: None,
            position_tolerance: 1e-6,
            margin: 0.0,
            disturbance: None,
            plan_floor: false,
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

/// Times `exp`: the controller's update, the plant's period and both, each `calls` times
/// from the same state, and `runs` whole runs, per round, median of `count` rounds after a
/// warm-up.
fn time(exp: &Experiment, calls: usize, runs: usize, count: usize) -> anyhow::Result<Times> {
    let Setup {
        mut controller,
        mut plant,
        start,
        ..
    } = Setup::try_from(exp).map_err(robot_flag_error)?;
    let substeps = plant.substeps(PERIOD).context("period")?;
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
    let mut floored = {
        let mut exp = exp.clone();
        exp.controller.plan_floor = true;
        Setup::try_from(&exp).map_err(robot_flag_error)?.controller
    };
    let mut out = Output::for_controller(controller.as_ref());
    // Checked once: the loops below cannot fail.
    controller.update(&input, &mut out).context("experiment")?;
    floored.update(&input, &mut out).context("experiment")?;
    let tau = out.tau.clone();
    let mut state = start.clone();
    plant.step(&mut state, &tau).context("experiment")?;
    let periods = (RUN_DURATION / PERIOD).round();
    let [controller_us, floor_us, plant_us, period_us, run_period_us] =
        rounds(count, true, Pick::Median, |round| {
            let calls = round.share(calls);
            let c = per_call(calls, 1, |_| {
                let _ = controller.update(black_box(&input), &mut out);
            });
            let f = per_call(calls, 1, |_| {
                let _ = floored.update(black_box(&input), &mut out);
            });
            let p = per_call(calls, 1, |_| {
                state.clone_from(&start);
                for _ in 0..substeps {
                    let _ = plant.step(&mut state, black_box(&tau));
                }
            });
            let b = per_call(calls, 1, |_| {
                let _ = controller.update(black_box(&input), &mut out);
                state.clone_from(&start);
                for _ in 0..substeps {
                    let _ = plant.step(&mut state, &out.tau);
                }
            });
            let runs = round.share(runs);
            let mut seconds = 0.0;
            for _ in 0..runs {
                // Built outside the clock: a run's cost is its simulation and metrics.
                let setup = Setup::try_from(exp)?;
                let t = Instant::now();
                let result = black_box(setup.run()?);
                seconds += t.elapsed().as_secs_f64();
                if let Some(stop) = result.halt {
                    bail!("experiment: {stop}");
                }
            }
            Ok([c, f, p, b, seconds * 1e6 / (runs as f64 * periods)])
        })?;
    Ok(Times {
        controller_us,
        floor_us,
        plant_us,
        period_us,
        substeps,
        run_period_us,
    })
}
