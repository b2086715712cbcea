//! The plant `ë = u + w` over one period with `w` piecewise constant, integrated exactly,
//! and the adversary's menu of such `w`.
//!
//! On each piece `e` is a parabola, so every extreme of `e` inside the period is at a
//! piece's end, at a vertex or where `e` changes sign: [`integrate`] visits all of them, and
//! a check on its points holds inside the period, not only at the samples.

/// A piece of a period: `w` held for `duration`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    pub duration: f64,
    pub w: f64,
}

/// `w` over one period: at most four pieces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Profile {
    pieces: [Piece; 4],
    len: usize,
}

impl Profile {
    /// `w` switching sign at the fractions `at` of the period `h`, starting at `w0`.
    pub fn bang_bang(h: f64, w0: f64, at: &[f64]) -> Self {
        let mut pieces = [Piece {
            duration: 0.0,
            w: 0.0,
        }; 4];
        let (mut from, mut w) = (0.0, w0);
        for (i, &s) in at.iter().chain(&[1.0]).enumerate() {
            pieces[i] = Piece {
                duration: (s - from) * h,
                w,
            };
            (from, w) = (s, -w);
        }
        Self {
            pieces,
            len: at.len() + 1,
        }
    }

    /// `w` held over the whole period.
    pub fn constant(h: f64, w: f64) -> Self {
        Self::bang_bang(h, w, &[])
    }

    pub fn pieces(&self) -> &[Piece] {
        &self.pieces[..self.len]
    }
}

/// A state at a time inside a period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub t: f64,
    pub e: f64,
    pub de: f64,
}

/// The period from `(e, ė)` under the held `u` and `profile`: the points in time order,
/// from the start to the end, between which `|e|` is monotone.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    points: [Point; 17],
    len: usize,
}

impl Path {
    pub fn points(&self) -> &[Point] {
        &self.points[..self.len]
    }

    pub fn end(&self) -> Point {
        self.points[self.len - 1]
    }
}

pub fn integrate(e: f64, de: f64, u: f64, profile: &Profile) -> Path {
    let start = Point { t: 0.0, e, de };
    let mut path = Path {
        points: [start; 17],
        len: 1,
    };
    let (mut t, mut e, mut de) = (0.0, e, de);
    for piece in profile.pieces() {
        let (dur, a) = (piece.duration, u + piece.w);
        if dur <= 0.0 {
            continue;
        }
        let mut inner = [f64::NAN; 3];
        if a != 0.0 {
            inner[0] = -de / a;
            // e + ė s + a s²/2 = 0.
            let disc = de * de - 2.0 * a * e;
            if disc >= 0.0 {
                let r = disc.sqrt();
                (inner[1], inner[2]) = ((-de - r) / a, (-de + r) / a);
            }
        } else if de != 0.0 {
            inner[0] = -e / de;
        }
        inner.sort_by(f64::total_cmp);
        for s in inner.into_iter().filter(|&s| s > 0.0 && s < dur) {
            path.points[path.len] = Point {
                t: t + s,
                e: e + de * s + 0.5 * a * s * s,
                de: de + a * s,
            };
            path.len += 1;
        }
        (e, de) = (e + de * dur + 0.5 * a * dur * dur, de + a * dur);
        t += dur;
        path.points[path.len] = Point { t, e, de };
        path.len += 1;
    }
    path
}

/// The adversary's menu for one period, deterministic: `w` at `±δ` and `0` throughout,
/// one switch at fixed fractions and at the knife-edge where the rate would change sign,
/// and two and three switches.
pub fn menu(de: f64, u: f64, h: f64, d: f64) -> Vec<Profile> {
    let mut out = vec![
        Profile::constant(h, d),
        Profile::constant(h, -d),
        Profile::constant(h, 0.0),
    ];
    let mut at = vec![
        0.125,
        0.25,
        1.0 / 3.0,
        0.5,
        2.0 / 3.0,
        0.75,
        0.875,
        0.5 - 1e-6,
        0.5 + 1e-6,
        1e-6,
        1.0 - 1e-6,
    ];
    for a in [u + d, u - d] {
        let s = -de / a;
        if a != 0.0 && s > 0.0 && s < h {
            at.extend([s / h, (s / h * (1.0 + 1e-9)).min(1.0), s / h * (1.0 - 1e-9)]);
        }
    }
    for s in at {
        for sign in [1.0, -1.0] {
            out.push(Profile::bang_bang(h, sign * d, &[s]));
        }
    }
    const TWO: [[f64; 2]; 6] = [
        [0.25, 0.75],
        [1.0 / 3.0, 2.0 / 3.0],
        [0.125, 0.5],
        [0.5, 0.875],
        [0.1, 0.9],
        [0.05, 0.3],
    ];
    const THREE: [[f64; 3]; 2] = [[0.2, 0.4, 0.7], [0.1, 0.5, 0.6]];
    for sign in [1.0, -1.0] {
        out.extend(TWO.iter().map(|s| Profile::bang_bang(h, sign * d, s)));
        out.extend(THREE.iter().map(|s| Profile::bang_bang(h, sign * d, s)));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_push_is_the_double_integrator_and_its_zeros_are_visited() {
        // From e = 1.25, ė = −3, a = 2 over h = 2: zeros at s = 0.5 and 2.5 (outside), the
        // vertex at s = 1.5 with e = −1.
        let path = integrate(1.25, -3.0, 1.0, &Profile::constant(2.0, 1.0));
        let ts: Vec<f64> = path.points().iter().map(|p| p.t).collect();
        assert_eq!(ts, [0.0, 0.5, 1.5, 2.0]);
        assert_eq!(path.points()[2].e, -1.0);
        assert_eq!((path.end().e, path.end().de), (-0.75, 1.0));
    }

    #[test]
    fn one_switch_reaches_the_corner_of_the_disturbance_set() {
        // W₁ = ∫w, W₂ = ∫(h − s) w: one switch at σ from +δ gives W₁ = δh(2σ − 1) and
        // W₂ = δh²(½ − (1 − σ)²) (the boundary of the set of (W₁, W₂)).
        let (h, d, s) = (0.1, 3.0, 0.3);
        let end = integrate(0.0, 0.0, 0.0, &Profile::bang_bang(h, d, &[s])).end();
        let w1 = d * h * (2.0 * s - 1.0);
        let w2 = d * h * h * (0.5 - (1.0 - s) * (1.0 - s));
        assert!((end.de - w1).abs() < 1e-15 && (end.e - w2).abs() < 1e-15);
    }
}
