//! The guarantee's property tests: every stratum of `oaca verify axis`, drawn from
//! proptest's inputs, through the same checks (14,000 one-period cases and 300 full runs
//! per `cargo test`).

use oaca_control::Oaca;
use oaca_verify::check::{full_run, one_period, RunLimits};
use oaca_verify::spec::{grid_limit, in_covered_set};
use oaca_verify::strata::{draw, Ranges, Stratum, Units};
use proptest::prelude::*;

fn units() -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(0.0..1.0_f64, 16)
}

macro_rules! stratum_tests {
    ($($case:ident, $run:ident: $stratum:expr;)*) => {$(
        proptest! {
            #![proptest_config(ProptestConfig::with_cases(1400))]
            #[test]
            fn $case(u in units()) {
                let case = draw($stratum, &mut Units::new(&u), &Ranges::CASES);
                let outcome = one_period(&case);
                prop_assert!(outcome.violation.is_none(), "{outcome:?} for {case:?}");
            }
        }
        proptest! {
            #![proptest_config(ProptestConfig::with_cases(30))]
            #[test]
            fn $run(u in units()) {
                let case = draw($stratum, &mut Units::new(&u), &Ranges::RUNS);
                let run = full_run(&case, RunLimits { max_periods: 1_000_000 });
                prop_assert!(run.outcome.violation.is_none(), "{run:?} for {case:?}");
            }
        }
    )*};
}

stratum_tests! {
    region_case, region_run: Stratum::Region;
    region_boundary_case, region_boundary_run: Stratum::RegionBoundary;
    outside_region_case, outside_region_run: Stratum::OutsideRegion;
    knife_edge_case, knife_edge_run: Stratum::KnifeEdge;
    grid_limit_case, grid_limit_run: Stratum::GridLimit;
    moving_away_case, moving_away_run: Stratum::MovingAway;
    alpha_h_edge_case, alpha_h_edge_run: Stratum::AlphaHEdge;
    extreme_magnitudes_case, extreme_magnitudes_run: Stratum::ExtremeMagnitudes;
    uncovered_case, uncovered_run: Stratum::Uncovered;
    long_stop_case, long_stop_run: Stratum::LongStop;
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The law's closed-form grid arithmetic and the statement's formula agree.
    #[test]
    fn the_law_and_the_statement_agree_on_the_grid_limit(
        log_speed in -6.0..6.0_f64, log_bound in -3.0..6.0_f64, log_h in -5.0..-1.0_f64,
        bounded in prop::bool::weighted(0.8),
    ) {
        let (v, h) = (10f64.powf(log_speed), 10f64.powf(log_h));
        let bound = if bounded { 10f64.powf(log_bound) } else { f64::INFINITY };
        let law = Oaca::new(0.5 / h, h).unwrap().with_accel_bound(bound).unwrap();
        let (ours, theirs) = (law.stop_distance(v), grid_limit(v, bound, h));
        prop_assert!((ours - theirs).abs() <= 1e-13 * theirs, "{ours} vs {theirs}");
        // And on whether an approach is covered, away from the boundary.
        for mu in [1.0 - 1e-9, 1.0 + 1e-9] {
            let e = mu * theirs;
            prop_assert_eq!(law.covers(e, -v), in_covered_set(e, -v, bound, h, 0.0));
        }
    }
}

/// The strata sample what they are named after (the old property tests put 2.5% of their
/// cases in the region, and none above α = 100).
#[test]
fn the_strata_sample_what_they_name() {
    use rand_core::SeedableRng;
    let rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(3);
    let share = |stratum: Stratum, test: &dyn Fn(&oaca_verify::strata::Case) -> bool| {
        let mut rng = rng.clone();
        let hits = (0..4000)
            .filter(|_| test(&draw(stratum, &mut rng, &Ranges::CASES)))
            .count();
        hits as f64 / 4000.0
    };
    let region = |c: &oaca_verify::strata::Case| c.e * (c.de + 0.5 * c.alpha * c.e) < 0.0;
    let covered = |c: &oaca_verify::strata::Case| in_covered_set(c.e, c.de, c.bound, c.period, 0.0);
    assert!(share(Stratum::Region, &|c| region(c) && covered(c)) > 0.99);
    assert!(share(Stratum::OutsideRegion, &|c| !region(c) && covered(c)) > 0.99);
    assert!(share(Stratum::KnifeEdge, &|c| region(c) && covered(c)) > 0.99);
    assert!(share(Stratum::Uncovered, &|c| !covered(c)) > 0.99);
    assert!(
        share(Stratum::Region, &|c| c.alpha * c.period > 0.01
            && c.alpha > 1e3)
            > 0.1
    );
    let near_boundary = share(Stratum::RegionBoundary, &|c| {
        let k = (c.de + 0.5 * c.alpha * c.e) / (0.5 * c.alpha * c.e);
        k.abs() < 1e-3 + 1e-12
    });
    assert!(near_boundary > 0.9, "{near_boundary}");
    let half = share(Stratum::GridLimit, &covered);
    assert!((0.4..0.6).contains(&half), "{half}");
}
