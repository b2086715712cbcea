//! PID with a clamped output and conditional-integration anti-windup.

/// `u = kp e + ki ∫e + kd ė`, clamped to `±limit`.
///
/// Anti-windup: the integral is not advanced during a period in which the output is
/// saturated and the error would drive it further into saturation. It keeps its value,
/// so the controller leaves saturation as soon as the error changes sign, with no
/// stored-up windup to unwind.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pid {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
    /// Output bound; `f64::INFINITY` for none.
    pub limit: f64,
    integral: f64,
}

impl Pid {
    pub fn new(kp: f64, ki: f64, kd: f64, limit: f64) -> Self {
        Self {
            kp,
            ki,
            kd,
            limit,
            integral: 0.0,
        }
    }

    /// Gains for a critically damped closed loop `(s + α/2)³` on a unit-inertia axis,
    /// `kp = 3α²/4`, `ki = α³/8`, `kd = 3α/2`, scaled by the axis inertia `inertia`.
    /// The triple pole sits where the critically damped PD puts its double pole.
    pub fn critically_damped(alpha: f64, inertia: f64, limit: f64) -> Self {
        let p = 0.5 * alpha;
        Self::new(
            3.0 * p * p * inertia,
            p * p * p * inertia,
            3.0 * p * inertia,
            limit,
        )
    }

    /// Forgets the integral: the controller is as new.
    pub fn reset(&mut self) {
        self.integral = 0.0;
    }

    pub fn integral(&self) -> f64 {
        self.integral
    }

    /// One period of length `h` with the output bounded to `±limit`.
    pub fn update(&mut self, e: f64, de: f64, h: f64) -> f64 {
        self.update_within(e, de, h, -self.limit, self.limit)
    }

    /// One period with the output bounded to `[lower, upper]`: for a drive whose torque
    /// bound applies to the sum of this output and a feedforward (e.g. gravity).
    /// Returns the bounded output and advances the integral unless that would wind up.
    pub fn update_within(&mut self, e: f64, de: f64, h: f64, lower: f64, upper: f64) -> f64 {
        let candidate = self.integral + e * h;
        let unclamped = self.kp * e + self.ki * candidate + self.kd * de;
        // max/min rather than clamp: no panic for an empty or NaN range.
        let u = unclamped.min(upper).max(lower);
        let winding_up = u != unclamped && (e * unclamped) > 0.0;
        if !winding_up {
            self.integral = candidate;
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integrates_when_unsaturated() {
        let mut pid = Pid::new(2.0, 3.0, 0.5, f64::INFINITY);
        let u = pid.update(1.0, -2.0, 0.1);
        assert!((pid.integral() - 0.1).abs() < 1e-15);
        assert!((u - (2.0 + 0.3 - 1.0)).abs() < 1e-15);
    }

    #[test]
    fn does_not_wind_up_in_saturation() {
        let mut pid = Pid::new(1.0, 10.0, 0.0, 0.5);
        for _ in 0..1000 {
            assert_eq!(pid.update(1.0, 0.0, 0.01), 0.5);
        }
        assert!(
            pid.integral() < 0.05,
            "integral wound up to {}",
            pid.integral()
        );
        // A sign change of the error leaves saturation at once.
        let u = pid.update(-1.0, 0.0, 0.01);
        assert!(u < 0.0, "u = {u}");
    }

    #[test]
    fn asymmetric_bounds_and_bad_limits_never_panic() {
        let mut pid = Pid::new(1.0, 10.0, 0.0, -1.0);
        assert!(pid.update(1.0, 0.0, 0.01).is_finite());
        let mut pid = Pid::new(1.0, 10.0, 0.0, f64::INFINITY);
        // Gravity takes 90 of a 100 bound: the feedback may use only 10 upwards.
        for _ in 0..1000 {
            assert_eq!(pid.update_within(50.0, 0.0, 0.01, -190.0, 10.0), 10.0);
        }
        assert!(
            pid.integral() < 0.5,
            "integral wound up to {}",
            pid.integral()
        );
    }

    #[test]
    fn critically_damped_gains_give_a_triple_pole() {
        // s³ + (kd/m) s² + (kp/m) s + ki/m = (s + α/2)³
        let (alpha, m) = (8.0, 2.5);
        let pid = Pid::critically_damped(alpha, m, f64::INFINITY);
        let p: f64 = alpha / 2.0;
        assert!((pid.kd / m - 3.0 * p).abs() < 1e-12);
        assert!((pid.kp / m - 3.0 * p * p).abs() < 1e-12);
        assert!((pid.ki / m - p.powi(3)).abs() < 1e-12);
    }
}
