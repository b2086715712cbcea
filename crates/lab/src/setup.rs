//! An [`Experiment`] converted, once, into what runs: the robot loaded, every list checked
//! against it, the limits resolved, and the reference, start, controller and plant built.
//! The runner receives only values that are already valid.

use crate::config::{ControllerConfig, Experiment};
use crate::controller::posture_for;
use crate::error::{ConfigError, KeyPath};
use crate::initial::initial_state;
use crate::reference::reference;
use crate::robot::RobotCache;
use oaca_controller::{Controller, Count, Field, Limits, ParamsError, Problem, Space};
use oaca_robot::{Elbow, Robot, TwoLinkArm};
use oaca_sim::{Plant, Record, SimOptions, State, Trajectory};

/// The elbow branch used for every inverse-kinematics call of the two-link arm.
pub const ELBOW: Elbow = Elbow::Down;

/// One experiment, ready to run.
pub struct Setup {
    pub experiment: Experiment,
    pub controller: Box<dyn Controller>,
    pub plant: Plant<Box<dyn Robot>>,
    pub reference: Box<dyn Trajectory>,
    pub start: State,
    pub options: SimOptions,
    /// The two-link arm's inverse kinematics, for the joint reference of a task-space run.
    pub two_link: Option<TwoLinkArm>,
}

impl TryFrom<&Experiment> for Setup {
    type Error = ConfigError;

    /// Checks the experiment and builds it; the first problem is returned with its field.
    fn try_from(exp: &Experiment) -> Result<Self, ConfigError> {
        Self::with_cache(exp, &RobotCache::default())
    }
}

impl Setup {
    /// As [`TryFrom`], taking the robot from `cache` when it is there.
    pub fn with_cache(exp: &Experiment, cache: &RobotCache) -> Result<Self, ConfigError> {
        exp.validate()?;
        let arm = cache.load(&exp.robot)?;
        let model = arm.model();
        check_sizes(exp, model.dof(), model.task_dim())?;
        let space = exp.controller.space;
        let limits = arm.limits(&exp.limits)?;
        let reference = reference(exp, &arm, model.as_ref(), &limits)?;
        let (q0, dq0) = initial_state(exp, &arm, reference.as_ref())?;
        check_start(&limits, &q0, &dq0, model.joint_names())?;
        // The independent-joint baselines are tuned at the reference posture at t = 0.
        let mut tuning = vec![0.0; model.dof()];
        if space == Space::Joint {
            let (mut v, mut a) = (tuning.clone(), tuning.clone());
            reference.sample(0.0, &mut tuning, &mut v, &mut a);
        }
        let params = exp
            .controller
            .params(exp.period)
            .limits(Some(limits.clone()));
        let posture = posture_for(&params, &arm, &tuning, &q0);
        let controller = params
            .posture(posture)
            .build(model)
            .map_err(|e| controller_error(&exp.controller, e))?;
        // The plant's timestep is the period over the substeps: both name `period`, which
        // is what a too-small value is.
        let timestep = |e: oaca_sim::SetupError| ConfigError::new("period", e.to_string());
        let mut plant = Plant::new(arm.plant(&exp.plant)?, exp.period / exp.substeps as f64)
            .map_err(timestep)?;
        plant.substeps(exp.period).map_err(timestep)?;
        if let Some(d) = &exp.plant.damping {
            plant = plant
                .with_damping(d)
                .map_err(|e| ConfigError::new("plant.damping", e.to_string()))?;
        }
        let start = plant
            .state(&q0, &dq0)
            .map_err(|e| ConfigError::new("initial", e.to_string()))?;
        Ok(Setup {
            experiment: exp.clone(),
            controller,
            plant,
            reference,
            start,
            options: SimOptions {
                duration: exp.duration,
                limits: Some(limits),
            },
            two_link: (space == Space::Task).then(|| arm.two_link()).flatten(),
        })
    }
}

/// A controller's error at its config key. The posture a run builds its controller around
/// is not a key of its own: it is the reference at t = 0 for the independent-joint
/// baselines, and the start for a redundant arm's task space. A joint without inertia there
/// is the robot's, not the posture's: the controller cannot be tuned for it.
fn controller_error(c: &ControllerConfig, e: ParamsError) -> ConfigError {
    if e.field != Field::Posture {
        return e.into();
    }
    if matches!(e.problem, Problem::NoInertia { .. }) {
        return ConfigError::new("controller", e.problem);
    }
    let mut path = if c.kind.is_model_based() {
        KeyPath::from("initial.q")
    } else {
        KeyPath::from("trajectory")
    };
    if let Some(i) = e.index {
        path = path.index(i);
    }
    ConfigError { path, ..e.into() }
}

/// The length of every per-joint and per-axis list, and the size of the record.
fn check_sizes(exp: &Experiment, dof: usize, task_dim: usize) -> Result<(), ConfigError> {
    let dim = |space: Space| match space {
        Space::Joint => dof,
        Space::Task => task_dim,
    };
    let axes = dim(exp.controller.space);
    oaca_sim::samples(exp.duration, exp.period, Record::width(dof, task_dim, axes))
        .map_err(|e| ConfigError::new("period", e.to_string()))?;
    if let Some(v) = &exp.plant.damping {
        per_axis("plant.damping", v, dof, false)?;
    }
    exp.limits.check_sizes(dof)?;
    if let Some(b) = &exp.controller.accel_bound {
        per_axis("controller.accel_bound", b, axes, true)?;
    }
    if let Some(d) = &exp.controller.disturbance {
        per_axis("controller.disturbance", &d.0, axes, true)?;
    }
    per_axis("initial.error", &exp.initial.error, axes, true)?;
    per_axis("initial.error_rate", &exp.initial.error_rate, axes, true)?;
    if let Some(q) = &exp.initial.q {
        per_axis("initial.q", q, dof, false)?;
    }
    if let Some(dq) = &exp.initial.dq {
        per_axis("initial.dq", dq, dof, false)?;
    }
    Ok(())
}

/// `values` has one value per axis of `axes`, or one for all if `one_for_all`.
pub(crate) fn per_axis(
    field: &str,
    values: &[f64],
    axes: usize,
    one_for_all: bool,
) -> Result<(), ConfigError> {
    let got = values.len();
    if got == axes || (one_for_all && got == 1) {
        return Ok(());
    }
    let expected = if one_for_all {
        Count::OneOr(axes)
    } else {
        Count::Exactly(axes)
    };
    Err(ConfigError::length(field, expected, got))
}

/// A run must start within its limits, or none of them means anything.
fn check_start(
    limits: &Limits,
    q0: &[f64],
    dq0: &[f64],
    names: &[String],
) -> Result<(), ConfigError> {
    for i in 0..q0.len() {
        if !(limits.lower[i]..=limits.upper[i]).contains(&q0[i]) {
            return Err(ConfigError::new(
                "initial",
                format!(
                    "joint {} starts at {}, outside its position limits [{}, {}] (limits.position)",
                    names[i], q0[i], limits.lower[i], limits.upper[i]
                ),
            ));
        }
        if dq0[i].abs() > limits.velocity[i] {
            return Err(ConfigError::new(
                "initial",
                format!(
                    "joint {} starts at {} /s, beyond its velocity limit {} (limits.velocity); a reference that starts moving starts the arm at its rate",
                    names[i], dq0[i], limits.velocity[i]
                ),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::ControllerSpec;
    use crate::output::Summary;
    use crate::robot::LoadedRobot;
    use oaca_control::Law;
    use oaca_controller::{Input, Output};
    use std::path::Path;

    /// A step of both joints of the two-link arm, held from t = 0.
    fn step(kind: &str, extra: &str) -> Experiment {
        let text = format!(
            r#"
name = "step"
duration = 0.3
period = 2e-3
substeps = 5
[controller]
kind = "{kind}"
alpha = 20.0
[trajectory]
kind = "waypoints"
interpolation = "hold"
points = [[0.0, 0.4, 0.9]]
[initial]
error = [0.1, -0.05]
{extra}
"#
        );
        Experiment::from_toml(&text, Path::new(".")).unwrap()
    }

    #[test]
    fn the_conversion_gives_the_period_once_to_controller_and_plant() {
        let setup = Setup::try_from(&step("oaca", "")).unwrap();
        assert_eq!(setup.controller.period(), 2e-3);
        assert_eq!(setup.plant.timestep(), 2e-3 / 5.0);
        assert_eq!(setup.plant.substeps(2e-3), Ok(5));
        assert_eq!(setup.start.q, vec![0.4 - 0.1, 0.9 + 0.05]);
        assert!(setup.two_link.is_none(), "a joint-space run needs no IK");
    }

    #[test]
    fn the_runner_records_every_sample_and_the_law_each_controller_ran() {
        for (kind, law) in [
            ("oaca", None),
            ("ij-pd", Some(Law::Pd)),
            ("ij-pid", Some(Law::Pid)),
        ] {
            let out = Setup::try_from(&step(kind, "")).unwrap().run().unwrap();
            assert!(out.halt.is_none(), "{kind}: {:?}", out.halt);
            assert_eq!(
                out.record.len(),
                151,
                "{kind}: round(0.3 / 2e-3) + 1 samples"
            );
            assert_eq!(out.record.t[150], 150.0 * 2e-3);
            if let Some(law) = law {
                assert!(out.record.laws.iter().all(|&l| l == law), "{kind}");
                assert_eq!(out.metrics.share(law), 1.0, "{kind}");
            }
            let summary = Summary::of(&out);
            assert_eq!(summary.law_share.len(), Law::ALL.len());
            assert_eq!(summary.samples, 151);
            assert_eq!(summary.verdict, "within limits");
        }
    }

    #[test]
    fn a_start_outside_the_limits_is_refused_before_anything_runs() {
        let exp = step("oaca", "[limits]\nposition = [[0.35, 1.0], [0.0, 1.0]]");
        let e = Setup::try_from(&exp).err().expect("q1 starts at 0.3");
        assert_eq!(e.path, "initial");
        assert!(e.message().contains("outside its position limits"), "{e}");
    }

    #[test]
    fn a_diverging_run_keeps_its_samples_and_says_why() {
        // α h = 1.6 is a stable sampled PD on the model, but on a plant five times lighter
        // the same torque is five times the acceleration, and the loop diverges.
        let mut exp = step("pd", "[plant]\nmass_scale = 0.2");
        exp.controller.alpha = 800.0;
        exp.duration = 5.0;
        let out = run_or_stop(&exp);
        let halt = out.halt.as_ref().expect("the run diverges");
        assert!(matches!(halt, oaca_sim::Halt::Diverged { .. }), "{halt}");
        assert!(out.record.len() > 1 && out.record.len() < 2501);
        assert!(Summary::of(&out).stopped.unwrap().contains("diverged"));
    }

    #[test]
    fn a_controller_spec_builds_the_controller_a_config_runs() {
        let spec = |text: &str| ControllerSpec::from_table(toml::from_str(text).unwrap());
        let exp = step("oaca", "");
        let arm = LoadedRobot::load(&exp.robot).unwrap();
        let mut alone = spec("period = 2e-3\n[controller]\nkind = \"oaca\"\nalpha = 20.0")
            .unwrap()
            .build(&arm, None)
            .unwrap();
        let mut within = Setup::try_from(&exp).unwrap().controller;
        let input = Input {
            q: &[0.3, 0.95],
            dq: &[1.5, -0.2],
            ref_pos: &[0.4, 0.9],
            ref_vel: &[0.0; 2],
            ref_acc: &[0.0; 2],
        };
        let (mut a, mut b) = (
            Output::for_controller(alone.as_ref()),
            Output::for_controller(within.as_ref()),
        );
        alone.update(&input, &mut a).unwrap();
        within.update(&input, &mut b).unwrap();
        assert_eq!(a, b);
        assert!(a.laws.contains(&Law::Cea), "{a:?}");

        // Its checks are a config's, and name the key.
        let error = |text: &str, posture: Option<&[f64]>| {
            spec(text)
                .and_then(|s| s.build(&arm, posture))
                .err()
                .unwrap()
        };
        let base = "period = 2e-3\n[controller]\nalpha = 20.0\n";
        let e = error(&format!("{base}kind = \"oaca\"\ngain = 1.0"), None);
        assert_eq!(e.path, "controller.gain");
        let e = error(
            &format!("{base}kind = \"oaca\"\n[limits]\ntorque = \"urdf\""),
            None,
        );
        assert_eq!(e.path, "limits.torque");
        let e = error(&format!("{base}kind = \"ij-pd\""), None);
        assert_eq!(e.path, "posture");
        let e = error(&format!("{base}kind = \"ij-pd\""), Some(&[0.0, f64::NAN]));
        assert_eq!(e.path, "posture[1]");
    }

    fn run_or_stop(exp: &Experiment) -> crate::run::RunOutput {
        Setup::try_from(exp).unwrap().run().unwrap()
    }
}
