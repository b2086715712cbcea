//! The margin's claim: with a plant that brakes `ρ ≤ m` short of the command, a stop the
//! margin can plan crosses by at most `δ = 2 ρ A h²`, and on stops of many periods the
//! margin cuts the crossing by orders of magnitude.

use oaca_verify::margin::study;

#[test]
fn the_margin_bounds_the_crossing_of_a_plant_that_brakes_short() {
    let rows = study(60, 9);
    for r in &rows {
        assert!(r.within(), "{r:?}");
        if r.shortfall == 0.0 {
            // The exact plant: the guarantee itself.
            assert_eq!(r.worst, 0.0, "{r:?}");
        }
    }
    let find = |ah: f64, m: f64, rho: f64| {
        rows.iter()
            .find(|r| r.alpha_period == ah && r.margin == m && r.shortfall == rho)
            .unwrap()
            .worst
    };
    // Stops of tens of periods and more: a 20% short plant crosses by 5-10% of the start
    // without a margin, and by ten times less or better with one that covers it.
    for ah in [0.04, 0.2] {
        assert!(
            find(ah, 0.0, 0.2) > 0.05,
            "α h {ah}: {}",
            find(ah, 0.0, 0.2)
        );
        assert!(find(ah, 0.2, 0.2) < 0.2 * find(ah, 0.0, 0.2), "α h {ah}");
    }
}
