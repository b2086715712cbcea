//! The critically damped PD law in error space (`docs/paper.md` §1-2).

/// `ë = -α ė - (α²/4) e`: a double pole at `-α/2`.
///
/// Written as `-α (ė + α e / 4)`, which is never NaN for finite input: an overflow gives
/// an infinity of the right sign, where the expanded form could give `∞ − ∞`.
#[inline]
pub fn pd_error_acceleration(alpha: f64, e: f64, de: f64) -> f64 {
    -alpha * (de + 0.25 * alpha * e)
}

/// Closed-form solution of the PD error dynamics:
/// `e(t) = (e0 + (ė0 + α e0 / 2) t) e^(-αt/2)`, returned with its derivative.
pub fn critically_damped_error(alpha: f64, e0: f64, de0: f64, t: f64) -> (f64, f64) {
    let k = de0 + 0.5 * alpha * e0;
    let decay = (-0.5 * alpha * t).exp();
    let e = (e0 + k * t) * decay;
    let de = (k - 0.5 * alpha * (e0 + k * t)) * decay;
    (e, de)
}

/// The PD overshoot region (`docs/paper.md` §2, the article's eq. 1 with its sign restored):
/// `ė / e < -α/2`, written without the division as `e (ė + α e / 2) < 0`.
/// From such a state the PD error crosses zero at a finite time.
#[inline]
pub fn in_overshoot_region(alpha: f64, e: f64, de: f64) -> bool {
    e * (de + 0.5 * alpha * e) < 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_satisfies_the_ode() {
        let (alpha, e0, de0) = (7.0, 0.8, -0.3);
        let dt = 1e-5;
        for &t in &[0.01, 0.1, 0.5, 1.3] {
            let (e, de) = critically_damped_error(alpha, e0, de0, t);
            let (_, de_next) = critically_damped_error(alpha, e0, de0, t + dt);
            let (_, de_prev) = critically_damped_error(alpha, e0, de0, t - dt);
            let dde = (de_next - de_prev) / (2.0 * dt);
            let expected = pd_error_acceleration(alpha, e, de);
            assert!(
                (dde - expected).abs() < 1e-5 * (1.0 + expected.abs()),
                "t={t}"
            );
        }
        let (e, de) = critically_damped_error(alpha, e0, de0, 0.0);
        assert!((e - e0).abs() < 1e-15 && (de - de0).abs() < 1e-15);
    }

    #[test]
    fn region_is_where_the_closed_form_crosses_zero() {
        let alpha = 4.0;
        // The crossing time of the closed form is t = -e0 / (ė0 + α e0 / 2) when positive.
        for &(e0, de0) in &[
            (1.0, -1.0),
            (1.0, -2.5),
            (-1.0, 3.0),
            (1.0, 0.1),
            (-0.5, -0.2),
        ] {
            let crosses = (1..20_000).any(|k| {
                let (e, _) = critically_damped_error(alpha, e0, de0, k as f64 * 1e-3);
                e * e0 < 0.0
            });
            assert_eq!(
                crosses,
                in_overshoot_region(alpha, e0, de0),
                "e0={e0} de0={de0}"
            );
        }
    }
}
