//! The robust guarantee's sets as `docs/guarantee.md` §12 states them, written apart from the
//! law: the least room `f` is the greedy stop summed period by period, not the law's closed
//! form.

/// The statement's constants for period `h`, bound `A`, margin `m` and disturbance `δ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spec {
    pub period: f64,
    pub bound: f64,
    pub disturbance: f64,
    /// `A_p = (1 − m) A`.
    pub planned: f64,
    /// `λ = max(0, (3 − A_p/δ)/2)`.
    pub keep: f64,
    /// `ρ_T = δh²/(1 − λ)`: the band, and the crossing bound.
    pub band: f64,
    /// `(3 − 2λ) δ`: the command's bound in the band.
    pub band_command: f64,
}

/// Periods beyond which [`Spec::least_room`] gives up (a start too long to check).
const MAX_STOP_PERIODS: u32 = 100_000;

impl Spec {
    pub fn new(period: f64, bound: f64, margin: f64, disturbance: f64) -> Self {
        let planned = (1.0 - margin) * bound;
        let keep = if planned.is_infinite() {
            0.0
        } else {
            (0.5 * (3.0 - planned / disturbance)).max(0.0)
        };
        Self {
            period,
            bound,
            disturbance,
            planned,
            keep,
            band: disturbance * period * period / (1.0 - keep),
            band_command: (3.0 - 2.0 * keep) * disturbance,
        }
    }

    /// `f(w)`: the least room `ρ = e + ė h/2` at approach speed `w` from which a plan with
    /// authority `a` brakes into `T` against the worst push, `None` if that takes more than
    /// [`MAX_STOP_PERIODS`]. The greedy stop: a full command (sure of `a − δ`) while `T` is
    /// out of reach, each period costing its next speed times `h`.
    pub fn least_room(&self, mut w: f64, a: f64) -> Option<f64> {
        let (h, d, ap) = (self.period, self.disturbance, self.planned);
        if ap.is_infinite() {
            return Some(-self.band);
        }
        let mut total = 0.0;
        let mut periods = 0;
        while w > (a + d) * h {
            w = (w - (a - d) * h).max(2.0 * d * h);
            total += w * h;
            periods += 1;
            if periods > MAX_STOP_PERIODS {
                return None;
            }
        }
        let base = if w <= (ap - d) * h {
            -self.band
        } else if w <= (ap + d) * h {
            (w - ap * h) * h / (1.0 - self.keep)
        } else {
            self.band
        };
        Some(total + base)
    }

    /// The room law's command at `(e, ė)`.
    pub fn room_law(&self, e: f64, de: f64) -> f64 {
        let h = self.period;
        -de / h - (1.0 - self.keep) * (e + 0.5 * de * h) / (h * h)
    }

    /// `T = {|ρ| ≤ ρ_T, |u_T| ≤ A_p}`, widened by `slack` (a length).
    pub fn in_terminal(&self, e: f64, de: f64, slack: f64) -> bool {
        let h = self.period;
        let room = e + 0.5 * de * h;
        room.abs() <= self.band + slack
            && self.room_law(e, de).abs() <= self.planned + slack / (h * h)
    }

    /// `C_δ` for an approach from `side`: `T`, moving away on that side, or an approach
    /// with `ρ ≥ f(v)` for the full bound (the margin gives way to it), within `slack`.
    /// `None` where `f` is too long to compute.
    pub fn covered(&self, e: f64, de: f64, side: f64, slack: f64) -> Option<bool> {
        if self.in_terminal(e, de, slack) {
            return Some(true);
        }
        let (e, de) = (side * e, side * de);
        if e < -slack {
            return Some(false);
        }
        if de > 0.0 {
            return Some(true);
        }
        let room = e + 0.5 * de * self.period;
        Some(room >= self.least_room(-de, self.bound)? - slack)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_constants_at_the_deadbeat_and_near_the_bound() {
        // δ ≤ A_p/3: λ = 0, the band δh², the band's command 3δ.
        let s = Spec::new(0.01, 30.0, 0.0, 10.0);
        assert_eq!((s.keep, s.band, s.band_command), (0.0, 10.0 * 1e-4, 30.0));
        // δ = 0.9 A_p: λ = (3 − 1/0.9)/2, and (3 − 2λ) δ = A_p exactly in exact arithmetic.
        let s = Spec::new(0.01, 20.0, 0.5, 9.0);
        assert!((s.band_command - 10.0).abs() < 1e-12);
        assert!((s.band - 2.0 * 81.0 * 1e-4 / (10.0 - 9.0)).abs() < 1e-15);
    }

    #[test]
    fn the_least_room_is_continuous_at_the_base_and_grows_by_a_period_of_travel() {
        let s = Spec::new(1e-3, 100.0, 0.2, 20.0);
        let (h, d, a) = (1e-3, 20.0, 100.0);
        // Continuous at the kinks of the base and at its top.
        for w in [(80.0 - d) * h, (80.0 + d) * h, (a + d) * h] {
            let below = s.least_room(w * (1.0 - 1e-12), a).unwrap();
            let above = s.least_room(w * (1.0 + 1e-12), a).unwrap();
            assert!((below - above).abs() < 1e-12, "{w}");
        }
        // One full period above the base costs its next speed times h.
        let w = (a + d) * h + 0.5 * (a - d) * h;
        let next = w - (a - d) * h;
        let expected = next * h + s.least_room(next, a).unwrap();
        assert!((s.least_room(w, a).unwrap() - expected).abs() < 1e-15);
    }
}
