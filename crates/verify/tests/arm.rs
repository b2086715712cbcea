//! The guarantee on the full two-link arm with the exact model (`oaca verify arm`'s runs).

use oaca_dynamics::Model;
use oaca_verify::arm::{
    campaign, draw, run, ArmCase, ArmRobot, Bounds, Plan, Start, MAX_RATE, PERIOD,
};
use rand_core::SeedableRng;

#[test]
fn the_runs_start_where_they_say_they_do() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(11);
    for _ in 0..200 {
        let case = draw(&ArmRobot::TwoLink, &mut rng);
        assert!(case.alpha * PERIOD <= 1.0);
        if case.start == Start::Edge {
            assert!(case.alpha >= 100.0 && case.dq0.iter().all(|v| v.abs() >= 0.5 * MAX_RATE));
        }
        if matches!(case.start, Start::InRegion | Start::Edge) {
            for j in 0..2 {
                // e = target − q, ė = −q̇ for a held target: inside the region and in S.
                let (e, de) = (case.target[j] - case.q0[j], -case.dq0[j]);
                assert!(e * (de + 0.5 * case.alpha * e) < 0.0, "{case:?}");
                assert!(e.abs() >= 0.5 * de.abs() * PERIOD, "{case:?}");
                assert!(de.abs() <= MAX_RATE);
            }
        } else {
            assert!(case.jump.is_some() && case.dq0.iter().all(|&v| v == 0.0));
        }
    }
}

#[test]
fn every_kind_of_run_is_drawn() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(12);
    let mut seen = [0; 4];
    for _ in 0..400 {
        let case = draw(&ArmRobot::TwoLink, &mut rng);
        seen[Start::ALL.iter().position(|&s| s == case.start).unwrap()] += 1;
    }
    assert!(seen.iter().all(|&n| n > 70), "{seen:?}");
}

/// The Panda, exact model: every joint's target jumps at once, some into the overshoot
/// region and some with room to stop (`oaca verify arm --seed 5`, run 84).
fn panda() -> ArmRobot {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dynamics/tests/urdf/panda.urdf"
    );
    ArmRobot::Urdf(Box::new(Model::from_urdf_file(urdf).unwrap()))
}

fn panda_jump_ahead() -> (ArmRobot, ArmCase) {
    let robot = panda();
    let index: u64 = 84;
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(
        5 ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    let case = draw(&robot, &mut rng);
    assert_eq!(case.start, Start::JumpAhead);
    (robot, case)
}

#[test]
fn planning_for_the_floor_brings_a_jump_of_every_joint_under_the_goal() {
    let (robot, case) = panda_jump_ahead();
    let floor = Plan {
        floor: true,
        ..Plan::default()
    };
    let held = run(&robot, &case);
    let planned = run(
        &robot,
        &ArmCase {
            plan: floor,
            ..case
        },
    );
    // Measured: 1.4e-5 rad on joint 5 without the floor planned, under 1e-6 with it.
    assert!(held.crossing.0 > 5.0 * Bounds::GOAL.crossing.1, "{held:?}");
    assert!(!planned.over_goal, "{planned:?}");
}

#[test]
fn the_two_link_arm_stays_within_the_bounds() {
    let report = campaign(&ArmRobot::TwoLink, (60, 3), Plan::default(), &|_| {});
    assert!(report.first_over.is_none(), "{:?}", report.first_over);
    assert_eq!(report.rows.iter().map(|r| r.runs).sum::<u64>(), 60);
    // The two-link arm meets the goal too (measured: 1.7e-7 rad at most in 3,400 runs).
    assert_eq!(report.rows.iter().map(|r| r.over_goal).sum::<u64>(), 0);
    let worst = report.rows.iter().map(|r| r.crossing.0).fold(0.0, f64::max);
    assert!(worst < Bounds::GOAL.crossing.1, "{worst:e}");
}

#[test]
fn a_start_at_the_edge_of_the_region_crosses_within_one_band_of_its_drift() {
    // Found by an adversary: α = 200, seven joints at 1 to 2 rad/s, each 2v/(18α) short of
    // its target, as deep in the region as `S` allows. Braking at ~1800 rad/s² at once, the
    // coupling drifts the accelerations by up to ~125 rad/s² within a period.
    let case = ArmCase {
        start: Start::Edge,
        alpha: 200.0,
        q0: vec![
            0.021984380079492105,
            0.18219729501284854,
            0.1739807451392097,
            -0.7121565342382032,
            -1.1728600928221025,
            2.1751799055577363,
            1.7209679105590232,
            0.02,
            0.02,
        ],
        dq0: vec![-2.0, 2.0, -2.0, 2.0, 2.0, 1.0, -1.0, 0.0, 0.0],
        target: vec![
            0.018280676375788403,
            0.18330840612395966,
            0.17286963402809857,
            -0.7084528305344996,
            -1.1691563891183987,
            2.1770317574095883,
            1.7201742597653724,
            0.02,
            0.02,
        ],
        jump: None,
        duration: 0.3,
        plan: Plan::default(),
    };
    let robot = panda();
    let held = run(&robot, &case);
    let floor = Plan {
        floor: true,
        ..Plan::default()
    };
    let planned = run(
        &robot,
        &ArmCase {
            plan: floor,
            ..case
        },
    );
    // Measured: 2.8e-5 rad held (under the stated 6e-5), 1.6e-5 planned: 0.13 band.
    assert!(!held.over_stated && held.crossing.0 > 2e-5, "{held:?}");
    assert!(!planned.over_stated && planned.bands < 0.5, "{planned:?}");
    assert!(planned.crossing.0 < 0.7 * held.crossing.0, "{planned:?}");
}

#[test]
fn a_joint_a_jump_restarts_outside_s_is_not_held_to_the_promise() {
    // Found by an adversary: at the jump, joint 0 is finishing its stop at e = 4.1e-6 rad,
    // ė = -1.3e-2 rad/s, short of `S` (|e| < |ė|h/2), and its target moves by 1e-8. It
    // crosses by about the shortfall: the promise does not cover that start.
    let target = vec![
        -2.2379231280749363,
        0.5922128533018519,
        1.8725543292358062,
        -0.8554383364883463,
        1.843165335875188,
        3.105184221634746,
        0.1613335517732746,
        0.029255797311631707,
        0.016138682807638558,
    ];
    let mut next: Vec<f64> = target.iter().map(|q| q + 1e-8).collect();
    next[2] = 1.9758135469274842;
    let case = ArmCase {
        start: Start::JumpAhead,
        alpha: 100.0,
        q0: vec![
            -2.2385141772749364,
            0.5926711813018519,
            1.8719169232358062,
            -0.8557685564883464,
            1.842574286675188,
            3.105598921634746,
            0.1619419847732746,
            0.029251717311631707,
            0.01614308280763856,
        ],
        dq0: vec![
            1.15892, -0.70512, 1.15892, 0.6004, 1.15892, -0.754, -1.15892, 0.008, -0.008,
        ],
        target,
        jump: Some((1e-3, next)),
        duration: 0.5,
        plan: Plan {
            floor: true,
            ..Plan::default()
        },
    };
    let outcome = run(&panda(), &case);
    assert!(!outcome.over_stated, "{outcome:?}");
}
