//! The guarantee on the arm: joint-space OACA through computed torque on the exact model,
//! with the torque held over each period while `B`, `C` and `g` change within it.
//!
//! A run holds a joint target and may jump it once. Each stretch between jumps is checked
//! per joint, at every RK4 substep of the plant: the crossing past zero and the growth of
//! `|e|` after the error first heads for zero, against the error at the stretch's start.
//! A joint the jump restarts outside the law's `S` is not checked: the promise is from `S`.

use crate::strata::Unit;
use crate::track::Track;
use oaca_control::{Oaca, StatefulOaca};
use oaca_controller::{ComputedTorque, Controller, ErrorLaw, Input, Output, Space};
use oaca_dynamics::{Model, UrdfRobot};
use oaca_robot::{Robot, TwoLinkArm};
use oaca_sim::Plant;
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// The control period of every run.
pub const PERIOD: f64 = 1e-3;
/// RK4 substeps of the plant per period: where the inside of a period is observed.
pub const SUBSTEPS: usize = 8;
/// The fastest joint rate a run starts with or reaches (rad/s, or m/s for a prismatic joint).
pub const MAX_RATE: f64 = 2.0;

/// The bounds a run must meet, relative to `|e_s|` (the error at the stretch's start) or
/// absolute, whichever is larger.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub crossing: (f64, f64),
    pub growth: (f64, f64),
}

impl Bounds {
    /// The goal at joint rates up to [`MAX_RATE`] and h = 1 ms: met on the two-link arm, not
    /// on every joint of the UR5 and the Panda (`docs/guarantee.md` §10). Runs over it are
    /// counted.
    pub const GOAL: Bounds = Bounds {
        crossing: (1e-5, 1e-6),
        growth: (1e-4, 1e-6),
    };
    /// What every run must meet, with the margin of two over the worst measured (a Panda
    /// start at the region's edge, α = 200, every joint at 2 rad/s: 2.8e-5 rad, found by an
    /// adversary; the draws' worst is 1.3e-5): the campaign fails past it.
    pub const STATED: Bounds = Bounds {
        crossing: (1e-5, 6e-5),
        growth: (1e-4, 6e-5),
    };
    /// With the floor planned for ([`Plan::floor`]), a run must meet the goal, or stay
    /// within one band `ρ_T = δh²` of the largest `δ` its joint's stretch was planned for:
    /// §12's bound for a disturbance within `δ` (the drift is measured one period late and
    /// varies, so this is measured, not proven; the worst measured is 0.30 band).
    pub const PLANNED: Bounds = Bounds::GOAL;

    /// The bounds a run planned as `plan` must meet (with the floor planned, or one band).
    pub fn stated(plan: Plan) -> Bounds {
        if plan.floor {
            Bounds::PLANNED
        } else {
            Bounds::STATED
        }
    }

    /// Past the bounds, with `band` allowed besides (0 for none).
    fn exceeded(&self, (crossing, growth): (f64, f64), scale: f64, band: f64) -> bool {
        crossing > (self.crossing.0 * scale).max(self.crossing.1).max(band)
            || growth > (self.growth.0 * scale).max(self.growth.1).max(band)
    }
}

/// The robot a campaign runs on.
#[derive(Clone, Debug)]
pub enum ArmRobot {
    TwoLink,
    Urdf(Box<Model>),
}

impl ArmRobot {
    fn build(&self) -> Box<dyn Robot> {
        match self {
            ArmRobot::TwoLink => Box::new(TwoLinkArm::default()),
            ArmRobot::Urdf(model) => Box::new(UrdfRobot::new((**model).clone())),
        }
    }

    /// Where the joints are drawn from: the URDF limits, else a turn.
    fn ranges(&self) -> Vec<(f64, f64)> {
        match self {
            ArmRobot::TwoLink => vec![(-std::f64::consts::PI, std::f64::consts::PI); 2],
            ArmRobot::Urdf(model) => model
                .joints()
                .iter()
                .map(|j| j.limits.sampling_range())
                .collect(),
        }
    }
}

/// How a run starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Start {
    /// Every joint inside the overshoot region of a held target.
    InRegion,
    /// From rest towards a first target; then the target jumps just ahead of the moving
    /// arm, into the overshoot region (the article's Fig. 10).
    StepAhead,
    /// As `StepAhead`, but each joint's target jumps, at once, either into the region or
    /// ahead with room to stop (outside the region, by 1 to 50 times its boundary, a quarter
    /// on its knife edge), drawn per joint: the arm brakes and coasts at once.
    JumpAhead,
    /// As `InRegion`, at its edge: α from 100 to 300, every joint at 2 rad/s (a quarter at
    /// 1), within 10% of the deepest error `S` allows. Every joint stops hardest at once.
    Edge,
}

impl Start {
    pub const ALL: [Start; 4] = [
        Start::InRegion,
        Start::StepAhead,
        Start::JumpAhead,
        Start::Edge,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Start::InRegion => "in-region",
            Start::StepAhead => "step-ahead",
            Start::JumpAhead => "jump-ahead",
            Start::Edge => "edge",
        }
    }
}

/// One run: the gain, the start and the targets.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmCase {
    pub start: Start,
    pub alpha: f64,
    pub q0: Vec<f64>,
    pub dq0: Vec<f64>,
    pub target: Vec<f64>,
    /// The jump, if any: its time and the new target.
    pub jump: Option<(f64, Vec<f64>)>,
    pub duration: f64,
    pub plan: Plan,
}

/// What every joint's stop is planned for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plan {
    /// A disturbance bound (`Oaca::with_disturbance`).
    pub disturbance: f64,
    /// The arm's floor, from the state (`ComputedTorque::with_floor_planning`).
    pub floor: bool,
}

/// A run's worst joint and stretch.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmOutcome {
    /// The largest crossing in rad, and the largest relative to its stretch's `|e_s|`
    /// (not always the same stretch).
    pub crossing: (f64, f64),
    pub growth: (f64, f64),
    /// The joint with the largest crossing or growth in rad.
    pub joint: usize,
    /// With the floor planned: the largest crossing or growth in bands `ρ_T = δh²` of the
    /// largest `δ` its joint's stretch was planned for (§12's bound is one band); else 0.
    pub bands: f64,
    /// Whether any stretch of any joint broke [`Bounds::GOAL`], and [`Bounds::stated`].
    pub over_goal: bool,
    pub over_stated: bool,
    /// A run that stopped early (divergence or a controller error), with why.
    pub failure: Option<String>,
}

fn log_uniform(u: &mut impl Unit, lo: f64, hi: f64) -> f64 {
    (lo.ln() + u.unit() * (hi.ln() - lo.ln())).exp()
}

fn sign(u: &mut impl Unit) -> f64 {
    if u.unit() < 0.5 {
        -1.0
    } else {
        1.0
    }
}

/// An error inside the overshoot region for `speed`, by a factor `k` from 1.05 to 20, and
/// in `S`: `|e| ≥ |ė| h / 2` needs `k ≤ 4 / α h`.
fn region_error(u: &mut impl Unit, alpha: f64, speed: f64) -> f64 {
    let k = log_uniform(u, 1.05, deepest(alpha));
    2.0 * speed / (k * alpha)
}

/// The largest factor `k` a region error is drawn with.
fn deepest(alpha: f64) -> f64 {
    (0.9 * 4.0 / (alpha * PERIOD)).clamp(1.06, 20.0)
}

/// An error outside the overshoot region for `speed`, with room to stop: a factor `1/k` of
/// its boundary from 1 to 50, a quarter of the draws within 2% of it (the knife edge), and
/// no farther than PD can go without passing [`MAX_RATE`].
fn room_error(u: &mut impl Unit, alpha: f64, speed: f64) -> f64 {
    let k = if u.unit() < 0.25 {
        1.0 - 0.02 * u.unit()
    } else {
        log_uniform(u, 0.02, 1.0)
    };
    (2.0 * speed / (k * alpha)).min(farthest_ahead(alpha, speed))
}

/// The largest error ahead of a joint closing at `speed` from which critically damped PD
/// peaks at [`MAX_RATE`]. With ω = α/2 and x = ωe − speed > speed, PD's peak rate is
/// `x exp(speed/x − 1)`, increasing in x: bisect it.
fn farthest_ahead(alpha: f64, speed: f64) -> f64 {
    let omega = 0.5 * alpha;
    let peak = |x: f64| x * (speed / x - 1.0).exp();
    let (mut lo, mut hi) = (speed, MAX_RATE * std::f64::consts::E);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if peak(mid) > MAX_RATE {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    (lo + speed) / omega
}

/// Draws one run on `robot`: α from 5 to 300 s⁻¹, joint rates up to [`MAX_RATE`].
pub fn draw(robot: &ArmRobot, u: &mut impl Unit) -> ArmCase {
    let ranges = robot.ranges();
    let n = ranges.len();
    let kind = u.unit();
    let edge = kind >= 0.75;
    let alpha = match edge {
        true => log_uniform(u, 100.0, 300.0),
        false => log_uniform(u, 5.0, 300.0),
    };
    // Postures away from the limits, where the targets stay inside them.
    let q0: Vec<f64> = ranges
        .iter()
        .map(|&(lo, hi)| lo + (0.1 + 0.8 * u.unit()) * (hi - lo))
        .collect();
    let span = |i: usize| ranges[i].1 - ranges[i].0;
    if kind < 0.25 || edge {
        let mut dq0 = vec![0.0; n];
        let mut target = vec![0.0; n];
        for i in 0..n {
            let (speed, e) = if edge {
                let speed = if u.unit() < 0.75 {
                    MAX_RATE
                } else {
                    0.5 * MAX_RATE
                };
                let speed = speed.min(0.2 * span(i));
                let k = deepest(alpha) * (1.0 - 0.1 * u.unit());
                (speed, 2.0 * speed / (k * alpha))
            } else {
                let speed = log_uniform(u, 0.05, MAX_RATE).min(0.2 * span(i));
                (speed, region_error(u, alpha, speed))
            };
            let s = sign(u);
            target[i] = q0[i] + s * e;
            // e = target − q, so the error closes on zero when q moves towards the target.
            dq0[i] = s * speed;
        }
        let e_max = (0..n)
            .map(|i| (target[i] - q0[i]).abs())
            .fold(0.0, f64::max);
        ArmCase {
            start: if edge { Start::Edge } else { Start::InRegion },
            alpha,
            q0,
            dq0,
            target,
            jump: None,
            duration: e_max / 0.05 + 60.0 / alpha + 0.05,
            plan: Plan::default(),
        }
    } else {
        let start = if kind < 0.5 {
            Start::StepAhead
        } else {
            Start::JumpAhead
        };
        // From rest, PD reaches at most 0.184 α |E|: keep that below MAX_RATE.
        let target: Vec<f64> = (0..n)
            .map(|i| q0[i] + sign(u) * (u.unit().max(0.05) * (10.0 / alpha)).min(0.3 * span(i)))
            .collect();
        let t_jump = (0.3 + 1.2 * u.unit()) * 2.0 / alpha;
        // Where the arm will be: the error-space law it follows, per joint.
        let law = Oaca::new(alpha, PERIOD).expect("α h ≤ 1");
        let steps = (t_jump / PERIOD).round() as u64;
        let mut jump_target = vec![0.0; n];
        for i in 0..n {
            let (mut e, mut de) = (target[i] - q0[i], 0.0);
            let mut axis = StatefulOaca::new(law);
            for _ in 0..steps {
                let a = axis.update(e, de).error_acceleration;
                (e, de) = (e + de * PERIOD + 0.5 * a * PERIOD * PERIOD, de + a * PERIOD);
            }
            let (q, dq) = (target[i] - e, -de);
            let ahead = if start == Start::StepAhead || u.unit() < 0.5 {
                region_error(u, alpha, dq.abs())
            } else {
                room_error(u, alpha, dq.abs()).min(0.3 * span(i))
            };
            jump_target[i] = q + dq.signum() * ahead;
        }
        ArmCase {
            start,
            alpha,
            dq0: vec![0.0; n],
            q0,
            target,
            jump: Some((steps as f64 * PERIOD, jump_target)),
            duration: steps as f64 * PERIOD + 0.5 + 60.0 / alpha,
            plan: Plan::default(),
        }
    }
}

/// Runs one case and checks every stretch against the bounds.
pub fn run(robot: &ArmRobot, case: &ArmCase) -> ArmOutcome {
    let n = case.q0.len();
    let law = Oaca::new(case.alpha, PERIOD)
        .and_then(|l| l.with_disturbance(case.plan.disturbance))
        .expect("α h ≤ 1, and a disturbance the caller checked");
    let mut controller = ComputedTorque::new(
        "oaca",
        robot.build(),
        Space::Joint,
        ErrorLaw::oaca(vec![law; n]),
        PERIOD,
    )
    .expect("one axis per joint, at one period");
    if case.plan.floor {
        controller = controller.with_floor_planning().expect("joint-space OACA");
    }
    let mut plant =
        Plant::new(robot.build(), PERIOD / SUBSTEPS as f64).expect("a positive timestep");
    let mut state = plant.state(&case.q0, &case.dq0).expect("a start per joint");
    let zeros = vec![0.0; n];
    // The errors at the start of each substep.
    let mut before = vec![0.0; n];
    let mut out = Output::for_controller(&controller);
    let mut outcome = ArmOutcome {
        crossing: (0.0, 0.0),
        growth: (0.0, 0.0),
        joint: 0,
        bands: 0.0,
        over_goal: false,
        over_stated: false,
        failure: None,
    };
    let mut target = &case.target;
    let mut tracks: Vec<Track> = (0..n).map(|i| Track::new(target[i] - state.q[i])).collect();
    // The largest band each joint's stretch was planned for, with the floor planned.
    let mut bands = vec![0.0; n];
    // Whether each joint's stretch starts where the promise holds: in the law's `S` (every
    // draw starts there; a jump made while a joint is still stopping may restart it outside).
    let mut covered = vec![true; n];
    let finish =
        |tracks: &[Track], bands: &mut [f64], covered: &[bool], outcome: &mut ArmOutcome| {
            for (j, t) in tracks.iter().enumerate().filter(|&(j, _)| covered[j]) {
                let scale = t.scale();
                let (c, g) = (t.crossing, t.growth);
                let band = std::mem::take(&mut bands[j]);
                if band > 0.0 {
                    outcome.bands = outcome.bands.max(c.max(g) / band);
                }
                if c.max(g) > outcome.crossing.0.max(outcome.growth.0) {
                    outcome.joint = j;
                }
                outcome.crossing = (outcome.crossing.0.max(c), outcome.crossing.1.max(c / scale));
                outcome.growth = (outcome.growth.0.max(g), outcome.growth.1.max(g / scale));
                outcome.over_goal |= Bounds::GOAL.exceeded((c, g), scale, 0.0);
                outcome.over_stated |= Bounds::stated(case.plan).exceeded((c, g), scale, band);
            }
        };
    let samples = (case.duration / PERIOD).round() as usize;
    for k in 0..samples {
        let t = k as f64 * PERIOD;
        if let Some((t_jump, next)) = &case.jump {
            if target != next && t >= t_jump - 0.5 * PERIOD {
                finish(&tracks, &mut bands, &covered, &mut outcome);
                target = next;
                tracks = (0..n).map(|i| Track::new(target[i] - state.q[i])).collect();
                for i in 0..n {
                    covered[i] = law.covers(target[i] - state.q[i], -state.dq[i]);
                }
            }
        }
        let input = Input {
            q: &state.q,
            dq: &state.dq,
            ref_pos: target,
            ref_vel: &zeros,
            ref_acc: &zeros,
        };
        if let Err(e) = controller.update(&input, &mut out) {
            outcome.failure = Some(format!("t = {t}: {e}"));
            break;
        }
        if let Some(drift) = controller.floor_drift() {
            for (band, d) in bands.iter_mut().zip(drift) {
                *band = band.max((case.plan.disturbance + d) * PERIOD * PERIOD);
            }
        }
        for _ in 0..SUBSTEPS {
            for i in 0..n {
                before[i] = target[i] - state.q[i];
            }
            plant
                .step(&mut state, &out.tau)
                .expect("one torque per joint");
            for i in 0..n {
                tracks[i].piece(before[i], target[i] - state.q[i]);
            }
        }
        if state
            .q
            .iter()
            .chain(&state.dq)
            .any(|v| !v.is_finite() || v.abs() > 1e6)
        {
            outcome.failure = Some(format!("t = {t}: the simulation diverged"));
            break;
        }
    }
    finish(&tracks, &mut bands, &covered, &mut outcome);
    outcome.over_stated |= outcome.failure.is_some();
    outcome.over_goal |= outcome.over_stated;
    outcome
}

/// The bands of α a report splits the runs into.
pub const ALPHA_BANDS: [(f64, f64); 3] = [(5.0, 20.0), (20.0, 80.0), (80.0, 300.0)];

/// One row of a report: the runs of one start kind with α in one band.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmRow {
    pub start: Start,
    pub alpha: (f64, f64),
    pub runs: u64,
    /// The largest crossing and growth, in rad and relative to `|e_s|`.
    pub crossing: (f64, f64),
    pub growth: (f64, f64),
    /// Runs over [`Bounds::GOAL`] and over [`Bounds::stated`].
    pub over_goal: u64,
    pub over_stated: u64,
    /// The joint of the largest crossing or growth in rad.
    pub joint: usize,
    /// The largest [`ArmOutcome::bands`].
    pub bands: f64,
}

/// A campaign's result on one robot.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmReport {
    pub runs: u64,
    pub joint_names: Vec<String>,
    pub rows: Vec<ArmRow>,
    /// The first run over [`Bounds::stated`], if any.
    pub first_over: Option<(ArmCase, ArmOutcome)>,
    pub seconds: f64,
}

/// `runs` runs on all cores, reproducible from `seed`, every joint's stop planned as `plan`
/// says (a finite, non-negative disturbance).
pub fn campaign(
    robot: &ArmRobot,
    (runs, seed): (u64, u64),
    plan: Plan,
    progress: &(dyn Fn(u64) + Sync),
) -> ArmReport {
    let started = std::time::Instant::now();
    let results: Vec<(ArmCase, ArmOutcome)> = (0..runs)
        .into_par_iter()
        .map(|index| {
            let mut rng =
                Xoshiro256PlusPlus::seed_from_u64(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let case = ArmCase {
                plan,
                ..draw(robot, &mut rng)
            };
            let outcome = run(robot, &case);
            progress(1);
            (case, outcome)
        })
        .collect();
    let mut rows = Vec::new();
    for start in Start::ALL {
        for alpha in ALPHA_BANDS {
            let mine: Vec<&ArmOutcome> = results
                .iter()
                .filter(|(c, _)| c.start == start && c.alpha >= alpha.0 && c.alpha < alpha.1)
                .map(|(_, o)| o)
                .collect();
            let worst = |pick: fn(&ArmOutcome) -> (f64, f64)| {
                mine.iter()
                    .map(|o| pick(o))
                    .fold((0.0_f64, 0.0_f64), |a, b| (a.0.max(b.0), a.1.max(b.1)))
            };
            let size = |o: &&&ArmOutcome| o.crossing.0.max(o.growth.0);
            let joint = mine
                .iter()
                .max_by(|a, b| size(a).total_cmp(&size(b)))
                .map_or(0, |o| o.joint);
            rows.push(ArmRow {
                start,
                alpha,
                runs: mine.len() as u64,
                crossing: worst(|o| o.crossing),
                growth: worst(|o| o.growth),
                over_goal: mine.iter().filter(|o| o.over_goal).count() as u64,
                over_stated: mine.iter().filter(|o| o.over_stated).count() as u64,
                joint,
                bands: mine.iter().map(|o| o.bands).fold(0.0, f64::max),
            });
        }
    }
    ArmReport {
        runs,
        joint_names: robot.build().joint_names().to_vec(),
        rows,
        first_over: results.into_iter().find(|(_, o)| o.over_stated),
        seconds: started.elapsed().as_secs_f64(),
    }
}
