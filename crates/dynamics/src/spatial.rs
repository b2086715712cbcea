//! Spatial algebra (Featherstone, *Rigid Body Dynamics Algorithms*, ch. 2) over fixed-size
//! nalgebra types: no allocation, no 6×6 products where a rotation and a cross product do.
//!
//! Conventions:
//! - a [`Motion`] (twist) is `(w, v)`: angular velocity and the linear velocity of the body
//!   point at the frame origin; a [`Force`] (wrench) is `(n, f)`: moment about the origin and
//!   force. Both are expressed in one frame's coordinates.
//! - an [`Se3`] `aMb` is the placement of frame `b` in frame `a`: `x_a = rot x_b + trans`.
//!   `act_*` maps a quantity from `b` coordinates to `a` coordinates, `act_inv_*` back.
//! - an [`Inertia`] stores the mass `m`, the first moment `h = m c` and the rotational
//!   inertia `I_O` about the frame origin, so that adding two bodies is adding numbers.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A spatial motion vector: angular part `w`, linear part `v` (at the frame origin).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    pub w: Vector3<f64>,
    pub v: Vector3<f64>,
}

/// A spatial force vector: moment `n` about the frame origin and force `f`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    pub n: Vector3<f64>,
    pub f: Vector3<f64>,
}

impl Motion {
    #[inline]
    pub fn new(w: Vector3<f64>, v: Vector3<f64>) -> Self {
        Self { w, v }
    }

    #[inline]
    pub fn zero() -> Self {
        Self::default()
    }

    /// The motion cross product `self × m` (Featherstone eq. 2.31).
    #[inline]
    pub fn cross(&self, m: &Motion) -> Motion {
        Motion {
            w: self.w.cross(&m.w),
            v: self.w.cross(&m.v) + self.v.cross(&m.w),
        }
    }

    /// The force cross product `self ×* f` (Featherstone eq. 2.32).
    #[inline]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            n: self.w.cross(&f.n) + self.v.cross(&f.f),
            f: self.w.cross(&f.f),
        }
    }

    /// The scalar product with a force: power.
    #[inline]
    pub fn dot(&self, f: &Force) -> f64 {
        self.w.dot(&f.n) + self.v.dot(&f.f)
    }

    /// `[w; v]`.
    #[inline]
    pub fn to_vector6(&self) -> Vector6<f64> {
        Vector6::new(self.w.x, self.w.y, self.w.z, self.v.x, self.v.y, self.v.z)
    }

    /// From `[w; v]`.
    #[inline]
    pub fn from_vector6(x: &Vector6<f64>) -> Self {
        Self {
            w: Vector3::new(x[0], x[1], x[2]),
            v: Vector3::new(x[3], x[4], x[5]),
        }
    }
}

impl Force {
    #[inline]
    pub fn new(n: Vector3<f64>, f: Vector3<f64>) -> Self {
        Self { n, f }
    }

    #[inline]
    pub fn zero() -> Self {
        Self::default()
    }

    /// `[n; f]`.
    #[inline]
    pub fn to_vector6(&self) -> Vector6<f64> {
        Vector6::new(self.n.x, self.n.y, self.n.z, self.f.x, self.f.y, self.f.z)
    }

    /// From `[n; f]`.
    #[inline]
    pub fn from_vector6(x: &Vector6<f64>) -> Self {
        Self {
            n: Vector3::new(x[0], x[1], x[2]),
            f: Vector3::new(x[3], x[4], x[5]),
        }
    }
}

macro_rules! impl_vector_ops {
    ($t:ident, $a:ident, $b:ident) => {
        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t {
                    $a: self.$a + o.$a,
                    $b: self.$b + o.$b,
                }
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t {
                    $a: self.$a - o.$a,
                    $b: self.$b - o.$b,
                }
            }
        }
        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.$a += o.$a;
                self.$b += o.$b;
            }
        }
        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.$a -= o.$a;
                self.$b -= o.$b;
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t {
                    $a: self.$a * s,
                    $b: self.$b * s,
                }
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t {
                    $a: -self.$a,
                    $b: -self.$b,
                }
            }
        }
    };
}
impl_vector_ops!(Motion, w, v);
impl_vector_ops!(Force, n, f);

/// A rigid transform `aMb`: the placement of frame `b` in frame `a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    pub rot: Matrix3<f64>,
    pub trans: Vector3<f64>,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    #[inline]
    pub fn new(rot: Matrix3<f64>, trans: Vector3<f64>) -> Self {
        Self { rot, trans }
    }

    #[inline]
    pub fn identity() -> Self {
        Self {
            rot: Matrix3::identity(),
            trans: Vector3::zeros(),
        }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(trans: Vector3<f64>) -> Self {
        Self {
            rot: Matrix3::identity(),
            trans,
        }
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rot: Matrix3<f64>) -> Self {
        Self {
            rot,
            trans: Vector3::zeros(),
        }
    }

    /// URDF `<origin xyz rpy>`: `rot = Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        #[rustfmt::skip]
        let rot = Matrix3::new(
            cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp,     cp * sr,                cp * cr,
        );
        Self {
            rot,
            trans: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// The composition `self * o` (`aMc = aMb * bMc`).
    #[inline]
    pub fn mul(&self, o: &Se3) -> Se3 {
        // Written out: columns of A·B as combinations of the columns of A.
        let a = &self.rot;
        let (a0, a1, a2) = (a.column(0), a.column(1), a.column(2));
        let b = &o.rot;
        let col = |j: usize| a0 * b[(0, j)] + a1 * b[(1, j)] + a2 * b[(2, j)];
        let t = a0 * o.trans.x + a1 * o.trans.y + a2 * o.trans.z + self.trans;
        Se3 {
            rot: Matrix3::from_columns(&[col(0), col(1), col(2)]),
            trans: t,
        }
    }

    #[inline]
    pub fn inverse(&self) -> Se3 {
        let rt = self.rot.transpose();
        Se3 {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// A point of frame `b` in frame `a`.
    #[inline]
    pub fn act_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.trans
    }

    /// A motion from `b` to `a` coordinates.
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let w = self.rot * m.w;
        Motion {
            w,
            v: self.rot * m.v + self.trans.cross(&w),
        }
    }

    /// A motion from `a` to `b` coordinates.
    #[inline]
    pub fn act_inv_motion(&self, m: &Motion) -> Motion {
        Motion {
            w: self.rot.tr_mul(&m.w),
            v: self.rot.tr_mul(&(m.v - self.trans.cross(&m.w))),
        }
    }

    /// A force from `b` to `a` coordinates.
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let fa = self.rot * f.f;
        Force {
            n: self.rot * f.n + self.trans.cross(&fa),
            f: fa,
        }
    }

    /// A force from `a` to `b` coordinates.
    #[inline]
    pub fn act_inv_force(&self, f: &Force) -> Force {
        Force {
            n: self.rot.tr_mul(&(f.n - self.trans.cross(&f.f))),
            f: self.rot.tr_mul(&f.f),
        }
    }

    /// As a 4×4 homogeneous matrix.
    pub fn to_homogeneous(&self) -> nalgebra::Matrix4<f64> {
        let mut m = nalgebra::Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.trans);
        m
    }
}

/// The spatial inertia of a rigid body, expressed in some frame.
///
/// Stored as mass `m`, first moment `h = m c` (c: centre of mass) and rotational inertia
/// `I_O` about the frame origin, so that `I v = (I_O w + h × v, m v − h × w)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    pub(crate) mass: f64,
    pub(crate) h: Vector3<f64>,
    pub(crate) i_o: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

/// `|c|² 1 − c cᵀ` (= `[c]×ᵀ [c]×`), the parallel-axis matrix.
#[inline]
fn parallel_axis(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() * c.norm_squared() - c * c.transpose()
}

impl Inertia {
    /// A body of mass `mass`, centre of mass `com` and rotational inertia `inertia_com`
    /// about its centre of mass (axes of this frame).
    pub fn new(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        Self {
            mass,
            h: com * mass,
            i_o: inertia_com + parallel_axis(&com) * mass,
        }
    }

    /// No mass at all.
    pub fn zero() -> Self {
        Self {
            mass: 0.0,
            h: Vector3::zeros(),
            i_o: Matrix3::zeros(),
        }
    }

    /// A point mass at `at`.
    pub fn point_mass(mass: f64, at: Vector3<f64>) -> Self {
        Self::new(mass, at, Matrix3::zeros())
    }

    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The centre of mass (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// The first moment of mass `m c`.
    pub fn first_moment(&self) -> Vector3<f64> {
        self.h
    }

    /// The rotational inertia about the frame origin.
    pub fn inertia_about_origin(&self) -> Matrix3<f64> {
        self.i_o
    }

    /// The rotational inertia about the centre of mass.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        if self.mass > 0.0 {
            self.i_o - parallel_axis(&self.com()) * self.mass
        } else {
            self.i_o
        }
    }

    /// The momentum `I m` of the body moving with twist `m`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        Force {
            n: self.i_o * m.w + self.h.cross(&m.v),
            f: m.v * self.mass - self.h.cross(&m.w),
        }
    }

    /// The same body expressed in frame `a`, where `self` is expressed in `b` and
    /// `amb` is the placement of `b` in `a`.
    #[inline(always)]
    pub fn transformed(&self, amb: &Se3) -> Inertia {
        let r = &amb.rot;
        let p = &amb.trans;
        let m = self.mass;
        // h' = R h, h_a = h' + m p.
        let h1 = r * self.h;
        let ha = h1 + p * m;
        // R I Rᵀ, upper triangle only (I is symmetric): A = R I, then A Rᵀ.
        let a = r * self.i_o;
        let rr = |i: usize, j: usize| {
            a[(i, 0)] * r[(j, 0)] + a[(i, 1)] * r[(j, 1)] + a[(i, 2)] * r[(j, 2)]
        };
        // Shift from p to the origin: I_a = R I Rᵀ + (p · (h_a + h')) 1 − (p h_aᵀ + h' pᵀ).
        let d = p.dot(&(ha + h1));
        let s = |i: usize, j: usize| p[i] * ha[j] + h1[i] * p[j];
        let (xx, yy, zz) = (
            rr(0, 0) + d - s(0, 0),
            rr(1, 1) + d - s(1, 1),
            rr(2, 2) + d - s(2, 2),
        );
        let (xy, xz, yz) = (rr(0, 1) - s(0, 1), rr(0, 2) - s(0, 2), rr(1, 2) - s(1, 2));
        Inertia {
            mass: m,
            h: ha,
            i_o: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }

    /// The 6×6 matrix acting on `[w; v]` and giving `[n; f]`.
    pub fn to_matrix6(&self) -> Matrix6<f64> {
        let mut out = Matrix6::zeros();
        let hx = self.h.cross_matrix();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.i_o);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-hx));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        out
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            h: self.h + o.h,
            i_o: self.i_o + o.i_o,
        }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample_se3() -> Se3 {
        Se3::from_xyz_rpy([0.3, -0.2, 0.5], [0.4, -0.7, 1.1])
    }

    #[test]
    fn rotation_is_orthonormal() {
        let x = sample_se3();
        assert_relative_eq!(
            x.rot * x.rot.transpose(),
            Matrix3::identity(),
            epsilon = 1e-15
        );
        assert_relative_eq!(x.rot.determinant(), 1.0, epsilon = 1e-15);
    }

    #[test]
    fn act_and_act_inv_are_inverse_and_preserve_power() {
        let x = sample_se3();
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let f = Force::new(Vector3::new(-0.4, 0.7, 0.2), Vector3::new(3.0, 1.0, -1.0));
        let back = x.act_inv_motion(&x.act_motion(&m));
        assert_relative_eq!(back.to_vector6(), m.to_vector6(), epsilon = 1e-14);
        let back = x.act_inv_force(&x.act_force(&f));
        assert_relative_eq!(back.to_vector6(), f.to_vector6(), epsilon = 1e-14);
        assert_relative_eq!(
            x.act_motion(&m).dot(&x.act_force(&f)),
            m.dot(&f),
            epsilon = 1e-13
        );
    }

    #[test]
    fn inertia_transform_matches_force_transform() {
        let x = sample_se3();
        let i_b = Inertia::new(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25),
        );
        let m_b = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let i_a = i_b.transformed(&x);
        let lhs = i_a.apply(&x.act_motion(&m_b));
        let rhs = x.act_force(&i_b.apply(&m_b));
        assert_relative_eq!(lhs.to_vector6(), rhs.to_vector6(), epsilon = 1e-13);
        assert_relative_eq!(
            i_b.to_matrix6() * m_b.to_vector6(),
            i_b.apply(&m_b).to_vector6(),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            i_b.inertia_about_com(),
            Matrix3::new(0.3, 0.01, -0.02, 0.01, 0.2, 0.03, -0.02, 0.03, 0.25),
            epsilon = 1e-14
        );
    }

    #[test]
    fn cross_products_are_duals() {
        // (m × n) · f = -n · (m ×* f)
        let m = Motion::new(Vector3::new(0.1, 0.2, -0.3), Vector3::new(1.0, -2.0, 0.5));
        let n = Motion::new(Vector3::new(-0.5, 0.4, 0.3), Vector3::new(0.2, 0.1, -0.7));
        let f = Force::new(Vector3::new(-0.4, 0.7, 0.2), Vector3::new(3.0, 1.0, -1.0));
        assert_relative_eq!(
            m.cross(&n).dot(&f),
            -n.dot(&m.cross_force(&f)),
            epsilon = 1e-14
        );
    }
}
