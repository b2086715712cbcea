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
        if case.start == Start::InRegion {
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
fn the_three_kinds_of_run_are_drawn() {
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(12);
    let mut seen = [0; 3];
    for _ in 0..300 {
        let case = draw(&ArmRobot::TwoLink, &mut rng);
        seen[Start::ALL.iter().position(|&s| s == case.start).unwrap()] += 1;
    }
    assert!(seen.iter().all(|&n| n > 70), "{seen:?}");
}

/// The Panda, exact model: every joint's target jumps at once, some into the overshoot
/// region and some with room to stop (`oaca verify arm --seed 5`, run 159).
fn panda_jump_ahead() -> (ArmRobot, ArmCase) {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../dynamics/tests/urdf/panda.urdf"
    );
    let robot = ArmRobot::Urdf(Box::new(Model::from_urdf_file(urdf).unwrap()));
    let index: u64 = 159;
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
    // Measured: 8.5e-6 rad on joint 3 without the floor planned, under 6e-7 with it.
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
