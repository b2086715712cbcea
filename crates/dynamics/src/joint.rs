//! Joint motion in the internal body frames: a rotation about `z` (revolute, continuous)
//! or a translation along `z` (prismatic). `S` is `(e_z, 0)` or `(0, e_z)`.

use crate::model::Kind;
use crate::spatial::Se3;
use nalgebra::Matrix3;

/// `liMi(q) = X_T · X_J(q)`: the fixed placement `x_t` followed by the joint motion.
/// `sc` is `(sin q, cos q)` (unused for a prismatic joint).
#[inline(always)]
pub(crate) fn placement(x_t: &Se3, kind: Kind, q: f64, sc: [f64; 2]) -> Se3 {
    let r = &x_t.rot;
    match kind {
        Kind::Revolute => {
            // r · Rz(q): only the first two columns change.
            let [s, c] = sc;
            #[rustfmt::skip]
            let rot = Matrix3::new(
                c * r[(0, 0)] + s * r[(0, 1)], c * r[(0, 1)] - s * r[(0, 0)], r[(0, 2)],
                c * r[(1, 0)] + s * r[(1, 1)], c * r[(1, 1)] - s * r[(1, 0)], r[(1, 2)],
                c * r[(2, 0)] + s * r[(2, 1)], c * r[(2, 1)] - s * r[(2, 0)], r[(2, 2)],
            );
            Se3 {
                rot,
                trans: x_t.trans,
            }
        }
        Kind::Prismatic => {
            let trans = x_t.trans + r.column(2) * q;
            Se3 { rot: *r, trans }
        }
    }
}

/// `out[i + 1] = [sin q_i, cos q_i]` for every joint, in one independent (pipelined)
/// loop ahead of the passes that need them.
#[inline(always)]
pub(crate) fn sin_cos_all(q: &[f64], out: &mut [[f64; 2]]) {
    let out = &mut out[1..=q.len()];
    if q.iter().all(|x| x.abs() < LARGE) {
        for (o, &x) in out.iter_mut().zip(q) {
            let (s, c) = sin_cos_reduced(x);
            *o = [s, c];
        }
    } else {
        for (o, &x) in out.iter_mut().zip(q) {
            let (s, c) = sin_cos(x);
            *o = [s, c];
        }
    }
}

/// Beyond this (and for NaN, ±∞) `sin_cos` hands over to libm.
const LARGE: f64 = 1e5;

/// `(sin x, cos x)`, inlined: Cody-Waite reduction by π/2 and Taylor polynomials on
/// `|r| ≤ π/4` (truncation below 1e-16), within 1 ulp of the libm values in practice.
/// Arguments beyond ±1e5 (and NaN, ±∞) go to libm.
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    // Also NaN and ±∞.
    if x.abs() >= LARGE || x.is_nan() {
        return x.sin_cos();
    }
    sin_cos_reduced(x)
}

/// `sin_cos` for `|x| < LARGE`, without branches.
#[inline(always)]
fn sin_cos_reduced(x: f64) -> (f64, f64) {
    // π/2 = P1 + P1T, P1 with 33 significant bits so that n P1 is exact for |n| < 2^20.
    const P1: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const P1T: f64 = 6.077_100_506_506_192e-11;
    const ROUND: f64 = 6_755_399_441_055_744.0; // 1.5 · 2^52: adding it rounds to an integer
    let shifted = x * std::f64::consts::FRAC_2_PI + ROUND;
    let n = shifted - ROUND;
    let r = (x - n * P1) - n * P1T;
    let z = r * r;
    // sin r = r (1 − z/3! + z²/5! − …), cos r = 1 − z/2! + z²/4! − …
    let sp = -1.0 / 6.0
        + z * (1.0 / 120.0
            + z * (-1.0 / 5040.0
                + z * (1.0 / 362_880.0
                    + z * (-1.0 / 39_916_800.0
                        + z * (1.0 / 6_227_020_800.0 + z * (-1.0 / 1_307_674_368_000.0))))));
    let s = r + r * z * sp;
    let cp = 1.0 / 24.0
        + z * (-1.0 / 720.0
            + z * (1.0 / 40_320.0
                + z * (-1.0 / 3_628_800.0
                    + z * (1.0 / 479_001_600.0
                        + z * (-1.0 / 87_178_291_200.0 + z * (1.0 / 20_922_789_888_000.0))))));
    let c = 1.0 - 0.5 * z + z * z * cp;
    // Quadrant n mod 4: (s, c), (c, −s), (−s, −c), (−c, s), without branches.
    // The integer n sits in the low mantissa bits of `shifted`: n mod 4 without a
    // float-to-integer conversion (so the loop over joints can be vectorised).
    let quadrant = shifted.to_bits();
    let swap = (quadrant & 1).wrapping_neg(); // all ones when odd
    let (sb, cb) = (s.to_bits(), c.to_bits());
    let sin_bits = (sb & !swap) | (cb & swap);
    let cos_bits = (cb & !swap) | (sb & swap);
    let sin_sign = (quadrant & 2) << 62;
    let cos_sign = (quadrant.wrapping_add(1) & 2) << 62;
    (
        f64::from_bits(sin_bits ^ sin_sign),
        f64::from_bits(cos_bits ^ cos_sign),
    )
}

#[cfg(test)]
mod tests {
    use super::sin_cos;

    fn ulps(a: f64, b: f64) -> f64 {
        // Error in units of the last place of b, with an absolute floor near zero.
        let ulp = (b.abs().max(1e-300) * f64::EPSILON).max(f64::EPSILON * 1e-3);
        (a - b).abs() / ulp
    }

    #[test]
    fn sin_cos_matches_libm() {
        let mut worst = 0.0f64;
        let n = 2_000_000;
        for k in 0..=n {
            let x = -50.0 + 100.0 * k as f64 / n as f64;
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            // Absolute error relative to 1 (the functions' scale), and relative where large.
            assert!(
                (s - s0).abs() <= 2.5e-16 && (c - c0).abs() <= 2.5e-16,
                "x = {x}: {s} {s0} {c} {c0}"
            );
            if s0.abs() > 0.1 {
                worst = worst.max(ulps(s, s0));
            }
            if c0.abs() > 0.1 {
                worst = worst.max(ulps(c, c0));
            }
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        for x in [
            0.0,
            -0.0,
            1e-300,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
            -std::f64::consts::PI,
        ] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(
                (s - s0).abs() <= 2.5e-16 && (c - c0).abs() <= 2.5e-16,
                "x = {x}"
            );
        }
        assert_eq!(sin_cos(0.0).0.to_bits(), 0.0f64.to_bits());
        for x in [1e6, -3e7, 1e300] {
            assert_eq!(sin_cos(x), x.sin_cos());
        }
        assert!(sin_cos(f64::NAN).0.is_nan() && sin_cos(f64::INFINITY).1.is_nan());
    }

    #[test]
    fn sin_cos_all_matches_sin_cos_with_and_without_large_angles() {
        let q = [0.3, -2.0, 7.5, 1e-9, -100.0];
        let mut out = [[0.0; 2]; 6];
        super::sin_cos_all(&q, &mut out);
        for (k, &x) in q.iter().enumerate() {
            let (s, c) = sin_cos(x);
            assert_eq!(out[k + 1], [s, c]);
        }
        let q = [0.3, 2e6];
        super::sin_cos_all(&q, &mut out);
        assert_eq!(out[2], [2e6f64.sin(), 2e6f64.cos()]);
        let (s, c) = sin_cos(0.3);
        assert_eq!(out[1], [s, c]);
    }
}
