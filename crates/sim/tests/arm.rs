//! The simulator and controllers on the closed-form two-link arm.

use oaca_control::{critically_damped_error, Law, Oaca};
use oaca_controller::{
    ComputedTorque, ControlError, Controller, ErrorLaw, IndependentJoint, Input, LengthError,
    Limits, Output, Signal, Space,
};
use oaca_robot::{Elbow, TwoLinkArm, TwoLinkParams};
use oaca_sim::trajectory::{Ellipse, Interpolation, TwoLinkJointPath, Waypoints};
use oaca_sim::{simulate, Halt, Plant, Run, SetupError, SimOptions, State, Trajectory};
use proptest::prelude::*;

/// Runs `ctl` on the arm for `duration` with 4 RK4 steps per control period.
fn run(
    arm: &TwoLinkArm,
    ctl: &mut dyn Controller,
    reference: &dyn Trajectory,
    q0: &[f64],
    dq0: &[f64],
    duration: f64,
) -> Result<Run, SetupError> {
    let mut plant = Plant::new(arm.clone(), ctl.period() / 4.0)?;
    let start = plant.state(q0, dq0)?;
    let opts = SimOptions {
        duration,
        limits: None,
    };
    simulate(&mut plant, ctl, reference, &start, &opts)
}

/// The article's tip circle: radius 0.5 m around (1.0, 0.5) m, one lap per `period`.
fn article_circle(period: f64) -> Ellipse {
    Ellipse {
        center: vec![1.0, 0.5],
        u: vec![0.5, 0.0],
        v: vec![0.0, 0.5],
        period,
        phase: 0.0,
    }
}

fn hold(point: [f64; 2]) -> Waypoints {
    Waypoints::new(vec![0.0], point.to_vec(), 2, Interpolation::Hold).unwrap()
}

/// Computed torque with the critically damped PD at the period `h`.
fn pd(arm: TwoLinkArm, alpha: f64, h: f64) -> ComputedTorque<TwoLinkArm> {
    ComputedTorque::new("pd", arm, Space::Joint, ErrorLaw::Pd { alpha }, h).unwrap()
}

fn oaca(alpha: f64, h: f64, axes: usize) -> ErrorLaw {
    ErrorLaw::oaca(vec![Oaca::new(alpha, h).unwrap(); axes])
}

#[test]
fn energy_is_conserved_without_torque() {
    for g in [0.0, 9.81] {
        let arm = TwoLinkArm::new(TwoLinkParams {
            g,
            ..Default::default()
        });
        let mut plant = Plant::new(arm.clone(), 1e-3).unwrap();
        let mut state = State {
            q: vec![0.5, 1.0],
            dq: vec![1.0, -2.0],
        };
        let e0 = arm.energy(&state.q, &state.dq);
        let mut worst = 0.0_f64;
        for _ in 0..10_000 {
            plant.step(&mut state, &[0.0, 0.0]).unwrap();
            worst = worst.max((arm.energy(&state.q, &state.dq) - e0).abs() / e0.abs());
        }
        assert!(worst < 1e-8, "g = {g}: relative energy drift {worst:e}");
    }
}

#[test]
fn computed_torque_pd_follows_the_closed_form_error() {
    // With the exact model the joint errors obey ë = -α ė - α²/4 e, so each joint follows
    // e(t) = (e0 + (ė0 + α e0/2) t) e^(-αt/2), up to the sampling of the held torque.
    let (alpha, h, e0, de0) = (10.0, 1e-4, 1.0, 0.1);
    let arm = TwoLinkArm::default();
    let target = [0.4, 0.9];
    let mut ctl = pd(arm.clone(), alpha, h);
    let (q0, dq0) = ([target[0] - e0, target[1] - e0], [-de0, -de0]);
    let Run {
        record: rec,
        halt: failure,
    } = run(&arm, &mut ctl, &hold(target), &q0, &dq0, 2.0).unwrap();
    assert!(failure.is_none());
    let mut worst = 0.0_f64;
    for k in 0..rec.len() {
        let (exact, _) = critically_damped_error(alpha, e0, de0, rec.t[k]);
        for j in 0..2 {
            worst = worst.max((target[j] - rec.q[2 * k + j] - exact).abs());
        }
    }
    assert!(
        worst < 1e-3,
        "largest deviation from the closed form: {worst:e}"
    );
}

#[test]
fn oaca_stops_without_crossing_where_pd_overshoots() {
    // Rushing towards the target: ė0 = -α e0, inside the overshoot region.
    let (alpha, h) = (10.0, 1e-3);
    let arm = TwoLinkArm::default();
    let target = [0.4, 0.9];
    let (q0, dq0) = (
        [target[0] - 0.5, target[1] + 0.5],
        [alpha * 0.5, -alpha * 0.5],
    );
    let mut worst = [0.0_f64; 2];
    for (i, law) in [ErrorLaw::Pd { alpha }, oaca(alpha, h, 2)]
        .into_iter()
        .enumerate()
    {
        let mut ctl = ComputedTorque::new("c", arm.clone(), Space::Joint, law, h).unwrap();
        let Run { record: rec, .. } = run(&arm, &mut ctl, &hold(target), &q0, &dq0, 3.0).unwrap();
        for k in 0..rec.len() {
            // e0 = (+0.5, -0.5): an excursion past zero is e1 < 0 or e2 > 0.
            let e = [target[0] - rec.q[2 * k], target[1] - rec.q[2 * k + 1]];
            worst[i] = worst[i].max(-e[0]).max(e[1]);
        }
        if i == 1 {
            assert!(rec.laws.contains(&Law::Cea), "OACA never used CEA");
        }
    }
    assert!(
        worst[0] > 0.05,
        "PD should overshoot, crossed by {:e}",
        worst[0]
    );
    assert!(worst[1] < 1e-6, "OACA crossed by {:e}", worst[1]);
}

#[test]
fn task_space_oaca_tracks_the_tip_path() {
    let (alpha, h) = (40.0, 1e-3);
    let arm = TwoLinkArm::default();
    let path = article_circle(5.0);
    let mut ctl =
        ComputedTorque::new("oaca", arm.clone(), Space::Task, oaca(alpha, h, 2), h).unwrap();
    let q0 = arm.inverse_kinematics(1.4, 0.6, Elbow::Down).unwrap();
    let Run {
        record: rec,
        halt: failure,
    } = run(&arm, &mut ctl, &path, &q0, &[0.0, 0.0], 5.0).unwrap();
    assert!(failure.is_none(), "{failure:?}");
    let last = rec.len() - 1;
    for i in 0..2 {
        let err = (rec.x[2 * last + i] - rec.x_ref[2 * last + i]).abs();
        assert!(err < 1e-6, "{err:e}");
    }
}

#[test]
fn a_singular_jacobian_stops_the_run_with_a_named_error() {
    let arm = TwoLinkArm::default();
    let mut ctl =
        ComputedTorque::new("oaca", arm.clone(), Space::Task, oaca(10.0, 1e-3, 2), 1e-3).unwrap();
    // Stretched out: sin θ2 = 0.
    let Run {
        record: rec,
        halt: failure,
    } = run(
        &arm,
        &mut ctl,
        &hold([1.0, 1.0]),
        &[0.0, 0.0],
        &[0.0, 0.0],
        1.0,
    )
    .unwrap();
    let failure = failure.expect("the run should stop");
    assert!(
        matches!(failure, Halt::Control { t: 0.0, .. }) && failure.to_string().contains("singular"),
        "{failure}"
    );
    assert_eq!(rec.len(), 0);
}

#[test]
fn an_unstable_sampling_rate_is_reported_as_divergence() {
    // α h = 3 > 2: the sampled PD loop is unstable (`docs/paper.md` §5).
    let (alpha, h) = (300.0, 1e-2);
    let arm = TwoLinkArm::default();
    let mut ctl = pd(arm.clone(), alpha, h);
    let Run {
        record: rec,
        halt: failure,
    } = run(
        &arm,
        &mut ctl,
        &hold([0.4, 0.9]),
        &[0.0, 0.0],
        &[0.0, 0.0],
        20.0,
    )
    .unwrap();
    let failure = failure.expect("the run should diverge");
    assert!(matches!(failure, Halt::Diverged { .. }), "{failure}");
    assert!(rec.len() > 1 && rec.t.last().unwrap() < &20.0);
    assert!(rec.q.iter().all(|v| v.is_finite()));
}

#[test]
fn mismatched_reference_is_an_error() {
    let arm = TwoLinkArm::default();
    let mut ctl = pd(arm.clone(), 1.0, 1e-3);
    let one_d = Waypoints::new(vec![0.0], vec![1.0], 1, Interpolation::Hold).unwrap();
    let err = run(&arm, &mut ctl, &one_d, &[0.0, 0.0], &[0.0, 0.0], 1.0).unwrap_err();
    assert!(
        matches!(
            err,
            SetupError::ReferenceAxes {
                reference: 1,
                axes: 2,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn joint_path_from_the_tip_path_reproduces_the_tip() {
    let arm = TwoLinkArm::default();
    let tip = Ellipse {
        center: vec![1.0, 0.5],
        u: vec![0.5, 0.0],
        v: vec![0.0, 0.5],
        period: 10.0,
        phase: 0.3,
    };
    let path = TwoLinkJointPath::new(tip.clone(), arm.clone(), Elbow::Down, 10.0, 0.01).unwrap();
    let (mut q, mut dq, mut ddq) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let (mut x, mut dx, mut ddx) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    for k in 0..100 {
        let t = k as f64 * 0.1;
        path.sample(t, &mut q, &mut dq, &mut ddq);
        tip.sample(t, &mut x, &mut dx, &mut ddx);
        let j = arm.jacobian(&q);
        let v = j * nalgebra::Vector2::from(dq);
        let a = j * nalgebra::Vector2::from(ddq) + arm.jacobian_dot_v(&q, &dq);
        assert!((arm.tip(&q) - nalgebra::Vector2::from(x)).norm() < 1e-12);
        assert!((v - nalgebra::Vector2::from(dx)).norm() < 1e-10);
        assert!((a - nalgebra::Vector2::from(ddx)).norm() < 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn oaca_on_the_exact_arm_never_crosses_on_any_joint(
        alpha in 5.0..200.0_f64,
        magnitude in prop::array::uniform2(0.05..1.5_f64),
        negative in prop::array::uniform2(prop::bool::ANY),
        depth in prop::array::uniform2(-1.0..4.0_f64),
    ) {
        // Errors up to 20/α rad keep the PD's peak joint rate (≈ α e0 / e) under 8 rad/s.
        let magnitude = magnitude.map(|m| m.min(20.0 / alpha).max(0.05));
        let e0 = [0, 1].map(|j| if negative[j] { -magnitude[j] } else { magnitude[j] });
        // ė0 = -depth α e0 / 2 reaches deep into the overshoot region for depth > 1.
        // The torque, not the acceleration, is held over each period; the controller
        // evaluates its model at mid-period, so the arm follows the commanded error
        // acceleration to O(h²), not exactly. The last period of a CEA stop can end with
        // a small residual rate, which PD then carries a little past zero. That residual
        // stays below 1e-4 of the initial error here (10,000 cases checked); it is a
        // sampling limit, discussed in docs/controller.md.
        let h = 1e-3;
        let arm = TwoLinkArm::default();
        let target = [0.4, 0.9];
        let q0 = [target[0] - e0[0], target[1] - e0[1]];
        // Joint rates up to 2 rad/s.
        let dq0 = [0, 1].map(|j| (depth[j] * 0.5 * alpha * e0[j]).clamp(-2.0, 2.0));
        let mut ctl = ComputedTorque::new("oaca", arm.clone(), Space::Joint, oaca(alpha, h, 2), h).unwrap();
        let duration = 30.0 / alpha;
        let Run { record: rec, halt: failure } = run(&arm, &mut ctl, &hold(target), &q0, &dq0, duration).unwrap();
        prop_assert!(failure.is_none());
        for j in 0..2 {
            let worst = (0..rec.len()).map(|k| -(target[j] - rec.q[2 * k + j]) * e0[j].signum()).fold(0.0, f64::max);
            prop_assert!(worst <= 1e-4 * e0[j].abs(), "joint {j} crossed by {worst:e}");
        }
    }
}

#[test]
fn the_feedforward_held_over_a_period_is_the_references_at_mid_period() {
    // The article's circle in joint space at α = 4, from the Table III start. With the
    // sample's own reference acceleration held over the period, the error settled 1.4e-5
    // rad past zero on θ1 (for OACA and PD alike); at mid-period it stays within 1.3e-8.
    let (alpha, h) = (4.0, 1e-3);
    let arm = TwoLinkArm::default();
    let path =
        TwoLinkJointPath::new(article_circle(10.0), arm.clone(), Elbow::Down, 10.0, 0.01).unwrap();
    let (mut q0, mut v0, mut a0) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    path.sample(0.0, &mut q0, &mut v0, &mut a0);
    let q_start = [q0[0] - 1.0, q0[1] - 1.0];
    let dq_start = [v0[0] - 0.1, v0[1] - 0.1];
    let mut ctl =
        ComputedTorque::new("oaca", arm.clone(), Space::Joint, oaca(alpha, h, 2), h).unwrap();
    let Run {
        record: rec,
        halt: failure,
    } = run(&arm, &mut ctl, &path, &q_start, &dq_start, 10.0).unwrap();
    assert!(failure.is_none(), "{failure:?}");
    for j in 0..2 {
        let crossing = (0..rec.len())
            .map(|k| -(rec.q_ref[2 * k + j] - rec.q[2 * k + j]))
            .fold(0.0_f64, f64::max);
        assert!(crossing < 1e-7, "joint {j} crossed by {crossing:e}");
    }
}

#[test]
fn a_plant_timestep_must_divide_the_controller_period() {
    let arm = TwoLinkArm::default();
    let mut ctl = pd(arm.clone(), 1.0, 1e-3);
    let mut plant = Plant::new(arm, 0.3e-3).unwrap();
    let start = plant.state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
    let opts = SimOptions {
        duration: 1.0,
        limits: None,
    };
    let err = simulate(&mut plant, &mut ctl, &hold([0.4, 0.9]), &start, &opts).unwrap_err();
    assert!(matches!(err, SetupError::Timestep { .. }), "{err}");
}

#[test]
fn independent_joint_pid_records_the_pid_law() {
    let arm = TwoLinkArm::default();
    let target = [0.4, 0.9];
    for (integral, law) in [(false, Law::Pd), (true, Law::Pid)] {
        let mut ctl = IndependentJoint::new(
            "ij",
            arm.clone(),
            10.0,
            1e-3,
            integral,
            &target,
            &[1e3, 1e3],
        )
        .unwrap();
        let Run { record, halt } =
            run(&arm, &mut ctl, &hold(target), &[0.3, 0.8], &[0.0, 0.0], 0.1).unwrap();
        assert!(halt.is_none());
        assert!(record.laws.iter().all(|&l| l == law), "{law:?}");
    }
}

/// A controller of the caller's with any shape: it holds zero torque, and may resize its
/// output.
struct Odd {
    space: Space,
    dof: usize,
    axes: usize,
    grow: bool,
}

impl Controller for Odd {
    fn name(&self) -> &str {
        "odd"
    }
    fn space(&self) -> Space {
        self.space
    }
    fn dof(&self) -> usize {
        self.dof
    }
    fn axes(&self) -> usize {
        self.axes
    }
    fn period(&self) -> f64 {
        1e-3
    }
    fn update(&mut self, input: &Input, out: &mut Output) -> Result<(), ControlError> {
        self.validate(input, out)?;
        out.tau.fill(0.0);
        if self.grow {
            out.tau.push(0.0);
        }
        Ok(())
    }
    fn reset(&mut self) {}
}

#[test]
fn a_controller_whose_shape_is_not_the_plants_is_refused_or_stopped() {
    let arm = TwoLinkArm::default();
    let reference =
        |dim: usize| Waypoints::new(vec![0.0], vec![0.1; dim], dim, Interpolation::Hold).unwrap();
    // Joint space with 1 or 3 axes on 2 joints, task space with 3 coordinates on a planar
    // arm (a model of another tool): refused before anything runs, with or without limits.
    for (space, axes) in [(Space::Joint, 1), (Space::Joint, 3), (Space::Task, 3)] {
        for limits in [None, Some(Limits::none(2))] {
            let mut ctl = Odd {
                space,
                dof: 2,
                axes,
                grow: false,
            };
            let mut plant = Plant::new(arm.clone(), 2.5e-4).unwrap();
            let start = plant.state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
            let opts = SimOptions {
                duration: 0.01,
                limits,
            };
            let err = simulate(&mut plant, &mut ctl, &reference(axes), &start, &opts).unwrap_err();
            assert!(
                matches!(err, SetupError::Length(LengthError { what: "the controller's axes", got, .. }) if got == axes),
                "{space:?} {axes}: {err}"
            );
        }
    }
    // A controller that grows its torque output stops the run at its first period.
    let mut ctl = Odd {
        space: Space::Joint,
        dof: 2,
        axes: 2,
        grow: true,
    };
    let Run { record, halt } = run(
        &arm,
        &mut ctl,
        &reference(2),
        &[0.0, 0.0],
        &[0.0, 0.0],
        0.01,
    )
    .unwrap();
    assert_eq!(record.len(), 0);
    assert!(
        matches!(
            halt,
            Some(Halt::Control {
                error: ControlError::Length {
                    signal: Signal::TorqueOutput,
                    ..
                },
                ..
            })
        ),
        "{halt:?}"
    );
}

#[test]
fn a_timestep_that_needs_more_than_the_most_substeps_is_refused() {
    let arm = TwoLinkArm::default();
    for timestep in [1e-300, 1e-3 / 1001.0] {
        let plant = Plant::new(arm.clone(), timestep).unwrap();
        assert!(
            matches!(plant.substeps(1e-3), Err(SetupError::Timestep { .. })),
            "{timestep}"
        );
    }
    let plant = Plant::new(arm, 1e-3 / oaca_sim::MAX_SUBSTEPS as f64).unwrap();
    assert_eq!(plant.substeps(1e-3), Ok(oaca_sim::MAX_SUBSTEPS));
}

#[test]
fn a_step_with_the_wrong_lengths_moves_nothing_and_says_which() {
    let mut plant = Plant::new(TwoLinkArm::default(), 1e-3).unwrap();
    let mut state = plant.state(&[0.1, 0.2], &[0.0, 0.0]).unwrap();
    let err = plant.step(&mut state, &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            SetupError::Length(LengthError {
                what: "the torque",
                expected: 2,
                got: 1
            })
        ),
        "{err}"
    );
    assert_eq!(state, plant.state(&[0.1, 0.2], &[0.0, 0.0]).unwrap());
    state.dq.push(0.0);
    assert!(plant.step(&mut state, &[1.0, 1.0]).is_err());
}

/// A robot whose joint names are not one per joint.
struct Misnamed(TwoLinkArm, Vec<String>);

impl oaca_robot::Robot for Misnamed {
    fn dof(&self) -> usize {
        2
    }
    fn joint_names(&self) -> &[String] {
        &self.1
    }
    fn task_dim(&self) -> usize {
        2
    }
    fn inverse_dynamics(&mut self, q: &[f64], v: &[f64], a: &[f64], tau: &mut [f64]) {
        self.0.inverse_dynamics(q, v, a, tau)
    }
    fn mass_matrix(&mut self, q: &[f64], b: &mut nalgebra::DMatrix<f64>) {
        self.0.mass_matrix(q, b)
    }
    fn bias(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.bias(q, v, out)
    }
    fn gravity(&mut self, q: &[f64], out: &mut [f64]) {
        self.0.gravity(q, out)
    }
    fn forward_dynamics(&mut self, q: &[f64], v: &[f64], tau: &[f64], qdd: &mut [f64]) {
        self.0.forward_dynamics(q, v, tau, qdd)
    }
    fn tool_position(&mut self, q: &[f64], x: &mut [f64]) {
        self.0.tool_position(q, x)
    }
    fn tool_jacobian(&mut self, q: &[f64], j: &mut nalgebra::DMatrix<f64>) {
        self.0.tool_jacobian(q, j)
    }
    fn tool_jacobian_dot_v(&mut self, q: &[f64], v: &[f64], out: &mut [f64]) {
        self.0.tool_jacobian_dot_v(q, v, out)
    }
}

#[test]
fn a_plant_without_one_name_per_joint_is_refused() {
    for names in [
        vec![],
        vec!["a".to_string()],
        vec!["a".into(), "b".into(), "c".into()],
    ] {
        let mut plant = Plant::new(Misnamed(TwoLinkArm::default(), names.clone()), 2.5e-4).unwrap();
        let mut ctl = pd(TwoLinkArm::default(), 10.0, 1e-3);
        let start = plant.state(&[0.0, 0.0], &[0.0, 0.0]).unwrap();
        let opts = SimOptions {
            duration: 0.01,
            limits: Some(Limits::none(2)),
        };
        let err = simulate(&mut plant, &mut ctl, &hold([0.4, 0.9]), &start, &opts).unwrap_err();
        assert!(
            matches!(
                err,
                SetupError::Length(LengthError {
                    what: "the plant's joint names",
                    ..
                })
            ),
            "{} names: {err}",
            names.len()
        );
    }
}
